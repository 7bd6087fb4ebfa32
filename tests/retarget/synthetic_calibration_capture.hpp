#pragma once
// A synthetic calibration capture with known ground truth, for hudor-calibrate's chain and the app:
// the table marker and the hand marker on the JACO's end effector rendered through a pinhole camera
// at known poses, the arm's joint angles beside them, the headset's views of the table marker with
// noise.

#include <array>
#include <cmath>
#include <random>
#include <vector>

#include <catch2/catch.hpp>
#include <opencv2/imgproc.hpp>

#include "hudor/kinematics/configuration.hpp"
#include "hudor/robots/hand_traits.hpp"
#include "hudor/robots/jaco_allegro.hpp"
#include "hudor/vision/aruco.hpp"
#include "hudor/vision/calibration_capture.hpp"
#include "marker_rendering.hpp"
#include "retarget_test_data.hpp"

namespace hudor::test {

using CaptureRobot = robots::JacoAllegro;

// Draws marker `id` (side length_m) at pose H_MC onto image (BGR) through k_camera, sharp and
// noise-free; darker pixels win.
inline void draw_marker(cv::Mat& image, const Eigen::Isometry3d& H_MC, int id, double length_m) {
  cv::Mat bgr;
  cv::cvtColor(render_marker(H_MC, k_camera, id, length_m, 0.0, 0.0, 0), bgr, cv::COLOR_GRAY2BGR);
  image = cv::min(image, bgr);
}

struct SyntheticSetUp {
  Eigen::Isometry3d H_CW, H_RW, H_OW;
  vision::CalibrationCapture capture;
};

// The arm at poses about a home pose whose hand marker is beside the table marker, facing sideways
// (found by a search over the arm's joints), and the camera 0.6 m from the point between the two
// markers along the bisector of their normals; the poses whose hand marker is fully in view and
// facing the camera are kept.
inline SyntheticSetUp synthetic_capture(int frames) {
  SyntheticSetUp s;
  s.H_RW = make_pose(0.0, 0.0, 0.1, -0.6, 0.15, 0.0);  // robot base on the table, turned 0.1 rad
  s.H_OW = make_pose(0.3, -0.2, 0.1, 0.4, 0.1, 0.55);
  const Eigen::Matrix<double, 3, 4> corners = vision::hand_marker_corners();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  Configuration<CaptureRobot> q0 = mid_limits<CaptureRobot>();
  q0.head<6>() << 0.0, 2.07, 4.13, 0.50, -1.03, 0.085;
  std::array<Eigen::Isometry3d, CaptureRobot::num_links> links;
  int ee = 0;
  for (int l = 0; l < CaptureRobot::num_links; ++l)
    if (CaptureRobot::link_names[static_cast<std::size_t>(l)] == "j2n6s300_end_effector") ee = l;
  CaptureRobot::link_poses(q0, links);
  const Eigen::Isometry3d H_ER0 = links[static_cast<std::size_t>(ee)];
  const Eigen::Vector3d centre_w = s.H_RW * H_ER0 * Eigen::Vector3d(corners.rowwise().mean());
  const Eigen::Vector3d normal_w = (s.H_RW * H_ER0).linear() * Eigen::Vector3d::UnitX();
  const Eigen::Vector3d look = 0.5 * centre_w;  // between the hand marker and the table marker (the world's origin)
  const Eigen::Vector3d eye = look + 0.6 * (normal_w + Eigen::Vector3d::UnitZ()).normalized();
  Eigen::Matrix3d R;
  R.col(2) = (look - eye).normalized();
  R.col(0) = R.col(2).cross(Eigen::Vector3d::UnitZ()).normalized();
  R.col(1) = R.col(2).cross(R.col(0));
  s.H_CW = Eigen::Isometry3d::Identity();
  s.H_CW.linear() = R;
  s.H_CW.translation() = eye;
  const Eigen::Isometry3d H_WC = s.H_CW.inverse();

  s.capture.intrinsics = k_camera;
  for (int j = 0; j < 6; ++j) s.capture.joint_names.emplace_back(CaptureRobot::joint_names[static_cast<std::size_t>(j)]);
  for (int attempt = 0; static_cast<int>(s.capture.frames.size()) < frames && attempt < 1000; ++attempt) {
    Configuration<CaptureRobot> q = q0;
    if (attempt > 0)
      for (int j : {0, 3, 4, 5}) q[j] += u(rng);
    CaptureRobot::link_poses(q, links);
    const Eigen::Isometry3d H_MW_hand = s.H_RW * links[static_cast<std::size_t>(ee)];
    const Eigen::Matrix<double, 3, 4> in_camera = H_WC * H_MW_hand * corners;
    const Eigen::Vector3d n = (in_camera.col(1) - in_camera.col(0)).cross(in_camera.col(0) - in_camera.col(3));
    if ((in_camera.row(2).array() < 0.2).any() || n.dot(in_camera.col(0)) > -0.3 * n.norm() * in_camera.col(0).norm()) continue;
    bool inside = true;
    for (int c = 0; c < 4; ++c) {
      const Eigen::Vector2d px = k_camera.project(in_camera.col(c));
      inside = inside && px.x() > 20 && px.x() < 620 && px.y() > 20 && px.y() < 460;
    }
    if (!inside) continue;
    cv::Mat image(480, 640, CV_8UC3, cv::Scalar(170, 170, 170));
    draw_marker(image, H_WC, vision::ReferenceMarkers::table_id, 0.05);
    Eigen::Isometry3d H_ME = Eigen::Isometry3d::Identity();  // the hand marker's frame in the end effector's
    H_ME.translation() = corners.rowwise().mean();
    H_ME.linear() << Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX();
    draw_marker(image, H_WC * H_MW_hand * H_ME, vision::ReferenceMarkers::hand_id, 0.05);
    s.capture.frames.push_back(image);
    s.capture.arm_q.push_back(q.head<6>());
  }
  REQUIRE(static_cast<int>(s.capture.frames.size()) == frames);
  std::normal_distribution<double> noise(0.0, 0.001);
  for (int k = 0; k < 30; ++k) {
    Eigen::Isometry3d H_WO = s.H_OW.inverse();
    H_WO.translation() += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    s.capture.headset_marker.time_s.push_back(0.1 * (k + 1));
    s.capture.headset_marker.pose.push_back(H_WO);
  }
  return s;
}


}  // namespace hudor::test
