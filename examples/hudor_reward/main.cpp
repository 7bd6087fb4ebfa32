// hudor-reward: the object-oriented reward of a robot rollout against a human demonstration,
// from two point-track files (X.npy, with X.vis.npy beside it when present).
//   hudor-reward --human H.npy --robot R.npy [--rotation] [--last K] [--align truncate|resample]
//                [--image-size W,H] [--min-visible N] [--unknown refuse|hold] [--json]
// Prints one reward per frame and the total; with --json exactly one object
// {"rewards": [...], "total": ...}. Bad arguments exit 2, unusable inputs 1, each with one line;
// a result that is not finite (coordinates so large that the motion overflows) is an error, never
// printed. --align truncate warns on stderr when it drops frames of the longer trajectory.
// A frame whose object position is unknown (fewer than --min-visible points visible in it and in
// the first frame: the tracker lost the object) is refused with one line per such frame (exit 1),
// or, with --unknown hold, scored at the motion of the last known frame before it (one line per
// such frame on stderr says so).

#include <charconv>
#include <iostream>
#include <string>
#include <utility>

#include "hudor/core/app_main.hpp"
#include "hudor/reward/object_rewards.hpp"
#include "hudor/tracking/tracks_io.hpp"

namespace {


constexpr const char* k_usage =
    "usage: hudor-reward --human H.npy --robot R.npy [--rotation] [--last K] [--align truncate|resample] "
    "[--image-size W,H] [--min-visible N] [--visible-only] [--unknown refuse|hold] [--json]";

// The shortest text that reads back as the same double (the values are finite: object_rewards checks).
std::string number(double x) {
  if (x == 0.0) x = 0.0;  // print a zero reward as 0, not -0
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, x);
  return std::string(buffer, result.ptr);
}

int run(int argc, char** argv) {
  const hudor::Arguments args(argc, argv, {"--human", "--robot", "--last", "--align", "--image-size", "--min-visible", "--unknown"}, {"--rotation", "--visible-only", "--json"});
  const std::string human_file = args.required("--human"), robot_file = args.required("--robot");
  hudor::reward::RewardOptions reward;
  hudor::reward::MotionOptions motion;
  reward.rotation = args.has("--rotation");
  reward.last_frames = args.integer("--last", 0, 1, hudor::SizeBounds::frames);
  reward.alignment = args.choice("--align", "truncate", {"truncate", "resample"}) == "truncate" ? hudor::reward::Alignment::truncate
                                                                                               : hudor::reward::Alignment::resample;
  motion.points.min_visible_points = args.integer("--min-visible", motion.points.min_visible_points, 1, hudor::SizeBounds::grid * hudor::SizeBounds::grid);
  // Every point at its tracked position, as hudor-train's rewards score it; or the visible ones only.
  motion.points.use_occluded_estimates = !args.has("--visible-only");
  if (const auto size = args.get("--image-size")) {
    const auto comma = size->find(',');
    if (comma == std::string::npos) throw hudor::ArgumentError("--image-size '" + *size + "' is not W,H");
    hudor::reward::ImageNormalisation normalisation;
    const auto side = [&](const std::string& text, const char* name) {
      int value = 0;
      const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
      if (text.empty() || ec != std::errc() || end != text.data() + text.size() || value < 1 || value > hudor::SizeBounds::image_px)
        throw hudor::ArgumentError("--image-size '" + *size + "': " + name + " is not an integer in [1, " + std::to_string(hudor::SizeBounds::image_px) + "]");
      return value;
    };
    normalisation.width_px = side(size->substr(0, comma), "W");
    normalisation.height_px = side(size->substr(comma + 1), "H");
    motion.normalisation = normalisation;
  }
  const bool hold_unknown = args.choice("--unknown", "refuse", {"refuse", "hold"}) == "hold";
  const bool json = args.has("--json");

  const auto human = hudor::tracking::read_tracks<double>(human_file);
  const auto robot = hudor::tracking::read_tracks<double>(robot_file);
  // Every unknown frame is named: refused by default, or scored at the last known motion.
  int unknown = 0;
  for (const auto& [file, tracks] : {std::pair{&human_file, &human}, std::pair{&robot_file, &robot}}) {
    for (const auto& u : hudor::reward::unknown_frames(*tracks, motion, *file)) {
      std::cerr << "hudor-reward: " << *file << ": field 'visible': frame " << u.frame << " has " << u.visible_points
                << " points visible in it and in the first frame, fewer than " << motion.points.min_visible_points
                << ": the object's position is unknown" << (hold_unknown ? ", scored at the last known frame's motion" : "") << '\n';
      ++unknown;
    }
  }
  if (unknown > 0 && !hold_unknown) {
    std::cerr << "hudor-reward: " << unknown << " unknown frames refused (--unknown hold scores each at the last known frame's motion)\n";
    return hudor::ExitStatus::error;
  }
  const auto human_motion = hudor::reward::object_motion_holding_unknown(human, motion, human_file);
  const auto robot_motion = hudor::reward::object_motion_holding_unknown(robot, motion, robot_file);
  const Eigen::VectorXd rewards = hudor::reward::object_rewards(human_motion, robot_motion, reward, human_file + " against " + robot_file);
  if (reward.alignment == hudor::reward::Alignment::truncate && human.num_frames() != robot.num_frames())
    std::cerr << "hudor-reward: warning: --align truncate scores the first " << rewards.size() << " frames only (" << human_file << " has "
              << human.num_frames() << ", " << robot_file << " " << robot.num_frames() << "); --align resample compares whole trajectories\n";
  const double total = hudor::reward::checked_total(rewards, human_file + " against " + robot_file);
  if (json) {
    std::string out = "{\"rewards\": [";
    for (Eigen::Index t = 0; t < rewards.size(); ++t) out += (t ? ", " : "") + number(rewards(t));
    std::cout << out << "], \"total\": " << number(total) << "}\n";
  } else {
    std::cout << "# frame reward\n";
    for (Eigen::Index t = 0; t < rewards.size(); ++t) std::cout << t << ' ' << number(rewards(t)) << '\n';
    std::cout << "total " << number(total) << '\n';
  }
  return hudor::ExitStatus::ok;
}

}  // namespace

int main(int argc, char** argv) { return hudor::run_main("hudor-reward", k_usage, argc, argv, run); }
