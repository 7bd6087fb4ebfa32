// hudor-calibrate --capture DIR --out FILE [--max-rms-px P] [--hand-marker X,Y,Z] [--force]
// hudor-calibrate --live --save DIR --out FILE [--start Q1,...,Q6] [--poses N] [--spread-rad R] [--seed S] [--max-rms-px P] [--hand-marker X,Y,Z] [--force]
// The paper's calibration chain from camera frames of the ArUco markers (vision/calibration_capture.hpp):
// the table marker (the world frame) gives the camera's pose H_CW, the hand marker on the end
// effector at several arm poses gives the robot base's H_RW, the headset's views of the table marker
// give H_OW; all three go to FILE in the demonstration format's calibration.json. --capture reads a
// capture folder (its layout: vision/calibration_capture.hpp). --live captures one on the robot
// through the ROS bridge (ros/calibration_capture.hpp; ROS_MASTER_URI, the drivers' topics of
// docs/real_robot.md): it moves the arm, at 0.2 of its velocity limits through the safety layer, to
// --poses N (default 12) poses within --spread-rad R (default 0.2) of where the operator left it
// or of --start (the arm's joint angles, rad, driver order: the hand marker in the camera's view,
// facing it; the arm goes there first and back at the end), keeps the frames where both markers are seen, brings the
// arm back, writes the capture to --save DIR (a folder that holds files is refused unless --force)
// and calibrates from it. A frame where a marker is not seen,
// or a fit reprojecting worse than --max-rms-px (default 2), is refused naming the frame. --hand-marker: the hand marker's centre in the end effector's frame (m;
// the marker's plane is x = X, its x along the end effector's y), 0.034,0,-0.07 by default.

#include <filesystem>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "hudor/core/app_main.hpp"
#include "hudor/core/files.hpp"
#include "hudor/retarget/calibration.hpp"
#include "hudor/robots/hand_traits.hpp"
#include "hudor/robots/jaco_allegro.hpp"
#include "hudor/vision/calibration_capture.hpp"
#if HUDOR_WITH_ROS
#include "hudor/ros/calibration_capture.hpp"
#endif

namespace {

using Robot = hudor::robots::JacoAllegro;
namespace fs = std::filesystem;
namespace vi = hudor::vision;

constexpr const char* k_usage =
    "usage: hudor-calibrate --capture DIR --out FILE [--max-rms-px P] [--hand-marker X,Y,Z] [--force]\n"
    "       hudor-calibrate --live --save DIR --out FILE [--start Q1,...,Q6] [--poses N] [--spread-rad R] [--seed S] [--max-rms-px P] [--hand-marker X,Y,Z] [--force]";

std::vector<double> parse_numbers(const std::string& flag, const std::string& text, const std::string& unit) {
  std::vector<double> out;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (item.empty() || used != item.size() || !std::isfinite(v))
      throw hudor::ArgumentError(flag + " '" + text + "': '" + item + "' is not a finite number (" + unit + ")");
    out.push_back(v);
  }
  return out;
}

Eigen::Vector3d parse_point(const std::string& flag, const std::string& text) {
  std::vector<double> p;
  try {
    p = parse_numbers(flag, text, "m");
  } catch (const hudor::ArgumentError&) {
    p.clear();  // named below, as three numbers
  }
  if (p.size() != 3) throw hudor::ArgumentError(flag + " '" + text + "' is not X,Y,Z (three finite numbers, m)");
  return {p[0], p[1], p[2]};
}

std::string pose_text(const Eigen::Isometry3d& H) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(4) << "t = (" << H.translation().x() << ", " << H.translation().y() << ", " << H.translation().z()
    << ") m, rotation " << std::setprecision(2) << Eigen::AngleAxisd(H.linear()).angle() * 180.0 / M_PI << " deg";
  return s.str();
}

int run(int argc, char** argv) {
  const hudor::Arguments args(argc, argv, {"--out", "--capture", "--save", "--max-rms-px", "--hand-marker", "--start", "--poses", "--spread-rad", "--seed"},
                              {"--force", "--live"});
  const fs::path out = args.required("--out");
  const bool live = args.has("--live");
  if (live == args.has("--capture")) throw hudor::ArgumentError("give one of --capture DIR (a capture folder) and --live (capture on the robot)");
  for (const char* flag : {"--save", "--start", "--poses", "--spread-rad", "--seed"})
    if (!live && args.has(flag)) throw hudor::ArgumentError(std::string(flag) + " is an option of --live");
  vi::CalibrationChainOptions options;
  options.max_rms_px = args.positive("--max-rms-px", options.max_rms_px);
  if (const auto centre = args.get("--hand-marker")) options.hand_corners_eef_m = vi::hand_marker_corners(parse_point("--hand-marker", *centre));
  hudor::check_writable_file<vi::CalibrationError>(out, "--out");
  std::error_code ec;
  if (fs::exists(out, ec) && !args.has("--force")) throw vi::CalibrationError(out.string() + " exists: pass --force to replace it, or choose another --out");

  fs::path where;
  vi::CalibrationCapture capture;
  if (live) {
#if HUDOR_WITH_ROS
    hudor::ros::LiveCaptureOptions live_options;
    live_options.poses = args.integer("--poses", live_options.poses, 3, 1000);
    live_options.max_attempts = 3 * live_options.poses;
    live_options.spread_rad = args.positive_at_most("--spread-rad", live_options.spread_rad, 1.0);
    live_options.seed = args.unsigned_integer("--seed", live_options.seed);
    if (const auto start = args.get("--start")) live_options.start_arm = parse_numbers("--start", *start, "rad");
    live_options.chain = options;
    where = args.required("--save");
    hudor::check_output_not_input<vi::CalibrationError>(where, "--save", out, "--out", false);
    hudor::StagedDirectory staged(where, args.has("--force"), "--save");
    std::cerr << "hudor-calibrate: capturing " << live_options.poses << " arm poses through " << live_options.environment.arm.velocity_topic << "\n";
    capture = hudor::ros::capture_calibration_live<Robot>(live_options, [&](const hudor::ros::LiveCaptureProgress& p) {
      std::cerr << "hudor-calibrate: pose " << p.attempt << ": " << p.what << " (" << p.kept << " of " << live_options.poses << ")" << std::endl;
    });
    vi::write_calibration_capture(staged.path(), capture);
    staged.commit();
    std::cerr << "hudor-calibrate: the capture -> " << where.string() << "\n";
#else
    throw hudor::ArgumentError("--live: this build has no ROS bridge (hudor::ros: ROS 1 was not found, scripts/deps.sh)");
#endif
  } else {
    where = args.required("--capture");
    capture = vi::load_calibration_capture(where);
  }
  const vi::CalibrationChainResult r = vi::calibrate_from_capture<Robot>(capture, options, where);
  hudor::retarget::save_calibration(out, r.calibration);
  std::cout << std::fixed << std::setprecision(2) << "hudor-calibrate: " << capture.frames.size() << " frames: the table marker reprojects with "
            << r.table_rms_px << " px rms, the hand marker with " << r.hand_rms_px << " px (the worst frame " << r.worst_hand_frame << ": "
            << r.worst_hand_rms_px << " px); " << r.headset_samples << " headset views, spread " << 1e3 * r.headset_spread_m << " mm\n"
            << "  H_CW (camera -> world)     " << pose_text(*r.calibration.H_CW) << "\n"
            << "  H_RW (robot base -> world) " << pose_text(r.calibration.H_RW) << "\n"
            << "  H_OW (headset -> world)    " << pose_text(r.calibration.H_OW) << "\n"
            << "-> " << out.string() << "\n";
  return hudor::ExitStatus::ok;
}

}  // namespace

int main(int argc, char** argv) { return hudor::run_main("hudor-calibrate", k_usage, argc, argv, run, hudor::Signals::stop_at_safe_point); }
