// hudor-sim-robot --task NAME [--seed S] [--no-demonstration] [--camera-rate HZ] [--tasks DIR] [--robot URDF]
// The simulator as a ROS robot (hudor/sim/sim_robot.hpp): the task's MuJoCo scene behind the
// JACO2's and the Allegro's driver topics, the camera's and the headset's, and an operator who
// answers on the operator topics; the dry run of docs/real_robot.md before the hardware. It needs a
// ROS master (roscore) and runs until SIGINT or SIGTERM. --seed draws the scripted human's
// demonstration (played when a recorder subscribes to the fingertips) and the headset's errors, as
// hudor-make-demo --seed does.

#include <iostream>
#include <string>

#include "hudor/core/app_main.hpp"
#include "hudor/core/cleanup.hpp"
#include "hudor/sim/sim_robot.hpp"
#include "hudor/robots/hand_traits.hpp"
#include "hudor/robots/jaco_allegro.hpp"

namespace {

using Robot = hudor::robots::JacoAllegro;
namespace sim = hudor::sim;

constexpr const char* k_usage =
    "usage: hudor-sim-robot --task NAME [--seed S] [--no-demonstration] [--camera-rate HZ] [--tasks DIR] [--robot URDF]";

int run(int argc, char** argv) {
  const hudor::Arguments args(argc, argv, {"--task", "--seed", "--camera-rate", "--tasks", "--robot"}, {"--no-demonstration"});
  sim::SimRobotOptions options;
  const std::string task = args.required("--task");
  options.task_file = std::filesystem::path(args.text("--tasks", std::string(HUDOR_SOURCE_DIR) + "/tasks")) / (task + ".json");
  options.robot_urdf = args.text("--robot", std::string(HUDOR_SOURCE_DIR) + "/robots/jaco_allegro.urdf");
  options.seed = args.unsigned_integer("--seed", 0);
  options.demonstrate = !args.has("--no-demonstration");
  options.camera_rate_hz = args.positive_at_most("--camera-rate", options.camera_rate_hz, 60.0);
  const hudor::ScratchDirectory scratch("hudor-sim-robot");
  options.scene_dir = scratch.path() / "scene";

  std::cerr << "hudor-sim-robot: " << task << ": building the scene" << (options.demonstrate ? " and simulating the demonstration" : "") << "\n";
  sim::SimRobot<Robot> robot(options);
  const sim::SimRobotReport report = robot.run([&] {
    std::cerr << "hudor-sim-robot: " << task << " ready: " << options.topics.arm.state_topic << ", " << options.topics.hand.state_topic << ", "
              << options.topics.camera.image << ", " << options.topics.fingertips << "; operator on " << options.topics.operator_topics.request
              << std::endl;
  });
  std::cerr << "hudor-sim-robot: stopped after " << report.wall_s << " s (" << report.simulated_s << " s simulated), " << report.resets
            << " scene resets, " << report.judgements << " judgements\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return hudor::run_main("hudor-sim-robot", k_usage, argc, argv, run, hudor::Signals::stop_at_safe_point); }
