#pragma once
// One episode of HuDOR's online residual RL against any env::Environment (the MuJoCo scenes, a
// recorded session, a real JACO + Allegro behind the same interface), always through a
// env::SafetyLayer: the scene is reset with the robot at home, where the camera sees the object
// unoccluded and the tracker finds it; the robot is then reset to the first replayed fingertip
// targets a_r,0 (the simulator places it there; a real driver moves it there at its reset pace),
// and from then on, once per control period,
//   a_t = a_r,t + offset + mask * L * pi(obs_t)      (policy::ResidualPolicy; none: open-loop replay)
//   q_t = IK(a_t), warm-started from q_{t-1}, inside the joint limits and the velocity box
// is sent; the camera frame after each command is tracked online (ObjectObserver), which gives the
// policy its object features and the reward its tracks, and the measured joints after it give the
// policy the change of the robot's fingertips (FK) beside the replay's targets (the paper's
// observation, policy::ResidualObservation).
// A TargetPolicy (behaviour cloning, RolloutPlan::target_policy) replaces the replay's targets of
// commands 1 .. T-1 by its own, a_t = pi(obs_t) + offset, through the same IK and safety layer.
//
// Frames: frame 0 is the one after the reset to a_r,0 (as the human's hand is at its first pose in
// the human reference's frame 0); frame t follows command t, t = 1 .. T-1. The rewards of frames
// 1..T-1 belong to the actions 1..T-1.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "hudor/env/environment.hpp"
#include "hudor/env/safety.hpp"
#include "hudor/kinematics/configuration.hpp"
#include "hudor/pipeline/error.hpp"
#include "hudor/pipeline/object_observer.hpp"
#include "hudor/policy/residual_policy.hpp"
#include "hudor/retarget/damped_least_squares_ik.hpp"

namespace hudor::pipeline {

/// The observation of a policy that commands the fingertip targets themselves (behaviour cloning,
/// bc/dataset.hpp's layout): the fingertips measured before the command (3 per tip, robot base
/// frame, m, minus the episode's offset), the object's centroid (normalised image coordinates) and
/// its motion since the episode start (translation x, y; rotation term).
template <RobotModel Robot>
using TargetObservation = Eigen::Matrix<float, 3 * Robot::num_tips + 5, 1>;

/// A policy that commands the fingertip targets (behaviour cloning) instead of a residual on the
/// replay's: from command 1 on, the rollout sends act(obs) + offset, through the same IK and safety
/// layer. Its frame is the replay's shifted by the offset: the observation's fingertips have the
/// offset subtracted and its targets get it added back.
template <RobotModel Robot>
class TargetPolicy {
 public:
  virtual ~TargetPolicy() = default;
  /// Called before the first act() of an episode, with its offset (robot base frame, m).
  virtual void begin_episode(const Eigen::Vector3d& offset_m) = 0;
  /// The targets of command t (t = 1 .. T-1) after observation obs (valid until the next call).
  virtual const TipPositions<Robot>& act(const TargetObservation<Robot>& obs, int t) = 0;
};

/// What an episode replays: the robot's home, the objects' start, the replayed fingertip targets
/// a_r (robot base frame, m, one per control step), an offset added to all of them (the
/// spatial-generalisation shift of the detected object, robot base frame, m) and a constant
/// correction of each fingertip from step 1 on (robot base frame, m): what a residual policy with
/// one constant output would add (the gap diagnostic, hudor-gap); zero for an episode.
template <RobotModel Robot>
struct RolloutPlan {
  Configuration<Robot> q_home = Configuration<Robot>::Zero();
  std::vector<env::ObjectPose> objects;
  std::vector<TipPositions<Robot>> targets;
  Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();
  TipPositions<Robot> correction_m = TipPositions<Robot>::Zero();
  /// When set, the targets of commands 1 .. T-1 are this policy's (plus the offset) instead of the
  /// replay's; the replay's first target is still where the episode starts (not owned).
  TargetPolicy<Robot>* target_policy = nullptr;
};

/// Wall-clock time of an episode's parts (s).
struct RolloutTimes {
  double physics_s = 0, render_s = 0, tracking_s = 0, ik_s = 0, policy_s = 0;
};

/// What one episode did.
template <RobotModel Robot>
struct RolloutRecord {
  std::vector<cv::Mat> frames;  ///< T BGR frames (frame 0 after the reset to a_r,0)
  tracking::PointTracksf tracks;  ///< T x N
  /// obs_t for t = 1 .. T-1 (before action t) and the final one after the last frame: T entries.
  std::vector<policy::ResidualObservation<float, Robot::num_tips>> observations;
  Eigen::Matrix<double, 3 * Robot::num_tips, Eigen::Dynamic> residual_m;  ///< a_t - a_r,t - offset, t = 1 .. T-1 (columns)
  /// The fingertip targets commanded at frames 0 .. T-1 (a_t, stacked per tip, robot base frame, m)
  /// and the fingertips measured after them (FK of the measured joints).
  Eigen::Matrix<double, 3 * Robot::num_tips, Eigen::Dynamic> commanded_tips_m, measured_tips_m;
  int ik_not_converged = 0;        ///< steps whose IK stopped before converging (within the box)
  double worst_ik_residual_m = 0;  ///< the largest fingertip error of a step's IK
  /// The smallest collision clearance an IK solution reported (infinity for an IK without a
  /// collision term; retarget::TableClearanceIk: the hand's links above the table).
  double min_clearance_m = std::numeric_limits<double>::infinity();
  std::vector<std::string> refusals;  ///< the safety layer's reports of refused commands
  RolloutTimes times;
  [[nodiscard]] int steps() const { return static_cast<int>(frames.size()) - 1; }
};

/// How the residual is chosen.
enum class ResidualMode {
  replay,  ///< no residual: the open-loop replay (with the offset)
  explore, ///< training: the policy with its exploration, steps recorded for learning
  eval,    ///< the policy's mean action, nothing recorded
};

/// Seconds (steady clock) since t0: the rollout's, the trainer's and the evaluation's timings.
[[nodiscard]] inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// An environment's camera frame (RGB) as an 8-bit BGR cv::Mat (a copy), as the trackers take it.
inline void to_bgr(const env::RgbImage& rgb, cv::Mat& bgr) {
  const cv::Mat view(rgb.height, rgb.width, CV_8UC3, const_cast<std::uint8_t*>(rgb.data.data()));
  cv::cvtColor(view, bgr, cv::COLOR_RGB2BGR);
}

/// The residual policy of a robot model: its axes are the model's fingertips' (3 per tip).
template <RobotModel Robot>
using ResidualPolicyFor = policy::ResidualPolicy<float, Robot::num_tips>;

/// The fingertip targets as the residual policy stacks them (tip by tip, xyz; the model's tip order).
template <RobotModel Robot>
[[nodiscard]] Eigen::Matrix<float, 3 * Robot::num_tips, 1> stacked(const TipPositions<Robot>& tips) {
  return tips.template cast<float>().reshaped();
}

/// Runs one episode (see the file comment) with ik, any solver with solve(targets, seed, bounds)
/// -> IkResult (retarget::DampedLeastSquaresIk, retarget::TableClearanceIk, ...), warm-started
/// from the previous step inside the joint limits and the velocity box; the first configuration
/// is its solution seeded by retarget::cold_start from home. policy may be null only in
/// ResidualMode::replay.
/// after_command(env) is called after the reset and after every command (e.g. to record the
/// task's success state). Throws PipelineError if the object is not found in frame 0.
template <class Env, class Ik, class Tracker, class AfterCommand>
  requires env::Environment<Env>
[[nodiscard]] RolloutRecord<typename Env::Robot> run_rollout(env::SafetyLayer<Env>& safety, const RolloutPlan<typename Env::Robot>& plan,
                                                             const Ik& ik, ObjectObserver<Tracker>& observer, ResidualPolicyFor<typename Env::Robot>* policy,
                                                             ResidualMode mode, AfterCommand&& after_command,
                                                             const std::string& what = "episode") {
  using Robot = typename Env::Robot;
  using Clock = std::chrono::steady_clock;
  if (plan.targets.size() < 2) throw PipelineError(what + ": the plan has " + std::to_string(plan.targets.size()) + " steps, needs at least 2");
  if (mode != ResidualMode::replay && policy == nullptr) throw PipelineError(what + ": a policy mode without a policy");
  if (mode != ResidualMode::replay && plan.target_policy != nullptr) throw PipelineError(what + ": a residual policy and a target policy at once");
  RolloutRecord<Robot> out;
  const int steps = static_cast<int>(plan.targets.size());
  out.residual_m.setZero(3 * Robot::num_tips, steps - 1);
  const retarget::JointBounds<Robot> limits = retarget::JointBounds<Robot>::from_model();
  const env::SafetyLimits<Robot>& safe = safety.limits();
  const Configuration<Robot> max_step = 0.95 * safe.max_velocity * safe.control_period_s;
  const auto offset_tips = [&](const TipPositions<Robot>& tips) {
    return TipPositions<Robot>(tips.colwise() + plan.offset_m);
  };
  const auto timed = [](double& acc, auto&& f) {
    const auto t0 = Clock::now();
    f();
    acc += seconds_since(t0);
  };
  long commands = 0;
  const auto send = [&](const Configuration<Robot>& q) {
    timed(out.times.physics_s, [&] {
      const auto& report = safety.send_joint_targets(q);
      if (report.refused()) out.refusals.push_back(what + ": command " + std::to_string(commands) + ": " + report.describe());
    });
    ++commands;
    after_command(safety.inner());
  };
  const auto grab = [&] {
    cv::Mat bgr;
    timed(out.times.render_s, [&] { to_bgr(safety.camera_frame().image, bgr); });
    return bgr;
  };

  safety.reset({plan.q_home, plan.objects});
  // The object is found with the robot at home (nothing in front of it); the record starts once
  // the hand is at a_r,0.
  timed(out.times.tracking_s, [&] { observer.begin(grab(), what); });
  // The first configuration from home (a cold start with reproducible restarts), refined by ik.
  Configuration<Robot> q0;
  timed(out.times.ik_s, [&] {
    const TipPositions<Robot> first_targets = offset_tips(plan.targets.front());
    const auto first = ik.solve(first_targets, retarget::cold_start<Robot>(first_targets, plan.q_home), limits);
    q0 = first.q;
    out.min_clearance_m = std::min(out.min_clearance_m, static_cast<double>(first.clearance_m));
  });
  timed(out.times.physics_s, [&] { safety.reset({q0, plan.objects}); });
  after_command(safety.inner());
  out.commanded_tips_m.setZero(3 * Robot::num_tips, steps);
  out.measured_tips_m.setZero(3 * Robot::num_tips, steps);
  TipPositions<Robot> measured = Robot::tip_positions(safety.observe().q);
  out.commanded_tips_m.col(0) = offset_tips(plan.targets.front()).reshaped();
  out.measured_tips_m.col(0) = measured.reshaped();
  out.frames.reserve(static_cast<std::size_t>(steps));
  out.frames.push_back(grab());
  timed(out.times.tracking_s, [&] {
    observer.add(out.frames.back(), false);
    observer.rebase();
  });

  // obs_t (before command t): the targets a_r,t (+ offset) and s^t - s^(t-1), the measured
  // fingertips' change over the last command (none before the first).
  TipPositions<Robot> measured_before = measured;
  const auto observation = [&](int t) {
    policy::ResidualObservation<float, Robot::num_tips> obs;
    const int k = std::min(t, steps - 1);
    obs.targets = stacked<Robot>(offset_tips(plan.targets[static_cast<std::size_t>(k)]));
    obs.fingertip_change = stacked<Robot>(measured) - stacked<Robot>(measured_before);
    obs.object_centroid = observer.centroid();
    obs.object_motion = observer.motion();
    return obs;
  };
  if (policy != nullptr && mode != ResidualMode::replay) policy->begin_episode();
  if (plan.target_policy != nullptr) plan.target_policy->begin_episode(plan.offset_m);
  TargetObservation<Robot> target_obs;
  Configuration<Robot> q_prev = safety.hold_target();
  for (int t = 1; t < steps; ++t) {
    const policy::ResidualObservation<float, Robot::num_tips> obs = observation(t);
    out.observations.push_back(obs);
    TipPositions<Robot> targets = offset_tips(plan.targets[static_cast<std::size_t>(t)]) + plan.correction_m;
    if (plan.target_policy != nullptr) {
      target_obs << stacked<Robot>(TipPositions<Robot>(measured.colwise() - plan.offset_m)), obs.object_centroid, obs.object_motion;
      timed(out.times.policy_s, [&] { targets = offset_tips(plan.target_policy->act(target_obs, t)) + plan.correction_m; });
      out.residual_m.col(t - 1) = (targets - offset_tips(plan.targets[static_cast<std::size_t>(t)])).reshaped();
    }
    if (mode != ResidualMode::replay) {
      // The policy's a = a_r + residual, rebuilt in double from its (float) residual.
      timed(out.times.policy_s, [&] { static_cast<void>(policy->act(obs, mode == ResidualMode::eval)); });
      out.residual_m.col(t - 1) = policy->residual().template cast<double>();
      targets += out.residual_m.col(t - 1).reshaped(3, Robot::num_tips);
    }
    retarget::JointBounds<Robot> box;
    box.lower = limits.lower.cwiseMax(q_prev - max_step);
    box.upper = limits.upper.cwiseMin(q_prev + max_step);
    retarget::IkResult<Robot> result;
    timed(out.times.ik_s, [&] { result = ik.solve(targets, q_prev, box); });
    out.ik_not_converged += result.status != retarget::IkStatus::converged;
    out.worst_ik_residual_m = std::max(out.worst_ik_residual_m, static_cast<double>(result.residual_m));
    out.min_clearance_m = std::min(out.min_clearance_m, static_cast<double>(result.clearance_m));
    send(result.q);
    q_prev = safety.hold_target();
    measured_before = measured;
    measured = Robot::tip_positions(safety.observe().q);
    out.commanded_tips_m.col(t) = targets.reshaped();
    out.measured_tips_m.col(t) = measured.reshaped();
    out.frames.push_back(grab());
    timed(out.times.tracking_s, [&] { observer.add(out.frames.back()); });
  }
  out.observations.push_back(observation(steps));
  out.tracks = observer.tracks();
  return out;
}

}  // namespace hudor::pipeline
