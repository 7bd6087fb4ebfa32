// hudor-calibrate --capture DIR --out FILE [--max-rms-px P] [--hand-marker X,Y,Z] [--force]
// The paper's calibration chain from camera frames of the ArUco markers (vision/calibration_capture.hpp):
// the table marker (the world frame) gives the camera's pose H_CW, the hand marker on the end
// effector at several arm poses gives the robot base's H_RW, the headset's views of the table marker
// give H_OW; all three go to FILE in the demonstration format's calibration.json. --capture reads a
// capture folder (its layout: vision/calibration_capture.hpp). A frame where a marker is not seen,
// or a fit reprojecting worse than --max-rms-px (default 2), is refused naming the frame. --hand-marker: the hand marker's centre in the end effector's frame (m;
// the marker's plane is x = X, its x along the end effector's y), 0.034,0,-0.07 by default.

#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>

#include "hudor/core/app_main.hpp"
#include "hudor/core/files.hpp"
#include "hudor/retarget/calibration.hpp"
#include "hudor/robots/hand_traits.hpp"
#include "hudor/robots/jaco_allegro.hpp"
#include "hudor/vision/calibration_capture.hpp"

namespace {

using Robot = hudor::robots::JacoAllegro;
namespace fs = std::filesystem;
namespace vi = hudor::vision;

constexpr const char* k_usage =
    "usage: hudor-calibrate --capture DIR --out FILE [--max-rms-px P] [--hand-marker X,Y,Z] [--force]";

Eigen::Vector3d parse_point(const std::string& flag, const std::string& text) {
  std::stringstream in(text);
  Eigen::Vector3d p;
  char comma1 = 0, comma2 = 0;
  if (!(in >> p.x() >> comma1 >> p.y() >> comma2 >> p.z()) || comma1 != ',' || comma2 != ',' || !in.eof() || !p.allFinite())
    throw hudor::ArgumentError(flag + " '" + text + "' is not X,Y,Z (three finite numbers, m)");
  return p;
}

std::string pose_text(const Eigen::Isometry3d& H) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(4) << "t = (" << H.translation().x() << ", " << H.translation().y() << ", " << H.translation().z()
    << ") m, rotation " << std::setprecision(2) << Eigen::AngleAxisd(H.linear()).angle() * 180.0 / M_PI << " deg";
  return s.str();
}

int run(int argc, char** argv) {
  const hudor::Arguments args(argc, argv, {"--out", "--capture", "--max-rms-px", "--hand-marker"}, {"--force"});
  const fs::path out = args.required("--out");
  const fs::path where = args.required("--capture");
  vi::CalibrationChainOptions options;
  options.max_rms_px = args.positive("--max-rms-px", options.max_rms_px);
  if (const auto centre = args.get("--hand-marker")) options.hand_corners_eef_m = vi::hand_marker_corners(parse_point("--hand-marker", *centre));
  hudor::check_writable_file<vi::CalibrationError>(out, "--out");
  std::error_code ec;
  if (fs::exists(out, ec) && !args.has("--force")) throw vi::CalibrationError(out.string() + " exists: pass --force to replace it, or choose another --out");

  const vi::CalibrationCapture capture = vi::load_calibration_capture(where);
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
