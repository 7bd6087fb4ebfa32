// hudor-make-demo --task NAME --out DIR [--seed S] [--headset manipulation|constant] [--depth-bias-mm B] [--force] [--tasks DIR] [--robot URDF]
// Simulates a person demonstrating a task (MuJoCo scene of the JACO + Allegro set-up), writes the
// demonstration to DIR in the project's format, and prints {"task", "success", "measure"}.
// --headset chooses the hand tracking's error model (sim::HeadsetModel, docs/sim_tasks_gap.md):
// manipulation (the default: a depth bias drawn per demonstration, errors correlated in time that
// grow while a fingertip is occluded or in contact) or constant (the model of the results before
// issue 25: a fixed 15 mm depth bias and white noise). --depth-bias-mm sets the depth bias's mean
// (HeadsetModel::depth_bias_m), e.g. 0 for a headset without it.
// The demonstration is built beside DIR and renamed into place when complete: DIR is either as it
// was or the whole new demonstration. A DIR that holds files is replaced only with --force.

#include <cmath>
#include <filesystem>
#include <iostream>
#include <string>

#include <nlohmann/json.hpp>

#include "hudor/core/files.hpp"
#include "hudor/core/app_main.hpp"
#include "hudor/sim/error.hpp"
#include "hudor/sim/human_demo.hpp"
#include "hudor/robots/jaco_allegro.hpp"
#include "hudor/robots/hand_traits.hpp"

namespace {

namespace sim = hudor::sim;

constexpr const char* k_usage =
    "usage: hudor-make-demo --task bread_picking|card_sliding|music_box_opening|paper_sliding --out DIR [--seed S]"
    " [--headset manipulation|constant] [--depth-bias-mm B] [--force] [--tasks DIR] [--robot URDF]";

int run(int argc, char** argv) {
  const hudor::Arguments args(argc, argv, {"--task", "--out", "--seed", "--headset", "--depth-bias-mm", "--tasks", "--robot"}, {"--force"});
  const std::string task = args.choice("--task", args.required("--task"), {std::begin(hudor::sim::k_task_names), std::end(hudor::sim::k_task_names)});
  const std::filesystem::path out = args.required("--out");
  sim::HumanDemoOptions demo_options;
  demo_options.seed = args.unsigned_integer("--seed", 0);
  if (args.choice("--headset", "manipulation", {"manipulation", "constant"}) == "constant") demo_options.headset = hudor::sim::HeadsetModel::constant();
  demo_options.headset.depth_bias_m =
      1e-3 * args.non_negative_at_most("--depth-bias-mm", 1e3 * demo_options.headset.depth_bias_m, hudor::SizeBounds::depth_bias_mm);
  const std::filesystem::path tasks_dir = args.text("--tasks", (std::filesystem::path(HUDOR_SOURCE_DIR) / "tasks").string());
  const std::filesystem::path robot = args.text("--robot", (std::filesystem::path(HUDOR_SOURCE_DIR) / "robots" / "jaco_allegro.urdf").string());
  const std::filesystem::path task_file = tasks_dir / (task + ".json");

  const auto description = hudor::sim::load_task_description(task_file);
  hudor::check_input_file<sim::SimError>(robot);
  // --out is replaced whole: it may not hold what this command reads.
  hudor::check_output_not_input<sim::SimError>(out, "--out", task_file, "the task file", true);
  hudor::check_output_not_input<sim::SimError>(out, "--out", robot, "--robot", true);
  hudor::StagedDirectory staged(out, args.has("--force"), "--out");  // locked against a second writer until the end
  const auto run = sim::make_human_demonstration<hudor::robots::JacoAllegro>(description, robot, staged.path(), demo_options);
  if (!std::isfinite(run.result.measure))
    throw sim::SimError(out.string() + ": the demonstration's measure is " + std::to_string(run.result.measure));
  staged.commit();
  std::cout << nlohmann::json{{"task", task}, {"success", run.result.success}, {"measure", run.result.measure}}.dump() << "\n";
  return hudor::ExitStatus::ok;
}

}  // namespace

int main(int argc, char** argv) { return hudor::run_main("hudor-make-demo", k_usage, argc, argv, run); }
