// hudor-make-demo --task NAME --out DIR [--seed S] [--depth-bias-mm B] [--tasks DIR] [--robot URDF]
// Simulates a person demonstrating a task (MuJoCo scene of the JACO + Allegro set-up), writes the
// demonstration to DIR in the project's format, and prints {"task", "success", "measure"}.
// --depth-bias-mm sets the headset's systematic depth error (HeadsetModel::depth_bias_m, default
// 15 mm; docs/sim_tasks_gap.md), e.g. 8.5 for the mean error measured for the Quest 2.

#include <filesystem>
#include <iostream>
#include <string>

#include <nlohmann/json.hpp>

#include "../common/arguments.hpp"
#include "hudor/robots/jaco_allegro.hpp"
#include "hudor/sim/human_demo.hpp"

namespace {

[[noreturn]] void usage(const std::string& message) {
  std::cerr << "hudor-make-demo: " << message
            << " (usage: hudor-make-demo --task bread_picking|card_sliding|music_box_opening|paper_sliding --out DIR [--seed S]"
               " [--depth-bias-mm B] [--tasks DIR] [--robot URDF])\n";
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  std::string task;
  std::filesystem::path out, tasks_dir, robot;
  hudor::sim::HumanDemoOptions demo_options;
  try {
    const hudor::apps::Arguments args(argc, argv, {"--task", "--out", "--seed", "--depth-bias-mm", "--tasks", "--robot"}, {});
    task = args.required("--task");
    out = args.required("--out");
    demo_options.seed = args.unsigned_integer("--seed", 0);
    demo_options.headset.depth_bias_m = 1e-3 * args.non_negative("--depth-bias-mm", 1e3 * demo_options.headset.depth_bias_m);
    tasks_dir = args.text("--tasks", (std::filesystem::path(HUDOR_SOURCE_DIR) / "tasks").string());
    robot = args.text("--robot", (std::filesystem::path(HUDOR_SOURCE_DIR) / "robots" / "jaco_allegro.urdf").string());
  } catch (const hudor::apps::ArgumentError& e) {
    usage(e.what());
  }
  bool known = false;
  for (const char* name : hudor::sim::k_task_names) known = known || task == name;
  if (!known) usage("unknown task '" + task + "'");
  try {
    const auto description = hudor::sim::load_task_description(tasks_dir / (task + ".json"));
    const auto run = hudor::sim::make_human_demonstration<hudor::robots::JacoAllegro>(description, robot, out, demo_options);
    std::cout << nlohmann::json{{"task", task}, {"success", run.result.success}, {"measure", run.result.measure}}.dump() << "\n";
    return 0;
  } catch (const hudor::Error& e) {
    std::cerr << "hudor-make-demo: " << e.what() << "\n";
    return 1;
  }
}
