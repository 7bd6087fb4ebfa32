// hudor-replay --demo DIR [--task NAME] [--seed S] [--json] [--grid G] [--tasks DIR] [--robot URDF]
// The open-loop replay of a demonstration (docs/demonstration_format.md) in the task's MuJoCo
// scene: the episode engine of training and evaluation (pipeline::run_rollout in the task session)
// with no residual and no offset, from the demonstration's own object start (simulation.json), or
// from one drawn from --seed when it records none; every command through the task's safety layer
// (the same limits as training and evaluation: joints, velocities, workspace box, watchdog).
// Prints the task's success measure, or with --json one object: task, method ("replay"), success,
// measure (the task's unit), frames (replayed control steps), ik_failures (steps whose IK stopped
// short of converging), min_link_table_clearance_m (the smallest clearance the IK reported for the
// hand's links, fingertip bodies exempt, over the task's support surface; negative: under it),
// refused_commands (each also printed on stderr) and stages (the task's stages, reached or not).
// `hudor-eval --methods replay` plays the same episode for a start.

#include <cmath>
#include <iostream>
#include <string>

#include <nlohmann/json.hpp>

#include "hudor/core/cleanup.hpp"
#include "hudor/core/app_main.hpp"
#include "hudor/experiment/error.hpp"
#include "hudor/experiment/session_options.hpp"
#include "hudor/experiment/sim_session.hpp"
#include "hudor/robots/jaco_allegro.hpp"
#include "hudor/robots/hand_traits.hpp"

namespace {

using Robot = hudor::robots::JacoAllegro;
namespace sim = hudor::sim;
namespace ex = hudor::experiment;

constexpr const char* k_usage = "usage: hudor-replay --demo DIR [--task NAME] [--seed S] [--json] [--grid G] [--tasks DIR] [--robot URDF]";

int run(int argc, char** argv) {
  const hudor::Arguments args(argc, argv, {"--demo", "--task", "--seed", "--grid", "--tasks", "--robot"}, {"--json"});
  const hudor::ScratchDirectory scratch("hudor-replay");
  ex::TaskSessionOptions options = ex::session_options(args, HUDOR_SOURCE_DIR, scratch.path());
  options.task = args.text("--task", "");
  options.start_seed = args.unsigned_integer("--seed", 0);
  const bool json = args.has("--json");
  auto session = ex::make_sim_session<Robot>(options);
  const sim::TaskDescription& d = session.description();
  const ex::Episode<Robot> episode = session.run(session.demo_objects(), nullptr, hudor::pipeline::ResidualMode::replay, false, "replay");
  if (!std::isfinite(episode.result.measure) || !std::isfinite(episode.rollout.min_clearance_m))
    throw ex::ExperimentError(options.demo_dir.string() + ": the replay's measure (" + std::to_string(episode.result.measure) + ") or link clearance (" +
                               std::to_string(episode.rollout.min_clearance_m) + " m) is not finite");
  for (const std::string& line : episode.rollout.refusals) std::cerr << "hudor-replay: refused " << line << "\n";
  nlohmann::json stages = nlohmann::json::array();
  for (const sim::Stage& s : episode.result.stages) stages.push_back({{"name", s.name}, {"reached", s.reached}});
  if (json) {
    std::cout << nlohmann::json{{"task", d.task},
                                {"method", "replay"},
                                {"success", episode.result.success},
                                {"measure", episode.result.measure},
                                {"frames", episode.rollout.steps()},
                                {"ik_failures", episode.rollout.ik_not_converged},
                                {"min_link_table_clearance_m", episode.rollout.min_clearance_m},
                                {"refused_commands", episode.rollout.refusals.size()},
                                {"stages", stages}}
                     .dump()
              << "\n";
    return 0;
  }
  std::cout << d.task << ": replay " << (episode.result.success ? "succeeded" : "failed") << ", measure " << episode.result.measure << " "
            << d.success_unit << " (threshold " << d.success_threshold << "); stages";
  for (const sim::Stage& s : episode.result.stages) std::cout << " " << s.name << (s.reached ? " yes" : " no");
  std::cout << "; " << episode.rollout.steps() << " steps, " << episode.rollout.ik_not_converged << " IK steps short of converging, the hand's lowest link "
            << 1000.0 * episode.rollout.min_clearance_m << " mm from the support surface, "
            << episode.rollout.refusals.size() << " refused commands\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return hudor::run_main("hudor-replay", k_usage, argc, argv, run); }
