#pragma once
// The calibration chain of the paper from camera frames (hudor-calibrate): a capture folder of
// frames of the table marker and of the hand marker at several arm poses, the arm's joint angles
// at each, and the headset's views of the table marker, turned into the demonstration format's
// calibration.json (retarget/calibration.hpp): H_CW (camera -> world, the table marker's frame),
// H_RW (robot base -> world: vision::calibrate_robot_base, the hand marker's corners known in the
// end effector's frame and the end effector's pose from the model's FK) and H_OW (headset -> world:
// the headset's views of the table marker averaged). A frame where a marker is not seen, or a fit
// whose reprojection error is above the limit, is refused, naming the frame.
//
// The capture folder (written by hudor-calibrate --live --save DIR, read by --capture DIR):
//   camera.json               the camera's intrinsics (the demonstration format's camera.json)
//   frames/000000.png ...     the camera frames, the arm still at each
//   arm_joints.csv            frame, then one column per arm joint (the model's joint names, rad)
//   table_marker_headset.csv  time_s,x,y,z,qw,qx,qy,qz: the table marker in the headset frame (H_WO)

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "hudor/kinematics/robot_model.hpp"
#include "hudor/retarget/calibration.hpp"
#include "hudor/retarget/demonstration.hpp"
#include "hudor/vision/aruco.hpp"
#include "hudor/vision/calibration_solver.hpp"

namespace hudor::vision {

struct CalibrationCaptureFiles {
  static constexpr const char* camera = "camera.json";
  static constexpr const char* frames = "frames";
  static constexpr const char* arm_joints = "arm_joints.csv";
  static constexpr const char* headset_marker = "table_marker_headset.csv";
};

/// What a calibration capture holds.
struct CalibrationCapture {
  CameraIntrinsics intrinsics;
  std::vector<cv::Mat> frames;          ///< BGR, one per arm pose
  std::vector<std::string> joint_names; ///< the arm's joints (model names), the columns of arm_joints.csv
  std::vector<Eigen::VectorXd> arm_q;   ///< per frame, in joint_names order (rad)
  retarget::PoseStream headset_marker;  ///< H_WO samples: the table marker (world) in the headset frame
};

/// Writes the capture folder (dir must exist); throws CalibrationError or RetargetError naming the file.
inline void write_calibration_capture(const std::filesystem::path& dir, const CalibrationCapture& c) {
  namespace rd = retarget::detail;
  std::filesystem::create_directories(dir / CalibrationCaptureFiles::frames);
  rd::write_text_file(dir / CalibrationCaptureFiles::camera, rd::intrinsics_to_json(c.intrinsics).dump(2) + "\n");
  std::string csv = "frame";
  for (const std::string& name : c.joint_names) csv.append(1, ',').append(name);
  csv += "\n";
  for (std::size_t k = 0; k < c.frames.size(); ++k) {
    const std::filesystem::path file = dir / CalibrationCaptureFiles::frames / retarget::image_frame_name(static_cast<int>(k), ".png");
    write_atomically<CalibrationError>(file, [&](const std::filesystem::path& tmp) {  // tmp keeps the .png extension
      if (!cv::imwrite(tmp.string(), c.frames[k])) throw CalibrationError(file.string() + ": cannot write the frame");
    });
    csv += std::to_string(k);
    for (Eigen::Index j = 0; j < c.arm_q[k].size(); ++j) csv.append(1, ',').append(rd::format_number(c.arm_q[k][j]));
    csv += "\n";
  }
  rd::write_text_file(dir / CalibrationCaptureFiles::arm_joints, csv);
  rd::write_text_file(dir / CalibrationCaptureFiles::headset_marker, rd::pose_stream_csv(c.headset_marker));
}

/// Reads a capture folder; throws (RetargetError, CalibrationError) naming the file, line and field.
[[nodiscard]] inline CalibrationCapture load_calibration_capture(const std::filesystem::path& dir) {
  namespace rd = retarget::detail;
  CalibrationCapture c;
  const std::filesystem::path camera = dir / CalibrationCaptureFiles::camera;
  c.intrinsics = rd::intrinsics_from_json(rd::read_json(camera), camera);
  const rd::CsvTable table = rd::read_csv(dir / CalibrationCaptureFiles::arm_joints);
  const int frame_column = table.require_column("frame");
  for (std::size_t col = 0; col < table.header.size(); ++col)
    if (static_cast<int>(col) != frame_column) c.joint_names.push_back(table.header[col]);
  if (table.rows.empty()) rd::fail(table.file, "no frames: the file has a header line only");
  for (const rd::CsvRow& row : table.rows) {
    const double frame = table.number(row, frame_column);
    if (frame != static_cast<double>(c.frames.size()))
      rd::fail(table.file, "line " + std::to_string(row.line) + ", column 'frame': " + rd::format_number(frame) + " where frame " +
                               std::to_string(c.frames.size()) + " is next");
    Eigen::VectorXd q(static_cast<Eigen::Index>(c.joint_names.size()));
    for (std::size_t j = 0, col = 0; col < table.header.size(); ++col)
      if (static_cast<int>(col) != frame_column) q[static_cast<Eigen::Index>(j++)] = table.number(row, static_cast<int>(col));
    const std::filesystem::path file = dir / CalibrationCaptureFiles::frames / retarget::image_frame_name(static_cast<int>(c.frames.size()), ".png");
    cv::Mat image = cv::imread(file.string(), cv::IMREAD_COLOR);
    if (image.empty()) throw CalibrationError(file.string() + ": missing or not an image");
    c.frames.push_back(std::move(image));
    c.arm_q.push_back(q);
  }
  c.headset_marker = rd::read_pose_stream(dir / CalibrationCaptureFiles::headset_marker);
  return c;
}

struct CalibrationChainOptions {
  int table_id = ReferenceMarkers::table_id;
  int hand_id = ReferenceMarkers::hand_id;
  double marker_length_m = ReferenceMarkers::length_m;
  Eigen::Matrix<double, 3, 4> hand_corners_eef_m = hand_marker_corners();  ///< in the end effector's frame
  std::string end_effector_link = "j2n6s300_end_effector";
  double max_rms_px = 2.0;  ///< a fit (table marker or hand marker) reprojecting worse is refused
  MarkerDetectorOptions detector;
};

/// The calibration and how well it fits.
struct CalibrationChainResult {
  retarget::Calibration calibration;
  double table_rms_px = 0.0;  ///< the table marker's mean corners
  double hand_rms_px = 0.0;   ///< every hand-marker corner over every pose
  int worst_hand_frame = 0;   ///< the frame whose hand-marker corners reproject worst
  double worst_hand_rms_px = 0.0;
  double headset_spread_m = 0.0;    ///< rms distance of the headset's table-marker positions from their mean
  int headset_samples = 0;
};

/// The calibration chain over a capture (see the file comment); `where` names the capture in messages.
template <RobotModel Robot>
[[nodiscard]] CalibrationChainResult calibrate_from_capture(const CalibrationCapture& c, const CalibrationChainOptions& options,
                                                            const std::filesystem::path& where) {
  const auto frame_name = [&](std::size_t k) {
    return (where / CalibrationCaptureFiles::frames / retarget::image_frame_name(static_cast<int>(k), ".png")).string();
  };
  if (c.frames.size() < 3) throw CalibrationError(where.string() + ": " + std::to_string(c.frames.size()) + " frames, need at least 3 arm poses");
  int end_effector = -1;
  for (int l = 0; l < Robot::num_links; ++l)
    if (Robot::link_names[static_cast<std::size_t>(l)] == options.end_effector_link) end_effector = l;
  if (end_effector < 0) throw CalibrationError("the robot model has no link '" + options.end_effector_link + "' (the hand marker's frame)");
  std::vector<int> joint_index;
  for (const std::string& name : c.joint_names) {
    int index = -1;
    for (int j = 0; j < Robot::dof; ++j)
      if (Robot::joint_names[static_cast<std::size_t>(j)] == name) index = j;
    if (index < 0) throw CalibrationError((where / CalibrationCaptureFiles::arm_joints).string() + ": column '" + name + "' is not a joint of the robot model");
    joint_index.push_back(index);
  }

  const MarkerDetector detector(options.detector);
  std::vector<Eigen::Matrix<double, 2, 4>> table_px;
  std::vector<RobotBaseObservation> observations;
  for (std::size_t k = 0; k < c.frames.size(); ++k) {
    const auto table = detector.detect(c.frames[k], options.table_id);
    if (!table) throw CalibrationError(frame_name(k) + ": the table marker (ArUco id " + std::to_string(options.table_id) + ") is not seen");
    const auto hand = detector.detect(c.frames[k], options.hand_id);
    if (!hand) throw CalibrationError(frame_name(k) + ": the hand marker (ArUco id " + std::to_string(options.hand_id) + ") is not seen");
    Configuration<Robot> q = Configuration<Robot>::Zero();
    for (std::size_t j = 0; j < joint_index.size(); ++j) q[joint_index[j]] = c.arm_q[k][static_cast<Eigen::Index>(j)];
    std::array<Eigen::Isometry3d, Robot::num_links> poses;
    Robot::link_poses(q, poses);
    table_px.push_back(table->corners_px);
    observations.push_back({poses[static_cast<std::size_t>(end_effector)], hand->corners_px});
  }
  const RobotBaseCalibration base = calibrate_robot_base(table_px, options.marker_length_m, observations, options.hand_corners_eef_m, c.intrinsics);

  CalibrationChainResult r;
  r.calibration.H_RW = base.H_RW;
  r.calibration.H_CW = base.H_CW;
  r.table_rms_px = base.table_rms_px;
  r.hand_rms_px = base.hand_rms_px;
  const Eigen::Isometry3d H_RC = base.H_CW.inverse() * base.H_RW;
  for (std::size_t k = 0; k < observations.size(); ++k) {
    const Eigen::Matrix2Xd px = project_points(H_RC * observations[k].H_ER * options.hand_corners_eef_m, c.intrinsics);
    const double rms = std::sqrt((px - observations[k].hand_px).colwise().squaredNorm().mean());
    if (rms > r.worst_hand_rms_px) {
      r.worst_hand_rms_px = rms;
      r.worst_hand_frame = static_cast<int>(k);
    }
  }
  if (!(r.table_rms_px <= options.max_rms_px))
    throw CalibrationError(where.string() + ": the table marker's pose reprojects with " + std::to_string(r.table_rms_px) + " px rms, more than " +
                           std::to_string(options.max_rms_px) + " (the camera or the marker moved between the frames?)");
  if (!(r.hand_rms_px <= options.max_rms_px))
    throw CalibrationError(where.string() + ": the robot-base fit reprojects the hand marker with " + std::to_string(r.hand_rms_px) +
                           " px rms, more than " + std::to_string(options.max_rms_px) + "; the worst frame is " + frame_name(static_cast<std::size_t>(r.worst_hand_frame)) +
                           " (" + std::to_string(r.worst_hand_rms_px) + " px): is the hand marker where the end effector's corners say, and the joint angles of that frame right?");

  const retarget::PoseStream& H_WO = c.headset_marker;
  if (H_WO.size() < 1)
    throw CalibrationError((where / CalibrationCaptureFiles::headset_marker).string() + ": no view of the table marker from the headset");
  r.calibration.H_OW = retarget::headset_to_world_from_table_marker(H_WO, 0, H_WO.size());
  r.headset_samples = H_WO.size();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Isometry3d& H : H_WO.pose) mean += H.translation() / H_WO.size();
  for (const Eigen::Isometry3d& H : H_WO.pose) r.headset_spread_m += (H.translation() - mean).squaredNorm() / H_WO.size();
  r.headset_spread_m = std::sqrt(r.headset_spread_m);
  return r;
}

}  // namespace hudor::vision
