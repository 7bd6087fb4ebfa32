#pragma once
// Open-loop replay of a demonstration in the simulator (hudor-replay): the demonstration is
// aligned at the task's control rate and retargeted from the scene's home configuration, the
// scene is reset to the demonstration's initial object configuration, the robot is moved from
// home to the first retargeted configuration within its velocity limits, and the trajectory is
// played one step per control period. Every command passes through an env::SafetyLayer; refusals
// are counted and kept, never clamped.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hudor/collision/table.hpp"
#include "hudor/core/files.hpp"
#include "hudor/env/safety.hpp"
#include "hudor/experiment/error.hpp"
#include "hudor/retarget/ik_demonstration.hpp"
#include "hudor/retarget/table_clearance_ik.hpp"
#include "hudor/sim/mujoco_env.hpp"
#include "hudor/sim/tasks.hpp"

namespace hudor::experiment {

/// The initial object poses (simulator world) kept in a simulated demonstration's simulation.json
/// (human_demo.hpp), or nullopt when the file does not exist (a recorded, not simulated, demo).
/// Throws ExperimentError naming the file and the field when it exists but is malformed.
[[nodiscard]] inline std::optional<std::vector<env::ObjectPose>> load_initial_objects(const std::filesystem::path& file) {
  if (!std::filesystem::exists(file)) return std::nullopt;
  const auto fail = [&](const std::string& what) -> void { throw ExperimentError(file.string() + ": " + what); };
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_file<ExperimentError>(file));
  } catch (const nlohmann::json::exception& e) {
    fail(std::string("not valid JSON (") + e.what() + ")");
  }
  if (!j.contains("initial_objects") || !j["initial_objects"].is_array()) fail("field initial_objects is missing or not an array");
  std::vector<env::ObjectPose> objects;
  for (std::size_t i = 0; i < j["initial_objects"].size(); ++i) {
    const nlohmann::json& o = j["initial_objects"][i];
    const std::string field = "initial_objects[" + std::to_string(i) + "]";
    try {
      const std::vector<double> t = o.at("pose_world").at("translation_m").get<std::vector<double>>();
      const std::vector<double> q = o.at("pose_world").at("rotation_wxyz").get<std::vector<double>>();
      if (t.size() != 3 || q.size() != 4) fail(field + ".pose_world: translation_m needs 3 and rotation_wxyz 4 numbers");
      const Eigen::Quaterniond rotation(q[0], q[1], q[2], q[3]);
      if (!(std::abs(rotation.norm() - 1.0) < 1e-6)) fail(field + ".pose_world.rotation_wxyz is not a unit quaternion");
      env::ObjectPose pose;
      pose.name = o.at("body").get<std::string>();
      pose.H_OW = Eigen::Translation3d(t[0], t[1], t[2]) * rotation;
      objects.push_back(pose);
    } catch (const nlohmann::json::exception& e) {
      fail(field + ": " + e.what());
    }
  }
  return objects;
}

/// The scene's table top (world z = 0, the table below it) in the frame of a robot base at H_RW
/// (robot base to world): the half-space (R^T e_z) . x <= -t_z.
[[nodiscard]] inline collision::Table table_in_robot_frame(const Eigen::Isometry3d& H_RW) {
  return collision::in_frame(collision::Table::halfspace(Eigen::Vector3d::UnitZ(), 0.0), H_RW.inverse());
}

/// The IK of the replay and of every rollout step in the scenes: the fingertip targets, with the
/// hand's links (all but the fingertips' own bodies) kept margin_m above the task's support
/// surface with its objects at `objects` (sim::SimTask::support_surface: the table top, or the box the
/// card lies on), for a robot base at H_RW (retarget::TableClearanceIk).
template <RobotModel Robot>
[[nodiscard]] retarget::TableClearanceIk<Robot> replay_ik(const Eigen::Isometry3d& H_RW, const sim::SimTask& task,
                                                           const std::vector<env::ObjectPose>& objects, double margin_m = 0.005) {
  retarget::TableClearanceOptions options;
  options.margin_m = margin_m;
  return retarget::TableClearanceIk<Robot>(collision::in_frame(task.support_surface(objects), H_RW.inverse()), options);
}

/// The demonstration aligned at rate_hz with its fingertips in the robot base frame: the replayed
/// fingertip targets a_r, before any IK.
[[nodiscard]] inline retarget::AlignedDemonstration align_for_replay(const retarget::Demonstration& demo,
                                                                   const retarget::Calibration& calibration, double rate_hz) {
  retarget::AlignmentOptions alignment;
  alignment.rate_hz = rate_hz;
  return retarget::align_demonstration(retarget::fingertips_in_robot_frame(demo.fingertips, calibration), demo.frames.time_s,
                                       demo.pinch, alignment);
}

/// Aligns demo at rate_hz and retargets it with solver, the first step seeded from q_start (the
/// scene's home configuration, where the robot starts), then each step from the one before. A
/// frame whose first solution breaks a velocity limit is re-solved inside the velocity box when
/// enforce_velocity_limits (velocity_ok still says it broke one). The replay sends one step per
/// control period (1 / rate_hz), so the velocity check uses that period, not the camera frames'
/// spacing.
template <RobotModel Robot, class Solver>
[[nodiscard]] retarget::RetargetedDemonstration<Robot> retarget_for_replay(const retarget::Demonstration& demo,
                                                                           const retarget::Calibration& calibration,
                                                                           const Solver& solver, const Configuration<Robot>& q_start,
                                                                           double rate_hz, int first_step_restarts = 50,
                                                                           bool enforce_velocity_limits = true) {
  retarget::check_fingertip_order<Robot>();
  retarget::RetargetedDemonstration<Robot> out;
  out.aligned = align_for_replay(demo, calibration, rate_hz);
  retarget::FingertipTrajectory<Robot> trajectory;
  for (int k = 0; k < out.aligned.size(); ++k) {
    trajectory.time_s.push_back(static_cast<double>(k) / rate_hz);
    trajectory.targets.push_back(retarget::robot_tips_from_human<Robot>(out.aligned.fingertip_m.col(k)));
  }
  // The first step from q_start, with reproducible random restarts if q_start does not converge
  // (as retarget_demonstration's cold first step); every later step warm-started from the one before.
  const Configuration<Robot> start = retarget::cold_start<Robot>(trajectory.targets.front(), q_start, first_step_restarts);
  retarget::RetargetOptions options;
  options.enforce_velocity_limits = enforce_velocity_limits;
  out.frames = retarget::retarget_trajectory(solver, trajectory, start, options);
  return out;
}

/// What one replay did.
struct ReplayOutcome {
  sim::SuccessResult result;
  sim::TaskTrace trace;            // the task state after the reset and after every command
  long commands = 0;               // sent through the safety layer (approach + replay)
  long approach_steps = 0;         // control periods from home to the first configuration (the last sends it)
  std::vector<std::string> refusals;  // one line per refused command: its index and the safety report
};

/// How far (m) the task's object moved between the trace's first state and its state after the
/// first `steps` commands (e.g. the approach: an object pushed before the replay starts).
[[nodiscard]] inline double object_moved_m(const sim::TaskTrace& trace, long steps) {
  if (trace.empty()) return 0.0;
  const std::size_t k = std::min(trace.size() - 1, static_cast<std::size_t>(std::max(0L, steps)));
  return (trace[k].object_pose.translation() - trace.front().object_pose.translation()).norm();
}

/// Resets safety's environment to q_home and objects, moves linearly to trajectory.front() in
/// as few control periods as keep every joint within the safety layer's velocity limits, then
/// sends every configuration of trajectory, one per control period; the task state is observed
/// after each command.
template <RobotModel Robot>
[[nodiscard]] ReplayOutcome replay_open_loop(env::SafetyLayer<sim::MujocoEnvironment<Robot>>& safety, const sim::SimTask& task,
                                             const Configuration<Robot>& q_home, const std::vector<env::ObjectPose>& objects,
                                             const std::vector<Configuration<Robot>>& trajectory) {
  if (trajectory.empty()) throw ExperimentError("replay_open_loop: empty trajectory");
  ReplayOutcome out;
  safety.reset({q_home, objects});
  const sim::MujocoEnvironment<Robot>& env = safety.inner();
  out.trace.push_back(task.observe(env.scene()));
  const auto send = [&](const Configuration<Robot>& q) {
    const auto& report = safety.send_joint_targets(q);
    if (report.refused()) out.refusals.push_back("command " + std::to_string(out.commands) + ": " + report.describe());
    ++out.commands;
    out.trace.push_back(task.observe(env.scene()));
  };
  const env::SafetyLimits<Robot>& limits = safety.limits();
  const Configuration<Robot> step = trajectory.front() - q_home;
  const double periods = (step.cwiseAbs().cwiseQuotient(limits.max_velocity * limits.control_period_s)).maxCoeff();
  out.approach_steps = static_cast<long>(std::ceil(periods));
  // The approach ends on trajectory.front() itself (the loop below sends it), not on a rounded
  // q_home + step, which can land past a joint limit the IK solution sits on.
  for (long k = 1; k < out.approach_steps; ++k)
    send(Configuration<Robot>(q_home + step * (static_cast<double>(k) / static_cast<double>(out.approach_steps))));
  for (const Configuration<Robot>& q : trajectory) send(q);
  out.result = task.success(out.trace);
  return out;
}

}  // namespace hudor::experiment
