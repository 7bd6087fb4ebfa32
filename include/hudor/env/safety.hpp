#pragma once
// The safety layer: every joint command to a robot passes through it. It checks a command against
// the joint position limits, the joint velocity limits (the step from the last forwarded target over
// one control period), a workspace box for the fingertips (the model's FK of the target) and a
// watchdog on stale observations, and refuses non-finite commands. A refused command is never
// forwarded: the robot is held at the last forwarded target. Limits are never clamped silently:
// clamping happens only under LimitPolicy::clamp, and the report says so and what was clamped.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "hudor/env/environment.hpp"

namespace hudor::env {

/// Thrown for safety limits that are themselves invalid, or a reset to an unsafe configuration.
class SafetyError : public EnvError {
 public:
  using EnvError::EnvError;
};

/// Which check a command failed.
enum class SafetyCheck : std::uint8_t { non_finite, position_limit, velocity_limit, workspace, stale_observation };

[[nodiscard]] inline const char* to_string(SafetyCheck check) {
  switch (check) {
    case SafetyCheck::non_finite: return "non_finite";
    case SafetyCheck::position_limit: return "position_limit";
    case SafetyCheck::velocity_limit: return "velocity_limit";
    case SafetyCheck::workspace: return "workspace";
    case SafetyCheck::stale_observation: return "stale_observation";
  }
  return "unknown";
}

/// What to do with a command beyond the position or velocity limits. Non-finite commands, workspace
/// violations and stale observations are always refused.
enum class LimitPolicy : std::uint8_t { refuse, clamp };

/// One failed check. index: the joint (position, velocity, non-finite) or the tip (workspace), -1 for
/// the watchdog; axis: 0-2 for workspace violations, else -1. value and limit are in the check's unit:
/// rad (position), rad per control period (velocity: the commanded step and the allowed step),
/// m (workspace, robot-base frame), s (watchdog: the observation's age and the allowed age).
struct SafetyViolation {
  SafetyCheck check = SafetyCheck::non_finite;
  int index = -1;
  int axis = -1;
  double value = 0.0;
  double limit = 0.0;
};

/// The outcome of one command through the safety layer.
template <RobotModel Robot>
struct SafetyReport {
  enum class Outcome : std::uint8_t { forwarded, clamped, refused };
  static constexpr int capacity = 3 * Robot::dof + 3 * Robot::num_tips + 1;

  Outcome outcome = Outcome::forwarded;
  std::array<SafetyViolation, capacity> violations{};
  int num_violations = 0;
  Configuration<Robot> sent_target;  // what went to the robot: the command, its clamped version or the hold target
  /// For a stale observation: the feed that went quiet, when the environment names it (a
  /// stale_feed(max_age_s) member, e.g. the ROS bridge's topic); empty otherwise.
  std::string_view stale_feed;

  [[nodiscard]] bool forwarded() const { return outcome != Outcome::refused; }
  [[nodiscard]] bool refused() const { return outcome == Outcome::refused; }
  [[nodiscard]] bool has(SafetyCheck check) const {
    for (int i = 0; i < num_violations; ++i)
      if (violations[static_cast<std::size_t>(i)].check == check) return true;
    return false;
  }
  void add(const SafetyViolation& v) {
    if (num_violations < capacity) violations[static_cast<std::size_t>(num_violations++)] = v;
  }
  /// One line naming the outcome and every violation (joint and tip names from the model).
  [[nodiscard]] std::string describe() const {
    std::ostringstream out;
    out << (outcome == Outcome::forwarded ? "forwarded" : outcome == Outcome::clamped ? "clamped" : "refused");
    for (int i = 0; i < num_violations; ++i) {
      const SafetyViolation& v = violations[static_cast<std::size_t>(i)];
      out << "; " << to_string(v.check);
      if (v.check == SafetyCheck::stale_observation && !stale_feed.empty()) out << " (" << stale_feed << " went quiet)";
      if (v.check == SafetyCheck::workspace) {
        out << " tip " << Robot::tip_names[static_cast<std::size_t>(v.index)] << " axis " << "xyz"[v.axis];
      } else if (v.index >= 0) {
        out << " joint " << Robot::joint_names[static_cast<std::size_t>(v.index)];
      }
      out << " value " << v.value << " limit " << v.limit;
    }
    return out.str();
  }
};

/// The limits a SafetyLayer enforces. from_model() takes the model's position and velocity limits.
template <RobotModel Robot>
struct SafetyLimits {
  Configuration<Robot> lower;           // rad; -inf for continuous joints
  Configuration<Robot> upper;           // rad; +inf for continuous joints
  Configuration<Robot> max_velocity;    // rad/s
  double control_period_s = 0.0;        // the velocity check allows max_velocity * control_period_s per command
  Eigen::Vector3d workspace_min_m = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());
  Eigen::Vector3d workspace_max_m = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  double max_observation_age_s = std::numeric_limits<double>::infinity();
  LimitPolicy policy = LimitPolicy::refuse;

  /// The model's limits, the velocity limits scaled by velocity_scale (0, 1], the given period.
  [[nodiscard]] static SafetyLimits from_model(double control_period_s, double velocity_scale = 1.0) {
    SafetyLimits limits;
    for (int i = 0; i < Robot::dof; ++i) {
      limits.lower[i] = Robot::lower_limits[static_cast<std::size_t>(i)];
      limits.upper[i] = Robot::upper_limits[static_cast<std::size_t>(i)];
      limits.max_velocity[i] = Robot::velocity_limits[static_cast<std::size_t>(i)] * velocity_scale;
    }
    limits.control_period_s = control_period_s;
    return limits;
  }

  /// Throws SafetyError naming the first invalid field.
  void validate() const {
    auto fail = [](const std::string& field, double value) {
      std::ostringstream out;
      out << "SafetyLimits: invalid " << field << " = " << value;
      throw SafetyError(out.str());
    };
    if (!(control_period_s > 0.0) || !std::isfinite(control_period_s)) fail("control_period_s", control_period_s);
    if (!(max_observation_age_s > 0.0)) fail("max_observation_age_s", max_observation_age_s);
    for (int i = 0; i < Robot::dof; ++i) {
      const std::string joint(Robot::joint_names[static_cast<std::size_t>(i)]);
      if (std::isnan(lower[i]) || std::isnan(upper[i]) || !(lower[i] <= upper[i]))
        fail("lower/upper of joint " + joint, lower[i]);
      if (!(max_velocity[i] > 0.0) || !std::isfinite(max_velocity[i])) fail("max_velocity of joint " + joint, max_velocity[i]);
    }
    for (int a = 0; a < 3; ++a)
      if (std::isnan(workspace_min_m[a]) || std::isnan(workspace_max_m[a]) || !(workspace_min_m[a] < workspace_max_m[a]))
        fail(std::string("workspace_min_m/workspace_max_m axis ") + "xyz"[a], workspace_min_m[a]);
  }
};

/// Checks q_target against the limits, from the reference (the last forwarded target). Fills
/// report (outcome, violations, sent_target); under LimitPolicy::clamp, position and velocity
/// violations are clamped and reported, everything else is refused with sent_target = reference.
/// Allocation-free; the workspace check evaluates the model's FK once.
template <RobotModel Robot, class DerivedT, class DerivedR>
void check_command(const SafetyLimits<Robot>& limits, const Eigen::MatrixBase<DerivedT>& q_target,
                   const Eigen::MatrixBase<DerivedR>& reference, SafetyReport<Robot>& report) {
  report.num_violations = 0;
  report.stale_feed = {};
  report.outcome = SafetyReport<Robot>::Outcome::forwarded;
  const bool clamp = limits.policy == LimitPolicy::clamp;
  bool refuse = false;
  bool clamped = false;
  Configuration<Robot> target = q_target;
  for (int i = 0; i < Robot::dof; ++i) {
    if (!std::isfinite(target[i])) {
      report.add({SafetyCheck::non_finite, i, -1, target[i], 0.0});
      refuse = true;
    }
  }
  if (!refuse) {
    for (int i = 0; i < Robot::dof; ++i) {
      if (target[i] < limits.lower[i] || target[i] > limits.upper[i]) {
        const double bound = target[i] < limits.lower[i] ? limits.lower[i] : limits.upper[i];
        report.add({SafetyCheck::position_limit, i, -1, target[i], bound});
        if (clamp) {
          target[i] = bound;
          clamped = true;
        } else {
          refuse = true;
        }
      }
      const double step = target[i] - reference[i];
      const double max_step = limits.max_velocity[i] * limits.control_period_s;
      if (std::abs(step) > max_step * (1.0 + 1e-12)) {
        report.add({SafetyCheck::velocity_limit, i, -1, step, max_step});
        if (clamp) {
          target[i] = reference[i] + (step > 0.0 ? max_step : -max_step);
          clamped = true;
        } else {
          refuse = true;
        }
      }
    }
  }
  if (!refuse) {
    const TipPositions<Robot> tips = Robot::tip_positions(target);
    for (int t = 0; t < Robot::num_tips; ++t) {
      for (int a = 0; a < 3; ++a) {
        const double p = tips(a, t);
        if (p < limits.workspace_min_m[a] || p > limits.workspace_max_m[a]) {
          report.add({SafetyCheck::workspace, t, a, p, p < limits.workspace_min_m[a] ? limits.workspace_min_m[a] : limits.workspace_max_m[a]});
          refuse = true;
        }
      }
    }
  }
  if (refuse) {
    report.outcome = SafetyReport<Robot>::Outcome::refused;
    report.sent_target = reference;
  } else {
    report.outcome = clamped ? SafetyReport<Robot>::Outcome::clamped : SafetyReport<Robot>::Outcome::forwarded;
    report.sent_target = target;
  }
}

/// The fraction of each joint's velocity limit at which SafetyLayer::reset paces the motion home
/// (the ROS bridge's own reset pace, RosEnvironmentOptions::reset_velocity_scale).
inline constexpr double k_reset_velocity_fraction = 0.2;

/// Wraps an Environment (by reference) and models Environment itself: send_joint_targets() checks
/// each command and forwards it, its clamped version, or the hold target (the last forwarded one).
/// The wrapped environment is reachable only read-only (inner()): every motion passes the checks.
template <Environment Env>
class SafetyLayer {
 public:
  using Robot = typename Env::Robot;
  using Report = SafetyReport<Robot>;

  SafetyLayer(Env& env, const SafetyLimits<Robot>& limits) : env_(env), limits_(limits) {
    limits_.validate();
    hold_target_ = env_.observe().q;
  }

  /// Resets the scene to state, checking q_home like any command: refuses (throws SafetyError
  /// naming the joint, tip or step) a q_home that is non-finite, outside the joint limits or whose
  /// fingertips leave the workspace box. Unless Env resets instantly, the robot is first moved from
  /// its measured configuration to q_home along a straight line in joint space at
  /// k_reset_velocity_fraction of its velocity limits, every step through send_joint_targets (the
  /// watchdog included); a refused step stops the motion there and throws. Then env.reset(state)
  /// places the objects (the robot is already home).
  RobotObservation<Robot> reset(const ResetState<Robot>& state) {
    check_home(state.q_home);
    if constexpr (!ResetsInstantly<Env>) move_to(state.q_home, k_reset_velocity_fraction, "SafetyLayer::reset", "the motion home");
    RobotObservation<Robot> obs = env_.reset(state);
    hold_target_ = obs.q;
    return obs;
  }

  /// Checks q_target (rad) and sends what is safe; returns the report (also kept as last_report()).
  const Report& send_joint_targets(const Configuration<Robot>& q_target) {
    const RobotObservation<Robot> obs = env_.observe();
    const double age_s = env_.time_s() - obs.stamp_s;
    if (!(age_s <= limits_.max_observation_age_s)) {
      report_.num_violations = 0;
      report_.add({SafetyCheck::stale_observation, -1, -1, age_s, limits_.max_observation_age_s});
      report_.stale_feed = {};
      if constexpr (requires(const Env& e) { { e.stale_feed(0.0) } -> std::convertible_to<std::string_view>; })
        report_.stale_feed = env_.stale_feed(limits_.max_observation_age_s);
      report_.outcome = Report::Outcome::refused;
      report_.sent_target = hold_target_;
    } else {
      check_command(limits_, q_target, hold_target_, report_);
    }
    env_.send_joint_targets(report_.sent_target);
    hold_target_ = report_.sent_target;
    ++counts_[static_cast<std::size_t>(report_.outcome)];
    return report_;
  }

  /// Moves the robot from its measured configuration (within the limits) to q on a straight line in joint space at
  /// velocity_fraction (0, 1] of the limits' velocities, every step through send_joint_targets (the
  /// watchdog included). A refused step stops the motion there and throws SafetyError
  /// "<who>: step k of n of <motion> was ..."; so does a measured configuration that is not finite.
  /// Returns with q commanded for the last period (the robot may still be settling).
  void move_to(const Configuration<Robot>& q, double velocity_fraction, std::string_view who, std::string_view motion) {
    if (!(velocity_fraction > 0.0 && velocity_fraction <= 1.0))
      throw SafetyError(std::string(who) + ": the velocity fraction " + std::to_string(velocity_fraction) + " is not in (0, 1]");
    // From the measured configuration, each joint brought within its limits: a joint the load has
    // pushed a little past one (a finger sagging under gravity) starts from the limit, so that no
    // command of the motion leaves the limits. The commands are checked as any other.
    const Configuration<Robot> start = env_.observe().q.cwiseMax(limits_.lower).cwiseMin(limits_.upper);
    hold_target_ = start;
    const Configuration<Robot> delta = q - start;
    const Configuration<Robot> max_step = velocity_fraction * limits_.max_velocity * limits_.control_period_s;
    const double ratio = delta.cwiseAbs().cwiseQuotient(max_step).maxCoeff();
    if (!std::isfinite(ratio))
      throw SafetyError(std::string(who) + ": the measured configuration or the target is not finite; the robot cannot be moved");
    const long periods = std::max(1L, static_cast<long>(std::ceil(ratio)));
    for (long k = 1; k <= periods; ++k) {
      const Configuration<Robot> target = k == periods ? q : Configuration<Robot>(start + delta * (static_cast<double>(k) / static_cast<double>(periods)));
      const Report& report = send_joint_targets(target);
      if (report.refused())
        throw SafetyError(std::string(who) + ": step " + std::to_string(k) + " of " + std::to_string(periods) + " of " + std::string(motion) +
                          " was " + report.describe());
    }
  }

  [[nodiscard]] RobotObservation<Robot> observe() { return env_.observe(); }
  [[nodiscard]] decltype(auto) camera_frame() { return env_.camera_frame(); }
  [[nodiscard]] CameraInfo camera() const { return env_.camera(); }
  [[nodiscard]] Eigen::Isometry3d robot_base_pose() const { return env_.robot_base_pose(); }
  [[nodiscard]] double control_period_s() const { return env_.control_period_s(); }
  [[nodiscard]] double time_s() const { return env_.time_s(); }

  [[nodiscard]] const Report& last_report() const { return report_; }
  [[nodiscard]] const SafetyLimits<Robot>& limits() const { return limits_; }
  /// The target the robot is held at (the last one sent).
  [[nodiscard]] const Configuration<Robot>& hold_target() const { return hold_target_; }
  [[nodiscard]] long num_forwarded() const { return counts_[0]; }
  [[nodiscard]] long num_clamped() const { return counts_[1]; }
  [[nodiscard]] long num_refused() const { return counts_[2]; }
  /// The wrapped environment, read-only: commands reach it only through this layer.
  [[nodiscard]] const Env& inner() const { return env_; }

 private:
  void check_home(const Configuration<Robot>& q_home) const {
    SafetyLimits<Robot> strict = limits_;
    strict.policy = LimitPolicy::refuse;  // home is never clamped
    Report report;
    check_command(strict, q_home, q_home, report);  // from itself: no velocity term
    if (report.refused()) throw SafetyError("SafetyLayer::reset: q_home is " + report.describe());
  }

  Env& env_;
  SafetyLimits<Robot> limits_;
  Configuration<Robot> hold_target_;
  Report report_;
  std::array<long, 3> counts_{};
};

}  // namespace hudor::env
