#pragma once
// The TaskJudge concept: how an episode's success and measure are obtained, the second half of the
// minimal hardware/sim interface beside env::Environment. In simulation the judge reads the
// scene's ground truth after every command (sim::SimTaskJudge); on the robot an operator says
// whether the episode succeeded and gives the measure in the task's unit, with the tracker's own
// estimate beside it. The task session (experiment/task_session.hpp) plays every episode against
// an Environment and asks its judge, and knows nothing else of either.

#include <concepts>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "hudor/env/environment.hpp"

namespace hudor::env {

/// What a judge can see of the task's object at one instant (world frame): the simulator's ground
/// truth, or nothing on a robot without an object tracker of its own.
struct TaskState {
  double time_s = 0.0;
  Eigen::Isometry3d object_pose = Eigen::Isometry3d::Identity();  ///< the task's object body (H_OW)
  double joint_rad = 0.0;  ///< the task's articulation (the music box lid), 0 if none
  int hand_contacts = 0;   ///< contacts of a hand (the robot's or the human's) with the object
  Eigen::Isometry3d placed_pose = Eigen::Isometry3d::Identity();  ///< the placed body (the music box itself)
};
/// The states a judge recorded: after the episode's reset and after every command (empty when the
/// judge sees no state, e.g. an operator).
using TaskTrace = std::vector<TaskState>;

/// One stage of a task's staged result (the paper's Table III), in the order they happen.
struct Stage {
  std::string name;
  bool reached = false;
};

/// An episode's outcome: success, the measure in the task's unit, and its stages.
struct SuccessResult {
  bool success = false;
  double measure = 0.0;       ///< in the task description's success_unit
  std::vector<Stage> stages;  ///< every stage of the task; the last one is the success
};

/// What the judge is told at the end of an episode: its name (for a prompt or a log line) and the
/// tracker's estimate of the object's motion since frame 0: the centroid's translation as a
/// fraction of the image's width and height with the rotation term (reward/object_motion.hpp), and
/// the centroid's displacement across the object's surface plane (world frame, m).
struct JudgeRequest {
  std::string what;
  Eigen::Vector3d tracked_motion = Eigen::Vector3d::Zero();
  Eigen::Vector3d tracked_displacement_m = Eigen::Vector3d::Zero();
};

/// A judge of episodes in environments of type Env: observe(env, trace) after the reset and after
/// every command (it may append what it sees to trace), judge(trace, request) once at the end.
template <class J, class Env>
concept TaskJudge = Environment<Env> && requires(J& judge, const Env& env, TaskTrace& trace, const TaskTrace& ctrace, const JudgeRequest& request) {
  judge.observe(env, trace);
  { judge.judge(ctrace, request) } -> std::same_as<SuccessResult>;
};

}  // namespace hudor::env
