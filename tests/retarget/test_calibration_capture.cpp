// hudor-calibrate's chain (vision/calibration_capture.hpp) on a capture folder of synthetic frames
// (synthetic_calibration_capture.hpp): the chain recovers H_CW, H_RW and H_OW, and refuses a frame
// where a marker is missing or whose joint angles do not fit, naming it.

#include <cmath>
#include <filesystem>

#include <catch2/catch.hpp>

#include "synthetic_calibration_capture.hpp"

using namespace hudor;
using namespace hudor::test;
using Robot = robots::JacoAllegro;

TEST_CASE("the calibration chain recovers H_CW, H_RW and H_OW from a capture folder of marker frames", "[vision][calibration]") {
  const SyntheticSetUp s = synthetic_capture(6);
  const auto dir = test::scratch_dir("calibration_capture");
  vision::write_calibration_capture(dir, s.capture);
  const vision::CalibrationCapture loaded = vision::load_calibration_capture(dir);
  REQUIRE(loaded.frames.size() == 6);
  CHECK(loaded.joint_names == s.capture.joint_names);
  CHECK(loaded.arm_q[3].isApprox(s.capture.arm_q[3], 1e-15));
  const auto r = vision::calibrate_from_capture<Robot>(loaded, {}, dir);
  INFO("table " << r.table_rms_px << " px, hand " << r.hand_rms_px << " px");
  CHECK(r.table_rms_px < 0.5);
  CHECK(r.hand_rms_px < 0.5);
  // The detector's corner error (measured here against the true projections: 0.66 px at the worst
  // corner of the 51 px table marker) sets how well the poses can be known: the table marker's
  // tilt is the least observable (a 5 cm marker 0.6 m away turns by 1 degree for a few hundredths
  // of a pixel at its corners), and H_RW inherits it through H_CW.
  // Measured: H_CW 10 mm and 0.84 deg off, H_RW 9 mm and 0.80 deg, the base in the camera's frame
  // (H_RC, fitted to the hand marker over every pose) 7 mm and 0.32 deg.
  const vision::MarkerDetector detector;
  const auto table = detector.detect(s.capture.frames[0], vision::ReferenceMarkers::table_id);
  REQUIRE(table);
  const Eigen::Matrix3Xd table_corners = retarget::marker_corners(vision::ReferenceMarkers::length_m);
  const Eigen::Matrix2Xd truth = vision::project_points(s.H_CW.inverse() * table_corners, k_camera);
  const double corner_error_px = (table->corners_px - truth).colwise().norm().maxCoeff();
  const Eigen::Isometry3d H_RC = r.calibration.H_CW->inverse() * r.calibration.H_RW, H_RC_true = s.H_CW.inverse() * s.H_RW;
  const double cw_m = (r.calibration.H_CW->translation() - s.H_CW.translation()).norm(), cw_deg = angle_deg(r.calibration.H_CW->linear(), s.H_CW.linear());
  const double rw_m = (r.calibration.H_RW.translation() - s.H_RW.translation()).norm(), rw_deg = angle_deg(r.calibration.H_RW.linear(), s.H_RW.linear());
  const double rc_m = (H_RC.translation() - H_RC_true.translation()).norm(), rc_deg = angle_deg(H_RC.linear(), H_RC_true.linear());
  INFO("corner error " << corner_error_px << " px; H_CW " << cw_m << " m " << cw_deg << " deg; H_RW " << rw_m << " m " << rw_deg << " deg; H_RC " << rc_m
                       << " m " << rc_deg << " deg");
  CHECK(corner_error_px < 1.0);
  CHECK(cw_m < 0.015);
  CHECK(cw_deg < 1.5);
  CHECK(rw_m < 0.015);
  CHECK(rw_deg < 1.5);
  CHECK(rc_m < 0.01);
  CHECK(rc_deg < 0.6);
  CHECK((r.calibration.H_OW.translation() - s.H_OW.translation()).norm() < 0.002);
  CHECK(r.headset_samples == 30);
  CHECK(r.headset_spread_m == Approx(0.001 * std::sqrt(3.0)).epsilon(0.3));
}

TEST_CASE("a capture frame where the hand marker is not seen is refused, naming the frame", "[vision][calibration]") {
  SyntheticSetUp s = synthetic_capture(4);
  s.capture.frames[2].setTo(cv::Scalar(170, 170, 170));  // nothing in view
  CHECK_THROWS_WITH(vision::calibrate_from_capture<Robot>(s.capture, {}, "capture"),
                    Catch::Contains("capture/frames/000002.png: the table marker (ArUco id 189) is not seen"));
  s = synthetic_capture(4);
  cv::rectangle(s.capture.frames[1], cv::Rect(0, 0, 640, 480), cv::Scalar(170, 170, 170), cv::FILLED);
  draw_marker(s.capture.frames[1], s.H_CW.inverse(), vision::ReferenceMarkers::table_id, 0.05);  // the table marker only
  CHECK_THROWS_WITH(vision::calibrate_from_capture<Robot>(s.capture, {}, "capture"),
                    Catch::Contains("capture/frames/000001.png: the hand marker (ArUco id 181) is not seen"));
}

TEST_CASE("a frame whose joint angles do not fit fails the robot-base fit, named as the worst", "[vision][calibration]") {
  SyntheticSetUp s = synthetic_capture(6);
  s.capture.arm_q[4][0] += 0.05;  // the base joint 3 degrees off in frame 4
  CHECK_THROWS_WITH(vision::calibrate_from_capture<Robot>(s.capture, {}, "capture"),
                    Catch::Contains("reprojects the hand marker with") && Catch::Contains("the worst frame is capture/frames/000004.png"));
}
