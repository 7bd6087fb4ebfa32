// hudor-replay --demo DIR [--task NAME] [--seed S] [--json] [--tasks DIR] [--robot URDF]
// Retargets a demonstration (docs/demonstration_format.md) to the JACO + Allegro at the task's
// control rate and replays it open loop in the task's MuJoCo scene through the safety layer;
// prints the task's success measure. With --json, one object: task, method ("replay"), success,
// measure (the task's unit), frames (replayed control steps), ik_failures (frames whose IK did not
// converge or whose first solution broke a velocity limit), min_link_table_clearance_m (the lowest
// hand link but the fingertips' bodies over the table top in the retargeted configurations,
// negative under it) and refused_commands (each also printed on stderr).

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <limits>
#include <random>
#include <string>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "../common/arguments.hpp"
#include "hudor/retarget/damped_least_squares_ik.hpp"
#include "hudor/robots/jaco_allegro.hpp"
#include "hudor/sim/replay_pipeline.hpp"

namespace {

using Robot = hudor::robots::JacoAllegro;
namespace sim = hudor::sim;
namespace rt = hudor::retarget;

[[noreturn]] void usage(const std::string& message) {
  std::cerr << "hudor-replay: " << message
            << " (usage: hudor-replay --demo DIR [--task NAME] [--seed S] [--json] [--tasks DIR] [--robot URDF])\n";
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  std::filesystem::path demo_dir, tasks_dir, robot;
  std::string task_name;
  std::uint64_t seed = 0;
  bool json = false;
  try {
    const hudor::apps::Arguments args(argc, argv, {"--demo", "--task", "--seed", "--tasks", "--robot"}, {"--json"});
    demo_dir = args.required("--demo");
    task_name = args.text("--task", "");
    seed = args.unsigned_integer("--seed", 0);
    json = args.has("--json");
    tasks_dir = args.text("--tasks", (std::filesystem::path(HUDOR_SOURCE_DIR) / "tasks").string());
    robot = args.text("--robot", (std::filesystem::path(HUDOR_SOURCE_DIR) / "robots" / "jaco_allegro.urdf").string());
  } catch (const hudor::apps::ArgumentError& e) {
    usage(e.what());
  }
  if (!std::filesystem::is_directory(demo_dir)) usage("--demo '" + demo_dir.string() + "' is not a directory");
  const std::filesystem::path work_dir = std::filesystem::temp_directory_path() / ("hudor-replay-" + std::to_string(::getpid()));
  try {
    const rt::Demonstration demo = rt::load_demonstration(demo_dir);
    if (task_name.empty()) task_name = demo.task;
    bool known = false;
    for (const char* name : sim::k_task_names) known = known || task_name == name;
    if (!known) usage("unknown task '" + task_name + "'");
    const auto description = sim::load_task_description(tasks_dir / (task_name + ".json"));
    const std::unique_ptr<sim::SimTask> task = sim::make_task(description);

    sim::MujocoEnvOptions options;
    options.scene.robot_urdf = robot;
    options.scene.work_dir = work_dir;
    options.control_period_s = 1.0 / description.control_rate_hz;
    sim::MujocoEnvironment<Robot> env(options, task->scene_content({}));
    hudor::env::SafetyLayer safety(env, hudor::env::SafetyLimits<Robot>::from_model(env.control_period_s()));

    // The demonstration's own start if it was simulated, else one drawn from the seed.
    auto objects = sim::load_initial_objects(demo_dir / "simulation.json");
    if (!objects) {
      std::mt19937_64 rng(seed);
      objects = task->sample_initial_objects(rng);
    }
    const auto q_home = sim::MujocoEnvironment<Robot>::default_home_configuration();
    // The fingertip targets with the hand's links kept off the table (sim::replay_ik).
    const auto ik = sim::replay_ik<Robot>(env.robot_base_pose());
    const auto retargeted = sim::retarget_for_replay<Robot>(demo, demo.calibration, ik, q_home, description.control_rate_hz);
    // A frame fails if its IK did not converge or its first solution broke a velocity limit (it was
    // then re-solved inside the velocity box, so what is sent stays within the limits).
    long ik_failures = 0, not_converged = 0, over_velocity = 0;
    double clearance_m = std::numeric_limits<double>::infinity();  // of the hand's links above the table
    std::vector<hudor::Configuration<Robot>> trajectory;
    for (const auto& f : retargeted.frames) {
      clearance_m = std::min(clearance_m, ik.clearance_m(f.q));
      not_converged += f.ik_status != rt::IkStatus::converged;
      over_velocity += !f.velocity_ok;
      ik_failures += f.ik_status != rt::IkStatus::converged || !f.velocity_ok;
      trajectory.push_back(f.q);
    }
    const sim::ReplayOutcome outcome = sim::replay_open_loop(safety, *task, q_home, *objects, trajectory);
    std::filesystem::remove_all(work_dir);
    for (const std::string& line : outcome.refusals) std::cerr << "hudor-replay: refused " << line << "\n";
    if (json) {
      std::cout << nlohmann::json{{"task", task_name},
                                  {"method", "replay"},
                                  {"success", outcome.result.success},
                                  {"measure", outcome.result.measure},
                                  {"frames", trajectory.size()},
                                  {"ik_failures", ik_failures},
                                  {"min_link_table_clearance_m", clearance_m},
                                  {"refused_commands", outcome.refusals.size()}}
                       .dump()
                << "\n";
    } else {
      std::cout << task_name << ": replay " << (outcome.result.success ? "succeeded" : "failed") << ", measure "
                << outcome.result.measure << " " << description.success_unit << " (threshold " << description.success_threshold
                << "); " << trajectory.size() << " frames, " << ik_failures << " IK failures (" << not_converged << " not converged, "
                << over_velocity << " over a velocity limit), the hand's lowest link (fingertips exempt) at " << 1000.0 * clearance_m
                << " mm from the table top (negative: under it), " << outcome.approach_steps
                << " approach steps (the object moved " << 100.0 * sim::object_moved_m(outcome.trace, outcome.approach_steps)
                << " cm during them), " << outcome.refusals.size() << " refused commands\n";
    }
    return 0;
  } catch (const hudor::Error& e) {
    std::filesystem::remove_all(work_dir);
    std::cerr << "hudor-replay: " << e.what() << "\n";
    return 1;
  }
}
