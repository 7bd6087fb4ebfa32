// hudor-gap --demo DIR [--task T] [--levels N] [--starts N] [--json] [--out FILE] [--force] [--grid G] [--tasks DIR] [--robot URDF]
// The gap diagnostic (hudor/experiment/gap_diagnostic.hpp): replays the retargeted demonstration with
// constant corrections of the fingertip targets on a grid of N values per explored axis (default
// 5) inside the task's exploration mask and residual limit, and reports which corrections succeed,
// the best measure and the HuDOR reward of each: before any training, can a residual within this
// mask and limit solve the task at all? --starts N plays each correction from dev starts 0..N-1
// (experiment/start_sets.hpp: the set for choices, never a test start), with the detected object
// offset; by default the demonstration's own start. --json prints one object, and --out FILE writes it
// (an existing FILE only with --force; hudor-eval's constant method reads RUNS/constant/gap.json):
//   {"format": "hudor-gap", "task", "demo_hash", "residual_limit_m", "levels", "starts", "start_set",
//    "start_seeds", "episodes", "axes", "corrections": [{"correction_m", "evaluations", "successes",
//    "measure_mean", "measure_min", "reward_mean"}], "succeeding", "best" (the highest mean measure),
//    "best_success" (the most successes), "best_reward" (the highest HuDOR reward), "zero" (no correction)}

#include <filesystem>
#include <iomanip>
#include <optional>
#include <iostream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "hudor/core/cleanup.hpp"
#include "hudor/core/files.hpp"
#include "hudor/core/app_main.hpp"
#include "hudor/experiment/gap_diagnostic.hpp"
#include "hudor/experiment/run_config.hpp"
#include "hudor/experiment/session_options.hpp"
#include "hudor/experiment/sim_session.hpp"
#include "hudor/robots/jaco_allegro.hpp"
#include "hudor/robots/hand_traits.hpp"

// The robot the app is built for: the JACO + Allegro; a test builds it for another model too
// (HUDOR_APP_ROBOT, declared in HUDOR_APP_ROBOT_HEADER: tests/apps/CMakeLists.txt's gripper builds).
#ifdef HUDOR_APP_ROBOT
#include HUDOR_APP_ROBOT_HEADER
#else
#define HUDOR_APP_ROBOT hudor::robots::JacoAllegro
#endif

namespace {

using Robot = HUDOR_APP_ROBOT;

namespace ex = hudor::experiment;

constexpr const char* k_usage =
    "usage: hudor-gap --demo DIR [--task T] [--levels N] [--starts N] [--json] [--out FILE] [--force] [--grid G] [--tasks DIR] [--robot URDF]";

std::string millimetres(const ex::GapCorrection& c, const std::vector<int>& axes) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(1) << "(";
  for (std::size_t i = 0; i < axes.size(); ++i) out << (i ? ", " : "") << "xyz"[axes[i]] << " " << 1e3 * c.correction_m[axes[i]];
  out << ") mm";
  return out.str();
}

int run(int argc, char** argv) {
  const hudor::Arguments args(argc, argv, {"--demo", "--task", "--levels", "--starts", "--out", "--grid", "--tasks", "--robot"}, {"--json", "--force"});
  ex::GapOptions options;
  options.levels = args.integer("--levels", 5, 2, 21);
  options.starts = args.integer("--starts", 0, 0, 100);
  const bool json = args.has("--json");
  std::optional<std::filesystem::path> out;
  if (const auto file = args.get("--out")) {
    out = *file;
    hudor::check_writable_file<ex::ExperimentError>(*out, "--out", true);
    std::error_code ec;
    if (std::filesystem::exists(*out, ec) && !args.has("--force"))
      throw ex::ExperimentError(out->string() + " exists (an earlier grid): pass --force to replace it, or choose another --out");
  }
  const hudor::ScratchDirectory scratch("hudor-gap");
  ex::TaskSessionOptions session_options = ex::session_options(args, HUDOR_SOURCE_DIR, scratch.path());
  session_options.task = args.text("--task", "");
  auto session = ex::make_sim_session<Robot>(session_options);
  const std::string unit = session.description().success_unit;
  const std::vector<int> axes = ex::explored_axes<Robot::num_tips>(session.exploration_mask());

  const ex::GapReport report = ex::run_gap_diagnostic(session, options, [&](int done, int total, const ex::GapCorrection& c) {
    if (json) return;
    std::cerr << "hudor-gap [" << session.description().task << "] " << done << "/" << total << "  " << millimetres(c, axes)
              << ": " << c.successes << "/" << c.evaluations << " successes, measure " << std::fixed << std::setprecision(2) << c.measure_mean
              << " " << unit << ", HuDOR reward " << std::setprecision(4) << c.reward_mean << std::defaultfloat << "\n";
  });

  const nlohmann::json j = ex::gap_report_json(report, options, ex::demonstration_hash(session_options.demo_dir, session.demonstration()));
  if (out) hudor::write_file_atomically<ex::ExperimentError>(*out, j.dump() + "\n");
  if (json) {
    std::cout << j.dump() << "\n";
    return 0;
  }
  const ex::GapCorrection& best = report.best();
  const ex::GapCorrection& best_reward = report.best_reward();
  std::cout << report.task << ": " << report.succeeding() << " of " << report.corrections.size() << " constant corrections within +-"
            << 1e3 * report.residual_limit_m << " mm succeed on every start; the best measure " << best.measure_mean << " " << unit << " at "
            << millimetres(best, report.axes) << "; the highest HuDOR reward " << best_reward.reward_mean << " at "
            << millimetres(best_reward, report.axes) << " (measure " << best_reward.measure_mean << " " << unit << ")";
  if (const ex::GapCorrection* zero = report.zero())
    std::cout << "; no correction (the replay): measure " << zero->measure_mean << " " << unit << ", reward " << zero->reward_mean;
  std::cout << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return hudor::run_main("hudor-gap", k_usage, argc, argv, run); }
