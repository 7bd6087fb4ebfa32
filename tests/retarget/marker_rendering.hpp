#pragma once
// Marker images rendered through a pinhole camera at known poses, the reference for the vision
// tests (the detector, the marker pose, the calibration chain).

#include <cmath>
#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "hudor/retarget/demonstration.hpp"
#include "hudor/vision/aruco.hpp"

namespace hudor::test {

inline const retarget::CameraIntrinsics k_camera{640, 480, 615.0, 612.0, 321.5, 238.25, {}};

inline double angle_deg(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) { return Eigen::AngleAxisd(A.transpose() * B).angle() * 180.0 / M_PI; }

// Renders marker `id` (side length_m) at pose H_MC through the pinhole camera K: the marker image
// is warped by the homography K [r1 r2 t] A (A: marker-image pixels -> marker-plane metres) at 4x
// resolution, area-averaged down (anti-aliasing), blurred and given Gaussian noise.
inline cv::Mat render_marker(const Eigen::Isometry3d& H_MC, const retarget::CameraIntrinsics& K, int id, double length_m, double blur_sigma_px,
                             double noise_sigma, std::uint64_t seed) {
  constexpr int s = 4;
  const int side_px = 480;
  const cv::Mat marker = vision::marker_image(id, side_px);
  const double m = length_m / side_px;
  Eigen::Matrix3d A;
  A << m, 0, 0.5 * m - length_m / 2, 0, -m, length_m / 2 - 0.5 * m, 0, 0, 1;
  Eigen::Matrix3d K_hi;
  K_hi << s * K.fx_px, 0, s * K.cx_px + (s - 1) / 2.0, 0, s * K.fy_px, s * K.cy_px + (s - 1) / 2.0, 0, 0, 1;
  Eigen::Matrix3d Rt;
  Rt.col(0) = H_MC.linear().col(0);
  Rt.col(1) = H_MC.linear().col(1);
  Rt.col(2) = H_MC.translation();
  const Eigen::Matrix3d G = K_hi * Rt * A;
  cv::Mat G_cv(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) G_cv.at<double>(r, c) = G(r, c);
  cv::Mat hi;
  cv::warpPerspective(marker, hi, G_cv, cv::Size(K.width_px * s, K.height_px * s), cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(255));
  cv::Mat image;
  cv::resize(hi, image, cv::Size(K.width_px, K.height_px), 0, 0, cv::INTER_AREA);
  if (blur_sigma_px > 0) cv::GaussianBlur(image, image, cv::Size(0, 0), blur_sigma_px);
  cv::Mat noisy(image.size(), CV_32F);
  cv::RNG rng(seed);
  rng.fill(noisy, cv::RNG::NORMAL, 0.0, noise_sigma);
  cv::Mat as_float;
  image.convertTo(as_float, CV_32F);
  as_float += noisy;
  as_float.convertTo(image, CV_8U);  // saturating
  return image;
}

}  // namespace hudor::test
