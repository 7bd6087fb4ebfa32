#pragma once
// A task session in the simulator: the task's MuJoCo scene built from the robot's URDF
// (sim::MujocoEnvironment, compiled into TaskSessionOptions::scene_dir), judged by the scene's
// ground truth (sim::SimTaskJudge), every episode starting from the robot's default home pose.

#include <memory>

#include "hudor/experiment/task_session.hpp"
#include "hudor/sim/mujoco_env.hpp"
#include "hudor/sim/task_judge.hpp"

namespace hudor::experiment {

template <RobotModel Robot>
using SimTaskSession = TaskSession<sim::MujocoEnvironment<Robot>, sim::SimTaskJudge<Robot>>;

/// The task's MuJoCo scene of definition, with the robot of options.robot_urdf, compiled into
/// options.scene_dir, stepped at the task's control rate; scene: the scene's other settings.
template <RobotModel Robot>
[[nodiscard]] std::unique_ptr<sim::MujocoEnvironment<Robot>> make_sim_environment(const TaskSessionOptions& options,
                                                                                 const TaskDefinition& definition,
                                                                                 const sim::SceneOptions& scene = {}) {
  sim::MujocoEnvOptions env_options;
  env_options.scene = scene;
  env_options.scene.robot_urdf = options.robot_urdf;
  env_options.scene.work_dir = options.scene_dir;
  env_options.control_period_s = 1.0 / definition.description.control_rate_hz;
  env_options.render_depth = options.render_depth;
  return std::make_unique<sim::MujocoEnvironment<Robot>>(env_options, definition.task->scene_content());
}

/// The session of options' demonstration and task in the task's MuJoCo scene (scene: its settings
/// but for the robot and the folder, e.g. the integrator).
template <RobotModel Robot>
[[nodiscard]] SimTaskSession<Robot> make_sim_session(const TaskSessionOptions& options, const sim::SceneOptions& scene = {}) {
  TaskDefinition definition = load_task_definition(options);
  auto env = make_sim_environment<Robot>(options, definition, scene);
  const sim::SimTaskJudge<Robot> judge(*definition.task);  // the task lives on the heap, moved into the session
  return SimTaskSession<Robot>(options, std::move(definition), std::move(env), judge,
                               sim::MujocoEnvironment<Robot>::default_home_configuration());
}

}  // namespace hudor::experiment
