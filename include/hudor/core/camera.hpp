#pragma once
// A camera's intrinsics, one type for every stage: the demonstration's calibration (with OpenCV's
// distortion model), the environment's camera (rectified: no distortion), the ROS CameraInfo.

#include <vector>

#include <Eigen/Core>

namespace hudor {

/// Pinhole intrinsics (px) with OpenCV's distortion model (k1 k2 p1 p2 [k3 [k4 k5 k6 ...]]); no
/// coefficients: rectified images.
struct CameraIntrinsics {
  int width_px = 0;
  int height_px = 0;
  double fx_px = 0.0;
  double fy_px = 0.0;
  double cx_px = 0.0;
  double cy_px = 0.0;
  std::vector<double> distortion;  ///< 0, 4, 5, 8, 12 or 14 coefficients

  /// K = [fx 0 cx; 0 fy cy; 0 0 1].
  [[nodiscard]] Eigen::Matrix3d camera_matrix() const {
    Eigen::Matrix3d K;
    K << fx_px, 0.0, cx_px, 0.0, fy_px, cy_px, 0.0, 0.0, 1.0;
    return K;
  }
  /// The pixel of a point in camera coordinates (x right, y down, z forward; z > 0), distortion not applied.
  [[nodiscard]] Eigen::Vector2d project(const Eigen::Vector3d& p_camera) const {
    return {fx_px * p_camera.x() / p_camera.z() + cx_px, fy_px * p_camera.y() / p_camera.z() + cy_px};
  }
};

}  // namespace hudor
