// ArUco detection and pose, the camera-based robot-base calibration, and demonstration frames
// (hudor::vision, OpenCV).

#include <cmath>
#include <random>
#include <utility>
#include <vector>

#include <catch2/catch.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "hudor/vision/aruco.hpp"
#include "hudor/vision/calibration_solver.hpp"
#include "hudor/vision/demonstration_frames.hpp"
#include "marker_rendering.hpp"
#include "retarget_test_data.hpp"

using namespace hudor;
using hudor::test::angle_deg;
using hudor::test::k_camera;
using hudor::test::make_pose;
using hudor::test::render_marker;

namespace {

// Pinhole projection written out (no OpenCV), the reference for the solvers.
Eigen::Vector2d pinhole(const retarget::CameraIntrinsics& K, const Eigen::Vector3d& p) {
  return {K.fx_px * p.x() / p.z() + K.cx_px, K.fy_px * p.y() / p.z() + K.cy_px};
}

}  // namespace

TEST_CASE("a marker pose from exact corners reproduces the pose", "[vision][calibration]") {
  const Eigen::Isometry3d H_MC = make_pose(2.7, 0.3, 0.2, 0.03, -0.02, 0.4);
  const Eigen::Matrix<double, 3, 4> corners = retarget::marker_corners(0.05);
  vision::MarkerDetection d;
  for (int c = 0; c < 4; ++c) d.corners_px.col(c) = pinhole(k_camera, H_MC * Eigen::Vector3d(corners.col(c)));
  for (auto method : {vision::PnpMethod::ippe_square, vision::PnpMethod::sqpnp}) {
    const auto pose = vision::estimate_marker_pose(d, 0.05, k_camera, method);
    CHECK(pose.H_XC.isApprox(H_MC, 1e-6));
    CHECK(pose.rms_px < 1e-6);
  }
}

TEST_CASE("a marker pose under lens distortion is recovered through the distortion model", "[vision][calibration]") {
  retarget::CameraIntrinsics K = k_camera;
  K.distortion = {-0.12, 0.05, 0.001, -0.0007, 0.0};
  const Eigen::Isometry3d H_MC = make_pose(M_PI - 0.3, 0.2, 0.5, 0.12, -0.08, 0.45);  // off-centre, where distortion is large
  vision::MarkerDetection d;
  d.corners_px = vision::project_points(H_MC * retarget::marker_corners(0.05), K);
  // The distorted corners differ from the pinhole ones by pixels, so ignoring the model would show.
  CHECK((d.corners_px.col(0) - pinhole(K, H_MC * Eigen::Vector3d(retarget::marker_corners(0.05).col(0)))).norm() > 1.0);
  const auto pose = vision::estimate_marker_pose(d, 0.05, K);
  CHECK(pose.H_XC.isApprox(H_MC, 1e-6));
}

TEST_CASE("the camera is located from rendered views of the table marker", "[vision][calibration]") {
  const Eigen::Isometry3d H_WC = make_pose(M_PI - 0.35, 0.1, 0.3, -0.02, 0.03, 0.38);
  std::vector<cv::Mat> images;
  for (int i = 0; i < 5; ++i) images.push_back(render_marker(H_WC, k_camera, vision::ReferenceMarkers::table_id, 0.05, 1.0, 3.0, 100 + i));
  const auto camera = vision::locate_camera(images, vision::MarkerDetector{}, vision::ReferenceMarkers::table_id, 0.05, k_camera);
  const Eigen::Isometry3d H_CW = H_WC.inverse();
  CHECK((camera.H_CW.translation() - H_CW.translation()).norm() < 0.005);
  CHECK(angle_deg(camera.H_CW.rotation(), H_CW.rotation()) < 0.5);
  images.emplace_back(480, 640, CV_8UC1, cv::Scalar(255));
  test::require_error_with_type<vision::CalibrationError>(
      [&] { (void)vision::locate_camera(images, vision::MarkerDetector{}, vision::ReferenceMarkers::table_id, 0.05, k_camera); },
      {"image 5", "table marker 189 not found"});
}

TEST_CASE("synthetic marker images recover the pose within 5 mm and 0.5 degrees", "[vision][calibration]") {
  const vision::MarkerDetector detector;
  // Rotations about x of ~180 degrees face the marker to the camera; tilts up to 40 degrees.
  const std::vector<Eigen::Isometry3d> poses{make_pose(M_PI, 0.0, 0.0, 0.0, 0.0, 0.35),
                                             make_pose(M_PI - 0.5, 0.2, 0.3, 0.04, -0.03, 0.40),
                                             make_pose(M_PI + 0.4, -0.45, -1.0, -0.06, 0.05, 0.45),
                                             make_pose(M_PI + 0.7, 0.1, 2.0, 0.02, 0.06, 0.30)};
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const cv::Mat image = render_marker(poses[i], k_camera, vision::ReferenceMarkers::table_id, 0.05, 1.0, 3.0, 11 + i);
    const auto found = detector.detect(image, vision::ReferenceMarkers::table_id);
    INFO("pose " << i);
    REQUIRE(found.has_value());
    const auto pose = vision::estimate_marker_pose(*found, 0.05, k_camera);
    CHECK((pose.H_XC.translation() - poses[i].translation()).norm() < 0.005);
    CHECK(angle_deg(pose.H_XC.rotation(), poses[i].rotation()) < 0.5);
    CHECK(pose.rms_px < 0.5);
  }
}

TEST_CASE("the table marker is detected in every frame of both real videos", "[vision][calibration][real]") {
  HUDOR_REQUIRE_SHARED("data/real/card_sliding_human.mp4");
  HUDOR_REQUIRE_SHARED("data/real/card_sliding_robot.mp4");
  const vision::MarkerDetector detector;
  const std::vector<std::pair<const char*, int>> videos{{"card_sliding_human.mp4", 98}, {"card_sliding_robot.mp4", 99}};
  for (const auto& [name, expected_frames] : videos) {
    cv::VideoCapture video((test::shared_dir() / "data/real" / name).string());
    REQUIRE(video.isOpened());
    int frames = 0;
    for (cv::Mat frame; video.read(frame); ++frames) {
      INFO(name << " frame " << frames);
      const auto table = detector.detect(frame, vision::ReferenceMarkers::table_id);
      REQUIRE(table.has_value());
      // The README: the top-left corner at about pixel (215, 404) in every frame.
      CHECK((table->corners_px.col(0) - Eigen::Vector2d(215, 404)).norm() < 3.0);
    }
    CHECK(frames == expected_frames);  // the README's frame counts
  }
}

TEST_CASE("the robot base calibration recovers H_RW and H_CW from noisy pixels", "[vision][calibration]") {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> pixel_noise(0.0, 0.3);
  const Eigen::Isometry3d H_CW_true = make_pose(-2.4, 0.05, 0.1, 0.05, -0.3, 0.45);   // camera above the table, looking down-forward
  const Eigen::Isometry3d H_RW_true = make_pose(0.0, 0.0, M_PI / 2, 0.35, -0.05, 0.0); // robot base on the table
  const Eigen::Isometry3d H_RC_true = H_CW_true.inverse() * H_RW_true;
  Eigen::Matrix<double, 3, 4> hand_corners;
  hand_corners << 0.034, 0.034, 0.034, 0.034, -0.025, 0.025, 0.025, -0.025, -0.045, -0.045, -0.095, -0.095;

  const auto noisy_projection = [&](const Eigen::Matrix<double, 3, 4>& points_camera) {
    Eigen::Matrix<double, 2, 4> px;
    for (int c = 0; c < 4; ++c)
      px.col(c) = pinhole(k_camera, Eigen::Vector3d(points_camera.col(c))) + Eigen::Vector2d(pixel_noise(rng), pixel_noise(rng));
    return px;
  };
  std::vector<Eigen::Matrix<double, 2, 4>> table;
  const Eigen::Isometry3d H_WC_true = H_CW_true.inverse();
  for (int i = 0; i < 50; ++i) table.push_back(noisy_projection(H_WC_true * retarget::marker_corners(0.05)));

  std::vector<vision::RobotBaseObservation> observations;
  while (observations.size() < 50) {
    // End-effector poses in a workspace in front of the robot; keep those whose marker faces the camera.
    const Eigen::Isometry3d H_ER = make_pose(u(rng), u(rng), u(rng), 0.1 * u(rng), 0.4 + 0.15 * u(rng), 0.25 + 0.1 * u(rng));
    const Eigen::Matrix<double, 3, 4> in_camera = H_RC_true * H_ER * hand_corners;
    const Eigen::Vector3d normal = (in_camera.col(1) - in_camera.col(0)).cross(in_camera.col(3) - in_camera.col(0));
    if ((in_camera.row(2).array() < 0.1).any() || normal.dot(in_camera.col(0)) < 0.0) continue;
    const Eigen::Matrix<double, 2, 4> px = noisy_projection(in_camera);
    if ((px.row(0).array() < 0).any() || (px.row(0).array() > 639).any() || (px.row(1).array() < 0).any() || (px.row(1).array() > 479).any())
      continue;
    observations.push_back({H_ER, px});
  }
  const auto result = vision::calibrate_robot_base(table, 0.05, observations, hand_corners, k_camera);
  CHECK((result.H_CW.translation() - H_CW_true.translation()).norm() < 0.003);
  CHECK(angle_deg(result.H_CW.rotation(), H_CW_true.rotation()) < 0.3);
  CHECK((result.H_RW.translation() - H_RW_true.translation()).norm() < 0.005);
  CHECK(angle_deg(result.H_RW.rotation(), H_RW_true.rotation()) < 0.3);
  CHECK(result.hand_rms_px == Approx(0.3 * std::sqrt(2.0)).epsilon(0.25));  // the injected noise, per corner
  CHECK(result.table_rms_px < 0.3);
}

TEST_CASE("demonstration frames written as images and as a video read back with their count", "[vision][demonstration]") {
  for (auto source : {retarget::FrameSource::images, retarget::FrameSource::video}) {
    auto demo = test::make_demonstration(60, false);
    demo.frames.source = source;
    demo.frames.path = source == retarget::FrameSource::images ? "frames" : "video.mp4";
    demo.intrinsics.width_px = 160;
    demo.intrinsics.height_px = 120;
    std::vector<cv::Mat> frames;
    for (int k = 0; k < demo.frames.size(); ++k) frames.emplace_back(120, 160, CV_8UC3, cv::Scalar(4 * k, 100, 200));
    const auto dir = test::scratch_dir(source == retarget::FrameSource::images ? "frames_images" : "frames_video");
    retarget::write_demonstration(dir, demo);
    vision::write_demonstration_frames(dir, demo, frames, 30.0);
    const auto loaded = retarget::load_demonstration(dir);
    REQUIRE_NOTHROW(vision::check_demonstration_frames(dir, loaded));
    vision::DemonstrationFrameReader reader(dir, loaded);
    const cv::Mat first = reader.next();
    REQUIRE(first.size() == cv::Size(160, 120));
    CHECK(std::abs(first.at<cv::Vec3b>(60, 80)[2] - 200) <= 3);

    auto fewer = loaded;
    fewer.frames.time_s.pop_back();
    test::require_error_with([&] { vision::check_demonstration_frames(dir, fewer); },
                             {demo.frames.path.string(), std::to_string(demo.frames.size()) + " frames", "frames without timestamps"});
  }
}
