#pragma once
// What the inverse-kinematics solvers share: the result and its status, joint bounds, the
// arm/hand split of a model's joints, pose errors and a reproducible random source for restarts.
//
// Targets are expressed in the model's root frame (metres, radians), like the RobotModel
// functions. Every solver takes validated input and allocates nothing per solve.

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <ctime>
#include <limits>
#include <string_view>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "hudor/core/random.hpp"
#include "hudor/kinematics/configuration.hpp"
#include "hudor/kinematics/robot_model.hpp"

namespace hudor::retarget {

/// How a solve ended. The returned configuration is within the joint bounds in every case.
enum class IkStatus : std::uint8_t {
  converged,       ///< residual within tolerance
  max_iterations,  ///< iteration (or restart) budget spent; the best configuration is returned
  stalled,         ///< no more progress though the gradient is not zero (e.g. damping runaway)
  unreachable,     ///< a local minimum of the residual within the bounds: best effort returned
};

/// The status as a lower-case word, as written in CSV files.
constexpr std::string_view to_string(IkStatus status) {
  switch (status) {
    case IkStatus::converged: return "converged";
    case IkStatus::max_iterations: return "max_iterations";
    case IkStatus::stalled: return "stalled";
    case IkStatus::unreachable: return "unreachable";
  }
  return "unknown";
}

/// The outcome of one solve.
template <RobotModel Robot, class Scalar = double>
struct IkResult {
  Configuration<Robot, Scalar> q = Configuration<Robot, Scalar>::Zero();
  IkStatus status = IkStatus::max_iterations;
  /// Fingertip targets: the largest tip position error (m). Pose targets: the position error (m).
  Scalar residual_m = std::numeric_limits<Scalar>::infinity();
  /// Pose targets: the orientation error angle (rad); 0 for position targets.
  Scalar orientation_residual_rad = 0;
  /// With a collision term: the smallest pair distance (m, negative in contact); else +infinity.
  Scalar clearance_m = std::numeric_limits<Scalar>::infinity();
  int iterations = 0;  ///< summed over restarts
  int restarts = 0;    ///< random restarts used after the first attempt from the seed
};

/// Box bounds on q. Continuous joints carry +-infinity.
template <RobotModel Robot, class Scalar = double>
struct JointBounds {
  Configuration<Robot, Scalar> lower;
  Configuration<Robot, Scalar> upper;

  /// The model's position limits.
  static JointBounds from_model() {
    return {lower_limits<Robot, Scalar>(), upper_limits<Robot, Scalar>()};
  }

  /// The projection of q onto the box.
  template <class Derived>
  Configuration<Robot, Scalar> clamp(const Eigen::MatrixBase<Derived>& q) const {
    return q.cwiseMax(lower).cwiseMin(upper);
  }

  template <class Derived>
  bool contains(const Eigen::MatrixBase<Derived>& q) const {
    return (q.array() >= lower.array()).all() && (q.array() <= upper.array()).all();
  }
};

/// Which joints belong to the hand: those that do not move every tip. Arm joints sit on the
/// chain shared by all tips. Read off the tip Jacobian's sparsity at three generic
/// configurations, so that it needs nothing beyond the RobotModel concept. A single-tip model
/// has no hand joints.
template <RobotModel Robot>
std::array<bool, Robot::dof> hand_joint_mask() {
  std::array<bool, Robot::dof> hand{};
  if constexpr (Robot::num_tips < 2) {
    return hand;
  } else {
    std::array<std::array<bool, Robot::num_tips>, Robot::dof> moves{};
    const Configuration<Robot> mid = mid_limits<Robot>();
    for (int sample = 0; sample < 3; ++sample) {
      Configuration<Robot> q = mid;
      for (int j = 0; j < Robot::dof; ++j) {
        // Irrational-looking offsets avoid configurations where an axis passes through a tip.
        q[j] += 0.1234 * std::sin(1.7 * (j + 1) + 2.3 * sample);
      }
      q = JointBounds<Robot>::from_model().clamp(q);
      const TipJacobian<Robot> jac = Robot::tip_jacobian(q);
      for (int j = 0; j < Robot::dof; ++j)
        for (int t = 0; t < Robot::num_tips; ++t)
          moves[j][t] = moves[j][t] || jac.template block<3, 1>(3 * t, j).squaredNorm() > 1e-20;
    }
    for (int j = 0; j < Robot::dof; ++j)
      hand[j] = !std::all_of(moves[j].begin(), moves[j].end(), [](bool m) { return m; });
    return hand;
  }
}

/// The 6-vector error of a pose: [p_target - p; log(R_target R^T)], both in the root frame, so
/// that a frame Jacobian step J dq = e moves the frame toward the target (KDL's diff()).
template <class Scalar>
Eigen::Matrix<Scalar, 6, 1> pose_error(const Eigen::Transform<Scalar, 3, Eigen::Isometry>& target,
                                       const Eigen::Transform<Scalar, 3, Eigen::Isometry>& current) {
  Eigen::Matrix<Scalar, 6, 1> e;
  e.template head<3>() = target.translation() - current.translation();
  const Eigen::Matrix<Scalar, 3, 3> r = target.linear() * current.linear().transpose();
  const Eigen::AngleAxis<Scalar> aa(r);
  e.template tail<3>() = aa.angle() * aa.axis();
  return e;
}

/// An array with every element set to value.
template <class T, int N>
constexpr std::array<T, N> filled_array(T value) {
  std::array<T, N> a{};
  a.fill(value);
  return a;
}

/// Random restarts, as TRAC-IK does: after the seed, starts drawn uniformly within the bounds.
struct RestartOptions {
  int max_restarts = 0;                  ///< attempts after the one from the seed
  double time_budget_us = 0;             ///< > 0: no new attempt after this (results then depend on timing)
  bool budget_in_cpu_time = false;       ///< measure the budget in this thread's CPU time, not wall time
  std::uint64_t generator_seed = 0x5EEDu;  ///< the restarts' generator seed: reproducible starts
};

/// Runs solve_once(seed), then solve_once(random start) until one converges or the budget is
/// spent; returns the converged or the best (lowest position + weighted orientation residual)
/// result, with iterations summed and `restarts` the attempt that produced it.
template <RobotModel Robot, class Scalar, class SolveOnce>
IkResult<Robot, Scalar> solve_with_restarts(SolveOnce&& solve_once, const Configuration<Robot, Scalar>& seed,
                                            const JointBounds<Robot, Scalar>& bounds, const RestartOptions& options,
                                            Scalar orientation_weight_m_per_rad) {
  const auto now_us = [&] {
    if (options.budget_in_cpu_time) {
      timespec t{};
      clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
      return 1e6 * static_cast<double>(t.tv_sec) + 1e-3 * static_cast<double>(t.tv_nsec);
    }
    return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now().time_since_epoch()).count();
  };
  const double start_us = options.time_budget_us > 0 ? now_us() : 0.0;
  IkResult<Robot, Scalar> best = solve_once(seed);
  if (best.status == IkStatus::converged || options.max_restarts <= 0) return best;
  const auto score = [&](const IkResult<Robot, Scalar>& r) {
    return r.residual_m + orientation_weight_m_per_rad * r.orientation_residual_rad;
  };
  SplitMix64 rng(options.generator_seed);
  int iterations = best.iterations;
  Scalar best_score = score(best);
  for (int r = 1; r <= options.max_restarts; ++r) {
    if (options.time_budget_us > 0 && now_us() - start_us >= options.time_budget_us) break;
    IkResult<Robot, Scalar> attempt = solve_once(random_configuration<Robot, Scalar>(bounds.lower, bounds.upper, rng));
    iterations += attempt.iterations;
    if (attempt.status == IkStatus::converged || score(attempt) < best_score) {
      best = attempt;
      best_score = score(attempt);
      best.restarts = r;
    }
    if (best.status == IkStatus::converged) break;
  }
  best.iterations = iterations;
  return best;
}

namespace internal {

/// y = (J diag(w) J^T + lambda I)^-1 b for a small fixed-size J (M x N), by forming the lower
/// triangle of the normal matrix and an unpivoted Cholesky factorisation (SPD for lambda > 0).
/// Hand-written because Eigen's fixed-size LLT and product paths are several times slower at
/// these sizes (12 x 22 for four fingertips); measured in bench/ik.
template <class Scalar, int M, int N, class DerivedB>
Eigen::Matrix<Scalar, M, 1> weighted_normal_solve(const Eigen::Matrix<Scalar, M, N>& jac,
                                                  const Eigen::Matrix<Scalar, N, 1>& w, Scalar lambda,
                                                  const Eigen::MatrixBase<DerivedB>& b) {
  const Eigen::Matrix<Scalar, N, M> jt = jac.transpose();
  const Eigen::Matrix<Scalar, N, M> jwt = w.asDiagonal() * jt;
  Eigen::Matrix<Scalar, M, M> l;
  for (int c = 0; c < M; ++c)
    for (int r = c; r < M; ++r) l(r, c) = jwt.col(r).dot(jt.col(c));
  for (int k = 0; k < M; ++k) {
    Scalar d = l(k, k) + lambda;
    for (int p = 0; p < k; ++p) d -= l(k, p) * l(k, p);
    d = std::sqrt(d);
    l(k, k) = d;
    for (int r = k + 1; r < M; ++r) {
      Scalar s = l(r, k);
      for (int p = 0; p < k; ++p) s -= l(r, p) * l(k, p);
      l(r, k) = s / d;
    }
  }
  Eigen::Matrix<Scalar, M, 1> y = b;
  for (int r = 0; r < M; ++r) {
    Scalar s = y[r];
    for (int p = 0; p < r; ++p) s -= l(r, p) * y[p];
    y[r] = s / l(r, r);
  }
  for (int r = M - 1; r >= 0; --r) {
    Scalar s = y[r];
    for (int p = r + 1; p < M; ++p) s -= l(p, r) * y[p];
    y[r] = s / l(r, r);
  }
  return y;
}

}  // namespace internal

}  // namespace hudor::retarget
