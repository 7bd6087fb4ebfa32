#pragma once
// A task session on the robot: the real JACO + Allegro (or hudor-sim-robot, the simulator behind the
// same topics) over the ROS bridge (ros::RosEnvironment), judged by the operator (env::OperatorJudge:
// at the terminal or on a ROS topic), every episode starting from the same home pose as in the
// simulator. The apps build it for --env ros where they build sim_session.hpp's for --env sim; the
// session, the training loop and the evaluation above it are the same code.
//
// Frames. The calibration (hudor-calibrate, docs/real_robot.md) is in the table marker's frame.
// The task file's geometry (the objects' start area, the support surface) is in the simulator's world,
// where the marker lies at marker_in_world (sim::SceneOptions' placement by default: 0.65 m in front
// of the robot base's centre and 0.2 m to its right, the marker's x along the robot's forward axis).
// The session's world is the task's: H_RW and H_CW are mapped into it, the objects the operator is
// asked to place are in it (and said from the marker too).

#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "hudor/core/arguments.hpp"
#include "hudor/env/operator.hpp"
#include "hudor/experiment/error.hpp"
#include "hudor/experiment/task_session.hpp"
#include "hudor/retarget/calibration.hpp"
#include "hudor/ros/operator.hpp"
#include "hudor/ros/ros_environment.hpp"
#include "hudor/sim/mujoco_env.hpp"
#include "hudor/sim/scene.hpp"

namespace hudor::experiment {

/// How the operator is asked.
enum class OperatorKind { prompt, topic };

/// What a session on the robot needs beyond TaskSessionOptions.
struct RobotSessionOptions {
  std::filesystem::path calibration;  ///< the set-up's calibration.json; empty: the demonstration's copy
  /// The table marker's pose in the task's world (marker -> world).
  Eigen::Isometry3d marker_in_world = sim::SceneOptions{}.marker_pose();
  OperatorKind operator_kind = OperatorKind::prompt;
  double operator_timeout_s = 600.0;  ///< for each reset and each judgement
  ros::OperatorTopics operator_topics;
  /// The bridge's topics, rates and speeds; its control period, H_RW, H_CW and place_objects are set
  /// by make_ros_session.
  ros::RosEnvironmentOptions environment = default_environment();

  /// The bridge's options for the apps: the arm stream at 0.3 of the model's velocity limits
  /// (docs/real_robot.md's safety table), the reset home at 0.2.
  [[nodiscard]] static ros::RosEnvironmentOptions default_environment() {
    ros::RosEnvironmentOptions o;
    o.velocity_scale = 0.3;
    o.reset_velocity_scale = 0.2;
    return o;
  }
};

template <RobotModel Robot>
using RosTaskSession = TaskSession<ros::RosEnvironment<Robot>, env::OperatorJudge>;

/// The operator's view of the task: its name and success measure.
[[nodiscard]] inline env::OperatorTask operator_task(const sim::TaskDescription& d) {
  return {d.task, d.success_measure, d.success_unit, d.success_threshold};
}

/// The session of options' demonstration and task on the robot the ROS master knows.
template <RobotModel Robot>
[[nodiscard]] RosTaskSession<Robot> make_ros_session(const TaskSessionOptions& options, const RobotSessionOptions& robot) {
  TaskDefinition definition = load_task_definition(options);
  const std::filesystem::path calibration_file =
      robot.calibration.empty() ? options.demo_dir / retarget::DemonstrationFiles::calibration : robot.calibration;
  const retarget::Calibration calibration = retarget::load_calibration(calibration_file);
  if (!calibration.H_CW)
    throw ExperimentError(calibration_file.string() + ": field 'transforms.H_CW' is missing: the camera is not calibrated (hudor-calibrate)");

  const env::OperatorTask task = operator_task(definition.description);
  std::shared_ptr<env::OperatorChannel> channel;
  if (robot.operator_kind == OperatorKind::prompt)
    channel = std::make_shared<env::TerminalOperator>(task, robot.marker_in_world.inverse(), robot.operator_timeout_s, std::cerr);
  else
    channel = std::make_shared<ros::RosOperator>(task, robot.operator_topics, robot.operator_timeout_s, robot.environment.node_name,
                                                 robot.environment.connect_timeout_s);
  const env::OperatorJudge judge(channel);

  ros::RosEnvironmentOptions o = robot.environment;
  o.control_period_s = 1.0 / definition.description.control_rate_hz;
  o.H_RW = robot.marker_in_world * calibration.H_RW;
  o.H_CW = robot.marker_in_world * *calibration.H_CW;
  o.place_objects = [judge](const std::vector<env::ObjectPose>& objects) { judge.place_objects(objects); };
  auto environment = std::make_unique<ros::RosEnvironment<Robot>>(o);
  return RosTaskSession<Robot>(options, std::move(definition), std::move(environment), judge,
                               sim::MujocoEnvironment<Robot>::default_home_configuration());
}

/// The options of --env ros from the learning apps' command line: --calibration FILE, --operator
/// prompt|topic, --operator-timeout S.
[[nodiscard]] inline RobotSessionOptions robot_session_options(const Arguments& args) {
  RobotSessionOptions o;
  o.calibration = args.text("--calibration", "");
  o.operator_kind = args.choice("--operator", "prompt", {"prompt", "topic"}) == "topic" ? OperatorKind::topic : OperatorKind::prompt;
  o.operator_timeout_s = args.positive("--operator-timeout", o.operator_timeout_s);
  return o;
}

}  // namespace hudor::experiment
