#pragma once
// Joint-space helpers for any RobotModel: limits, clamping, random configurations.

#include <algorithm>
#include <numbers>
#include <random>

#include <hudor/kinematics/robot_model.hpp>

namespace hudor {

/// True where the joint has finite position limits (revolute, prismatic), false for continuous joints.
template <RobotModel Robot>
constexpr bool has_position_limits(int joint) {
  return Robot::joint_types[joint] != JointType::continuous;
}

/// q with every limited joint clamped into [lower, upper] (continuous joints unchanged; NaN stays NaN).
template <RobotModel Robot, class Derived>
Configuration<Robot, typename Derived::Scalar> clamp_to_limits(const Eigen::MatrixBase<Derived>& q) {
  static_assert(Derived::SizeAtCompileTime == Robot::dof || Derived::SizeAtCompileTime == Eigen::Dynamic,
                "q must have dof entries");
  eigen_assert(q.size() == Robot::dof);
  using S = typename Derived::Scalar;
  Configuration<Robot, S> out = q;
  for (int i = 0; i < Robot::dof; ++i) {
    if (!has_position_limits<Robot>(i)) continue;
    if (out[i] < S(Robot::lower_limits[i])) out[i] = S(Robot::lower_limits[i]);
    if (out[i] > S(Robot::upper_limits[i])) out[i] = S(Robot::upper_limits[i]);
  }
  return out;
}

/// True if every limited joint lies within [lower - tolerance, upper + tolerance] (and q has no NaN).
template <RobotModel Robot, class Derived>
bool within_limits(const Eigen::MatrixBase<Derived>& q, double tolerance = 0.0) {
  eigen_assert(q.size() == Robot::dof);
  for (int i = 0; i < Robot::dof; ++i) {
    const double v = static_cast<double>(q[i]);
    if (v != v) return false;
    if (!has_position_limits<Robot>(i)) continue;
    if (v < Robot::lower_limits[i] - tolerance || v > Robot::upper_limits[i] + tolerance) return false;
  }
  return true;
}

/// A configuration drawn uniformly within the limits; continuous joints uniformly in [-pi, pi].
template <RobotModel Robot, class Scalar = double, class Rng>
Configuration<Robot, Scalar> random_configuration(Rng& rng) {
  Configuration<Robot, Scalar> q;
  for (int i = 0; i < Robot::dof; ++i) {
    const bool limited = has_position_limits<Robot>(i);
    const double lo = limited ? Robot::lower_limits[i] : -std::numbers::pi;
    const double hi = limited ? Robot::upper_limits[i] : std::numbers::pi;
    q[i] = Scalar(lo == hi ? lo : std::uniform_real_distribution<double>(lo, hi)(rng));
  }
  return q;
}

/// The middle of the limits (0 for continuous joints): a neutral reference pose.
template <RobotModel Robot>
Configuration<Robot> mid_limits() {
  Configuration<Robot> q;
  for (int i = 0; i < Robot::dof; ++i)
    q[i] = has_position_limits<Robot>(i) ? 0.5 * (Robot::lower_limits[i] + Robot::upper_limits[i]) : 0.0;
  return q;
}

}  // namespace hudor
