#pragma once
// Joint-space helpers for any RobotModel: limits, clamping, random configurations.

#include <algorithm>
#include <cmath>
#include <numbers>

#include <hudor/core/random.hpp>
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

/// A configuration drawn uniformly within [lower, upper] (bounds an IK narrows, say); a joint
/// without finite bounds uniformly in [-pi, pi). Portable: the same seed, the same configuration.
template <RobotModel Robot, class Scalar = double>
Configuration<Robot, Scalar> random_configuration(const Configuration<Robot, Scalar>& lower, const Configuration<Robot, Scalar>& upper,
                                                  SplitMix64& rng) {
  Configuration<Robot, Scalar> q;
  for (int j = 0; j < Robot::dof; ++j) {
    const double lo = static_cast<double>(lower[j]), hi = static_cast<double>(upper[j]);
    const bool finite = std::isfinite(lo) && std::isfinite(hi);
    q[j] = static_cast<Scalar>(rng.uniform(finite ? lo : -std::numbers::pi, finite ? hi : std::numbers::pi));
  }
  return q;
}

/// The model's position limits as configurations (continuous joints: -inf, +inf).
template <RobotModel Robot, class Scalar = double>
Configuration<Robot, Scalar> lower_limits() {
  Configuration<Robot, Scalar> q;
  for (int j = 0; j < Robot::dof; ++j) q[j] = static_cast<Scalar>(Robot::lower_limits[j]);
  return q;
}
template <RobotModel Robot, class Scalar = double>
Configuration<Robot, Scalar> upper_limits() {
  Configuration<Robot, Scalar> q;
  for (int j = 0; j < Robot::dof; ++j) q[j] = static_cast<Scalar>(Robot::upper_limits[j]);
  return q;
}

/// A configuration drawn uniformly within the model's limits; continuous joints in [-pi, pi).
template <RobotModel Robot, class Scalar = double>
Configuration<Robot, Scalar> random_configuration(SplitMix64& rng) {
  return random_configuration<Robot, Scalar>(lower_limits<Robot, Scalar>(), upper_limits<Robot, Scalar>(), rng);
}

/// The middle of the limits (0 for joints without finite limits, the continuous ones): a neutral
/// reference pose, the IK's posture target and TRAC-IK's seed.
template <RobotModel Robot, class Scalar = double>
Configuration<Robot, Scalar> mid_limits() {
  Configuration<Robot, Scalar> q;
  for (int j = 0; j < Robot::dof; ++j) {
    const double lo = Robot::lower_limits[j], hi = Robot::upper_limits[j];
    q[j] = static_cast<Scalar>(has_position_limits<Robot>(j) && std::isfinite(lo) && std::isfinite(hi) ? 0.5 * (lo + hi) : 0.0);
  }
  return q;
}

}  // namespace hudor
