#pragma once
// Calibration from camera images (OpenCV): marker poses by solvePnP, the camera and the robot
// base located against the table marker. The frames and the convention (H_AB maps A coordinates
// to B coordinates, the world is the table marker) are those of hudor/retarget/calibration.hpp.

#include <cmath>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include "hudor/retarget/calibration.hpp"
#include "hudor/retarget/demonstration.hpp"
#include "hudor/vision/aruco.hpp"

namespace hudor::vision {

/// solvePnP's methods offered here.
enum class PnpMethod {
  ippe_square,  ///< IPPE for the four corners of one square marker (the two-fold ambiguity resolved by reprojection)
  sqpnp,        ///< SQPnP: globally optimal for any number >= 3 of points
};

/// A pose from solvePnP and how well it reprojects.
struct PnpPose {
  Eigen::Isometry3d H_XC = Eigen::Isometry3d::Identity();  ///< object frame -> camera: a_c = H_XC a_x
  double rms_px = 0.0;                                     ///< reprojection error of the points, root mean square
};

/// K and the distortion coefficients as OpenCV wants them.
[[nodiscard]] inline cv::Mat camera_matrix_cv(const retarget::CameraIntrinsics& K) {
  return (cv::Mat_<double>(3, 3) << K.fx_px, 0.0, K.cx_px, 0.0, K.fy_px, K.cy_px, 0.0, 0.0, 1.0);
}
[[nodiscard]] inline cv::Mat distortion_cv(const retarget::CameraIntrinsics& K) {
  cv::Mat d(1, static_cast<int>(K.distortion.size()), CV_64F);
  for (std::size_t i = 0; i < K.distortion.size(); ++i) d.at<double>(0, static_cast<int>(i)) = K.distortion[i];
  return d;
}

/// Projects 3-D points in the camera frame to pixels with the intrinsics' lens model.
[[nodiscard]] inline Eigen::Matrix2Xd project_points(const Eigen::Matrix3Xd& points_camera_m, const retarget::CameraIntrinsics& K) {
  std::vector<cv::Point3d> object;
  for (Eigen::Index i = 0; i < points_camera_m.cols(); ++i)
    object.emplace_back(points_camera_m(0, i), points_camera_m(1, i), points_camera_m(2, i));
  std::vector<cv::Point2d> image;
  cv::projectPoints(object, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), camera_matrix_cv(K), distortion_cv(K), image);
  Eigen::Matrix2Xd px(2, points_camera_m.cols());
  for (std::size_t i = 0; i < image.size(); ++i) px.col(static_cast<Eigen::Index>(i)) << image[i].x, image[i].y;
  return px;
}

/// The pose of an object from its points (object frame, metres) and their pixels, by solvePnP
/// with `method`, then refined by Levenberg-Marquardt on the reprojection error.
[[nodiscard]] inline PnpPose solve_pnp(const Eigen::Matrix3Xd& object_m, const Eigen::Matrix2Xd& image_px,
                                       const retarget::CameraIntrinsics& K, PnpMethod method = PnpMethod::sqpnp) {
  if (object_m.cols() != image_px.cols())
    throw CalibrationError("solve_pnp: " + std::to_string(object_m.cols()) + " object points but " + std::to_string(image_px.cols()) +
                           " image points");
  if (method == PnpMethod::ippe_square && object_m.cols() != 4)
    throw CalibrationError("solve_pnp: IPPE_SQUARE takes the 4 corners of one marker, got " + std::to_string(object_m.cols()) + " points");
  if (object_m.cols() < 4) throw CalibrationError("solve_pnp: " + std::to_string(object_m.cols()) + " points, need at least 4");
  if (!object_m.allFinite() || !image_px.allFinite()) throw CalibrationError("solve_pnp: non-finite point coordinates");
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
  for (Eigen::Index i = 0; i < object_m.cols(); ++i) {
    object.emplace_back(object_m(0, i), object_m(1, i), object_m(2, i));
    image.emplace_back(image_px(0, i), image_px(1, i));
  }
  const cv::Mat camera = camera_matrix_cv(K);
  const cv::Mat distortion = distortion_cv(K);
  cv::Mat rvec, tvec;
  const int flag = method == PnpMethod::ippe_square ? cv::SOLVEPNP_IPPE_SQUARE : cv::SOLVEPNP_SQPNP;
  if (!cv::solvePnP(object, image, camera, distortion, rvec, tvec, false, flag))
    throw CalibrationError("solve_pnp: solvePnP found no pose for " + std::to_string(object.size()) + " points");
  cv::solvePnPRefineLM(object, image, camera, distortion, rvec, tvec);
  cv::Mat R_cv;
  cv::Rodrigues(rvec, R_cv);
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  cv::cv2eigen(R_cv, R);
  cv::cv2eigen(tvec, t);
  PnpPose pose;
  pose.H_XC.linear() = R;
  pose.H_XC.translation() = t;
  std::vector<cv::Point2d> reprojected;
  cv::projectPoints(object, rvec, tvec, camera, distortion, reprojected);
  double sum_sq = 0.0;
  for (std::size_t i = 0; i < image.size(); ++i) {
    const double dx = reprojected[i].x - image[i].x, dy = reprojected[i].y - image[i].y;
    sum_sq += dx * dx + dy * dy;
  }
  pose.rms_px = std::sqrt(sum_sq / static_cast<double>(image.size()));
  return pose;
}

/// The pose of one square marker of side `length_m` (marker -> camera, H_MC), from its detected
/// corners.
[[nodiscard]] inline PnpPose estimate_marker_pose(const MarkerDetection& marker, double length_m, const retarget::CameraIntrinsics& K,
                                                  PnpMethod method = PnpMethod::ippe_square) {
  if (!(length_m > 0.0)) throw CalibrationError("estimate_marker_pose: marker length " + std::to_string(length_m) + " m is not positive");
  return solve_pnp(retarget::marker_corners(length_m), marker.corners_px, K, method);
}

/// Where a static camera is, from the table marker (the world frame) seen in several frames.
struct CameraLocation {
  Eigen::Isometry3d H_CW = Eigen::Isometry3d::Identity();  ///< camera -> world
  double rms_px = 0.0;  ///< reprojection error of the mean corners
};

/// H_CW from the table marker's corners in several frames of a static camera: the mean corners
/// minimise the summed reprojection error over the frames, so one IPPE + LM solve on them is the
/// least-squares pose; H_CW is its inverse.
[[nodiscard]] inline CameraLocation locate_camera(std::span<const Eigen::Matrix<double, 2, 4>> table_px, double table_length_m,
                                                  const retarget::CameraIntrinsics& K) {
  if (table_px.empty()) throw CalibrationError("locate_camera: no detection of the table marker");
  MarkerDetection table;
  for (const auto& c : table_px) table.corners_px += c;
  table.corners_px /= static_cast<double>(table_px.size());
  const PnpPose H_WC = estimate_marker_pose(table, table_length_m, K);
  return {H_WC.H_XC.inverse(Eigen::Isometry), H_WC.rms_px};
}

/// locate_camera on images: detects marker `table_id` in each; throws CalibrationError naming
/// the first image where it is missing.
[[nodiscard]] inline CameraLocation locate_camera(std::span<const cv::Mat> images, const MarkerDetector& detector, int table_id,
                                                  double table_length_m, const retarget::CameraIntrinsics& K) {
  std::vector<Eigen::Matrix<double, 2, 4>> corners;
  for (std::size_t i = 0; i < images.size(); ++i) {
    const auto found = detector.detect(images[i], table_id);
    if (!found) throw CalibrationError("locate_camera: image " + std::to_string(i) + ": table marker " + std::to_string(table_id) + " not found");
    corners.push_back(found->corners_px);
  }
  return locate_camera(corners, table_length_m, K);
}

/// The hand marker's corners (ArUco order: top-left, top-right, bottom-right, bottom-left) in the
/// arm's end-effector frame (the JACO's j2n6s300_end_effector) for a marker of side length_m centred
/// at centre_m on the plane x = centre_m.x, its x along the end effector's y and its y along its z:
/// the reference set-up's, (0.034, +-0.025, -0.07 +- 0.025) m, by default.
[[nodiscard]] inline Eigen::Matrix<double, 3, 4> hand_marker_corners(const Eigen::Vector3d& centre_m = Eigen::Vector3d(0.034, 0.0, -0.07),
                                                                     double length_m = ReferenceMarkers::length_m) {
  Eigen::Matrix<double, 3, 4> c;
  const double h = length_m / 2;
  c << 0, 0, 0, 0,  //
      -h, h, h, -h,  //
      h, h, -h, -h;
  return c.colwise() + centre_m;
}

/// One arm pose of the robot-base calibration as the camera sees it.
struct RobotBaseObservation {
  Eigen::Isometry3d H_ER;               ///< end effector -> robot base, from forward kinematics
  Eigen::Matrix<double, 2, 4> hand_px;  ///< the hand marker's detected corners (ArUco order)
};

/// The result of calibrate_robot_base.
struct RobotBaseCalibration {
  Eigen::Isometry3d H_RW = Eigen::Isometry3d::Identity();  ///< robot base -> world
  Eigen::Isometry3d H_CW = Eigen::Isometry3d::Identity();  ///< camera -> world
  double table_rms_px = 0.0;  ///< reprojection error of the table marker's mean corners
  double hand_rms_px = 0.0;   ///< reprojection error of all hand-marker corners over all poses
};

/// Locates the static camera and the robot base against the table marker.
///
/// Formulation (eye-to-hand with a known marker offset): the hand marker's corners c_j are known
/// in the end-effector frame (`hand_corners_eef_m`, ArUco order; the reference set-up's are
/// (0.034, +-0.025, -0.07 +- 0.025) m), so pose i puts them at p_ij = H_ER_i c_j in the robot
/// base. H_RC (robot base -> camera) minimises the reprojection error sum_ij |u_ij - pi(H_RC p_ij)|^2
/// over all poses (SQPnP, then Levenberg-Marquardt). The camera sees the table marker (side
/// `table_length_m`) in every frame; with a static camera the mean corners minimise the same
/// error, giving H_CW (locate_camera). Then H_RW = H_CW H_RC.
[[nodiscard]] inline RobotBaseCalibration calibrate_robot_base(std::span<const Eigen::Matrix<double, 2, 4>> table_px,
                                                              double table_length_m,
                                                              std::span<const RobotBaseObservation> observations,
                                                              const Eigen::Matrix<double, 3, 4>& hand_corners_eef_m,
                                                              const retarget::CameraIntrinsics& K) {
  if (observations.size() < 3)
    throw CalibrationError("calibrate_robot_base: " + std::to_string(observations.size()) + " arm poses, need at least 3 (50 in the reference set-up)");
  const CameraLocation camera = locate_camera(table_px, table_length_m, K);

  Eigen::Matrix3Xd base(3, 4 * static_cast<Eigen::Index>(observations.size()));
  Eigen::Matrix2Xd pixels(2, base.cols());
  for (std::size_t i = 0; i < observations.size(); ++i) {
    const auto col = static_cast<Eigen::Index>(4 * i);
    base.middleCols<4>(col) = observations[i].H_ER * hand_corners_eef_m;
    pixels.middleCols<4>(col) = observations[i].hand_px;
  }
  const PnpPose H_RC = solve_pnp(base, pixels, K, PnpMethod::sqpnp);

  RobotBaseCalibration result;
  result.H_CW = camera.H_CW;
  result.H_RW = result.H_CW * H_RC.H_XC;
  result.table_rms_px = camera.rms_px;
  result.hand_rms_px = H_RC.rms_px;
  return result;
}

}  // namespace hudor::vision
