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
#include <functional>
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

/// Throws PipelineError when an episode is asked for a residual policy's mode without one, or for
/// a residual policy and a target policy at once (mode other than replay with plan.target_policy).
template <RobotModel Robot, int Tips>
void check_policies(const policy::ResidualPolicy<float, Tips>* policy, ResidualMode mode, const TargetPolicy<Robot>* target_policy,
                    const std::string& what) {
  if (mode != ResidualMode::replay && policy == nullptr) throw PipelineError(what + ": a policy mode without a policy");
  if (mode != ResidualMode::replay && target_policy != nullptr) throw PipelineError(what + ": a residual policy and a target policy at once");
}

/// One episode (see the file comment) played step by step: the episode engine. The constructor
/// resets the scene, finds the object with the robot at home and brings the hand to a_r,0 (frame 0);
/// then each step(residual) commands step t (a_r,t + offset + correction + residual) and tracks the
/// frame after it, until done(). With the plan's target_policy (behaviour cloning), step() commands
/// its targets instead (a_t = pi(obs_t) + offset + correction; the stepper tells it the episode's
/// start and times it). observation() is what a policy acts on before the next step (after
/// the last one, the final observation). run_rollout plays a whole episode with a
/// policy::ResidualPolicy; a caller that chooses the residuals itself (a Python policy, a gym-style
/// environment) drives the same steps.
/// ik: any solver with solve(targets, seed, bounds) -> IkResult (retarget::DampedLeastSquaresIk,
/// retarget::TableClearanceIk, ...), warm-started from the previous step inside the joint limits and
/// the velocity box; the first configuration is its solution seeded by retarget::cold_start from
/// home. after_command(env) is called after the reset and after every command (e.g. to record the
/// task's success state). safety, plan, ik and observer must outlive the stepper.
template <class Env, class Ik, class Tracker>
  requires env::Environment<Env>
class RolloutStepper {
 public:
  using Robot = typename Env::Robot;
  using Observation = policy::ResidualObservation<float, Robot::num_tips>;
  using Residual = Eigen::Matrix<double, 3 * Robot::num_tips, 1>;  ///< stacked per tip, robot base frame, m
  using AfterCommand = std::function<void(const Env&)>;

  /// Throws PipelineError for a plan of fewer than 2 steps, or when the object is not found in frame 0.
  RolloutStepper(env::SafetyLayer<Env>& safety, const RolloutPlan<Robot>& plan, const Ik& ik, ObjectObserver<Tracker>& observer,
                 AfterCommand after_command, std::string what = "episode")
      : safety_(safety), plan_(plan), ik_(ik), observer_(observer), after_command_(std::move(after_command)), what_(std::move(what)),
        steps_(static_cast<int>(plan.targets.size())), limits_(retarget::JointBounds<Robot>::from_model()) {
    if (steps_ < 2) throw PipelineError(what_ + ": the plan has " + std::to_string(steps_) + " steps, needs at least 2");
    const env::SafetyLimits<Robot>& safe = safety_.limits();
    max_step_ = 0.95 * safe.max_velocity * safe.control_period_s;
    out_.residual_m.setZero(3 * Robot::num_tips, steps_ - 1);
    safety_.reset({plan_.q_home, plan_.objects});
    // The object is found with the robot at home (nothing in front of it); the record starts once
    // the hand is at a_r,0.
    timed(out_.times.tracking_s, [&] { observer_.begin(grab(), what_); });
    // The first configuration from home (a cold start with reproducible restarts), refined by ik.
    Configuration<Robot> q0;
    timed(out_.times.ik_s, [&] {
      const TipPositions<Robot> first_targets = offset_tips(plan_.targets.front());
      const auto first = ik_.solve(first_targets, retarget::cold_start<Robot>(first_targets, plan_.q_home), limits_);
      q0 = first.q;
      out_.min_clearance_m = std::min(out_.min_clearance_m, static_cast<double>(first.clearance_m));
    });
    timed(out_.times.physics_s, [&] { safety_.reset({q0, plan_.objects}); });
    after_command_(safety_.inner());
    out_.commanded_tips_m.setZero(3 * Robot::num_tips, steps_);
    out_.measured_tips_m.setZero(3 * Robot::num_tips, steps_);
    measured_ = Robot::tip_positions(safety_.observe().q);
    measured_before_ = measured_;
    out_.commanded_tips_m.col(0) = offset_tips(plan_.targets.front()).reshaped();
    out_.measured_tips_m.col(0) = measured_.reshaped();
    out_.frames.reserve(static_cast<std::size_t>(steps_));
    out_.frames.push_back(grab());
    timed(out_.times.tracking_s, [&] {
      observer_.add(out_.frames.back(), false);
      observer_.rebase();
    });
    q_prev_ = safety_.hold_target();
    observe_next();
    if (plan_.target_policy != nullptr) plan_.target_policy->begin_episode(plan_.offset_m);
  }
  RolloutStepper(const RolloutStepper&) = delete;
  RolloutStepper& operator=(const RolloutStepper&) = delete;

  /// The plan's length T: T - 1 steps follow frame 0.
  [[nodiscard]] int steps() const { return steps_; }
  /// The next step's index t (1 .. T-1); T once every step has been taken.
  [[nodiscard]] int next_step() const { return t_; }
  [[nodiscard]] bool done() const { return t_ >= steps_; }
  /// obs_t, what the policy acts on before step t (after the last step, the final observation).
  [[nodiscard]] const Observation& observation() const { return out_.observations.back(); }
  /// The episode so far (its frames, commands, measurements; the tracks are filled by finish()).
  [[nodiscard]] const RolloutRecord<Robot>& record() const { return out_; }
  /// The timing of the episode's parts, the policy's included (its caller times it).
  [[nodiscard]] RolloutTimes& times() { return out_.times; }

  /// Whether the plan's target policy chooses the targets (step() asks it; step(residual) is refused).
  [[nodiscard]] const TargetPolicy<Robot>* target_policy() const { return plan_.target_policy; }

  /// Commands step t with the replayed targets alone (the open-loop replay), or with the plan's
  /// target policy's targets when it has one.
  void step() { command(nullptr); }
  /// Commands step t with a_r,t + offset + correction + residual; residual finite (the caller's
  /// check: the policy's residual is within its limit, a Python one is checked where it enters).
  /// Throws PipelineError for a plan with a target policy.
  void step(const Residual& residual_m) {
    if (plan_.target_policy != nullptr) throw PipelineError(what_ + ": a residual step in an episode a target policy commands");
    command(&residual_m);
  }

  /// The episode's record with the object's tracks; the stepper is spent. Throws PipelineError when
  /// steps remain.
  [[nodiscard]] RolloutRecord<Robot> finish() {
    if (!done())
      throw PipelineError(what_ + ": finish() after " + std::to_string(t_ - 1) + " of " + std::to_string(steps_ - 1) + " steps");
    out_.tracks = observer_.tracks();
    return std::move(out_);
  }

 private:
  using Clock = std::chrono::steady_clock;

  template <class F>
  static void timed(double& acc, F&& f) {
    const auto t0 = Clock::now();
    f();
    acc += seconds_since(t0);
  }
  [[nodiscard]] TipPositions<Robot> offset_tips(const TipPositions<Robot>& tips) const {
    return TipPositions<Robot>(tips.colwise() + plan_.offset_m);
  }
  [[nodiscard]] cv::Mat grab() {
    cv::Mat bgr;
    timed(out_.times.render_s, [&] { to_bgr(safety_.camera_frame().image, bgr); });
    return bgr;
  }
  // obs_t for the next step t (the final observation once done), appended to the record: the
  // targets a_r,t (+ offset) and s^t - s^(t-1), the measured fingertips' change over the last
  // command (none before the first).
  void observe_next() {
    Observation obs;
    const int k = std::min(t_, steps_ - 1);
    obs.targets = stacked<Robot>(offset_tips(plan_.targets[static_cast<std::size_t>(k)]));
    obs.fingertip_change = stacked<Robot>(measured_) - stacked<Robot>(measured_before_);
    obs.object_centroid = observer_.centroid();
    obs.object_motion = observer_.motion();
    out_.observations.push_back(obs);
  }

  void command(const Residual* residual_m) {
    if (done()) throw PipelineError(what_ + ": a step after the last of " + std::to_string(steps_ - 1));
    const int t = t_;
    TipPositions<Robot> targets = offset_tips(plan_.targets[static_cast<std::size_t>(t)]) + plan_.correction_m;
    if (plan_.target_policy != nullptr) {
      // Its observation: the fingertips measured before the command, in its frame (minus the
      // offset), and obs_t's object features; its targets get the offset back.
      const Observation& obs = observation();
      TargetObservation<Robot> target_obs;
      target_obs << stacked<Robot>(TipPositions<Robot>(measured_.colwise() - plan_.offset_m)), obs.object_centroid, obs.object_motion;
      timed(out_.times.policy_s, [&] { targets = offset_tips(plan_.target_policy->act(target_obs, t)) + plan_.correction_m; });
      out_.residual_m.col(t - 1) = (targets - offset_tips(plan_.targets[static_cast<std::size_t>(t)])).reshaped();
    }
    if (residual_m != nullptr) {
      out_.residual_m.col(t - 1) = *residual_m;
      targets += residual_m->reshaped(3, Robot::num_tips);
    }
    retarget::JointBounds<Robot> box;
    box.lower = limits_.lower.cwiseMax(q_prev_ - max_step_);
    box.upper = limits_.upper.cwiseMin(q_prev_ + max_step_);
    retarget::IkResult<Robot> result;
    timed(out_.times.ik_s, [&] { result = ik_.solve(targets, q_prev_, box); });
    out_.ik_not_converged += result.status != retarget::IkStatus::converged;
    out_.worst_ik_residual_m = std::max(out_.worst_ik_residual_m, static_cast<double>(result.residual_m));
    out_.min_clearance_m = std::min(out_.min_clearance_m, static_cast<double>(result.clearance_m));
    timed(out_.times.physics_s, [&] {
      const auto& report = safety_.send_joint_targets(result.q);
      if (report.refused()) out_.refusals.push_back(what_ + ": command " + std::to_string(commands_) + ": " + report.describe());
      // A feed that went quiet stops the episode (the robot is held): nothing after it is measured.
      if (report.has(env::SafetyCheck::stale_observation))
        throw PipelineError(what_ + ": stopped at command " + std::to_string(commands_) + ": " + report.describe());
    });
    ++commands_;
    after_command_(safety_.inner());
    q_prev_ = safety_.hold_target();
    measured_before_ = measured_;
    measured_ = Robot::tip_positions(safety_.observe().q);
    out_.commanded_tips_m.col(t) = targets.reshaped();
    out_.measured_tips_m.col(t) = measured_.reshaped();
    out_.frames.push_back(grab());
    timed(out_.times.tracking_s, [&] { observer_.add(out_.frames.back()); });
    ++t_;
    observe_next();
  }

  env::SafetyLayer<Env>& safety_;
  const RolloutPlan<Robot>& plan_;
  const Ik& ik_;
  ObjectObserver<Tracker>& observer_;
  AfterCommand after_command_;
  std::string what_;
  int steps_;
  retarget::JointBounds<Robot> limits_;
  Configuration<Robot> max_step_;
  RolloutRecord<Robot> out_;
  TipPositions<Robot> measured_, measured_before_;
  Configuration<Robot> q_prev_;
  long commands_ = 0;
  int t_ = 1;
};

/// Plays the rest of stepper's episode with policy (null only in ResidualMode::replay): at each
/// step the policy's residual (its mean action in eval) or none (the replay, or the plan's target
/// policy's targets: mode replay). The one loop every episode runs.
template <class Stepper, int Tips>
void play(Stepper& stepper, policy::ResidualPolicy<float, Tips>* policy, ResidualMode mode, const std::string& what = "episode") {
  check_policies(policy, mode, stepper.target_policy(), what);
  if (mode != ResidualMode::replay) policy->begin_episode();
  while (!stepper.done()) {
    if (mode == ResidualMode::replay) {
      stepper.step();
      continue;
    }
    // The policy's a = a_r + residual, rebuilt in double from its (float) residual.
    const auto t0 = std::chrono::steady_clock::now();
    static_cast<void>(policy->act(stepper.observation(), mode == ResidualMode::eval));
    stepper.times().policy_s += seconds_since(t0);
    stepper.step(policy->residual().template cast<double>());
  }
}

/// Runs one episode (RolloutStepper) with a policy (play): the episode's record. policy may be null
/// only in ResidualMode::replay. Throws PipelineError if the object is not found in frame 0, and
/// when a command is refused because the observations went stale (the report names the quiet feed).
template <class Env, class Ik, class Tracker, class AfterCommand>
  requires env::Environment<Env>
[[nodiscard]] RolloutRecord<typename Env::Robot> run_rollout(env::SafetyLayer<Env>& safety, const RolloutPlan<typename Env::Robot>& plan,
                                                             const Ik& ik, ObjectObserver<Tracker>& observer, ResidualPolicyFor<typename Env::Robot>* policy,
                                                             ResidualMode mode, AfterCommand&& after_command,
                                                             const std::string& what = "episode") {
  check_policies(policy, mode, plan.target_policy, what);  // before the scene is reset
  RolloutStepper<Env, Ik, Tracker> stepper(safety, plan, ik, observer, std::forward<AfterCommand>(after_command), what);
  play(stepper, policy, mode, what);
  return stepper.finish();
}

}  // namespace hudor::pipeline
