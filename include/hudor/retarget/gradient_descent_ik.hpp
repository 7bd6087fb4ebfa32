#pragma once
// The paper's fingertip IK (object-rewards kinematics/fingertip_ik_full_robot_solver.py), for any
// RobotModel, with two fixes: joint limits are enforced and convergence is checked per tip.
//
// Each iteration, for every tip t separately (the reference's one chain per finger):
//   dq_t = pinv(J_t) (p_t* - p_t),   J_t the tip's 3 x dof block (zero outside its chain),
// and q += lr .* sum_t dq_t, then q is projected onto the joint box. The per-joint learning rate
// lr is arm_learning_rate (1e-2) on arm joints and hand_to_arm_ratio (50) times that on hand
// joints; the arm's update is the sum over the fingers, a hand joint only gets its own finger's.
// pinv(J) = J^T (J J^T + eps I)^-1, eps tiny, so that a singular chain gives a finite step.
// Converged when every tip is within tolerance_m (1 mm) of its own target; at most 50 iterations.
// A pose target (position + orientation of one tip, e.g. a tool frame) uses the 6-row frame
// Jacobian the same way. Allocation-free; const and thread-safe.

#include "hudor/retarget/ik_common.hpp"

namespace hudor::retarget {

/// Settings of GradientDescentIk; the defaults are the reference implementation's.
template <RobotModel Robot, class Scalar = double>
struct GradientDescentOptions {
  Scalar arm_learning_rate = 1e-2;            ///< step fraction on arm joints
  Scalar hand_to_arm_ratio = 50;              ///< hand learning rate over the arm's
  int max_iterations = 50;                    ///< per attempt
  Scalar tolerance_m = 1e-3;                  ///< per tip, or the pose target's origin
  Scalar orientation_tolerance_rad = 1e-3;    ///< pose targets only
  Scalar pinv_damping = 1e-12;                ///< eps of the pseudo-inverse (m^2)
  RestartOptions restarts;                    ///< none by default (the reference has none)
};

template <RobotModel Robot, class Scalar = double>
class GradientDescentIk {
 public:
  static constexpr int dof = Robot::dof;
  using Options = GradientDescentOptions<Robot, Scalar>;
  using Config = Configuration<Robot, Scalar>;
  using Tips = TipPositions<Robot, Scalar>;
  using Pose = Eigen::Transform<Scalar, 3, Eigen::Isometry>;
  using Result = IkResult<Robot, Scalar>;
  using Bounds = JointBounds<Robot, Scalar>;

  explicit GradientDescentIk(Options options = {}, Bounds bounds = Bounds::from_model())
      : options_(options), bounds_(bounds) {
    const std::array<bool, dof> hand = hand_joint_mask<Robot>();
    for (int j = 0; j < dof; ++j)
      learning_rates_[j] = options_.arm_learning_rate * (hand[j] ? options_.hand_to_arm_ratio : Scalar(1));
  }

  const Options& options() const { return options_; }
  const Bounds& bounds() const { return bounds_; }
  /// The per-joint learning rates (arm, hand).
  const Config& learning_rates() const { return learning_rates_; }

  /// Fingertip position targets (3 x num_tips, root frame) from seed (projected onto the bounds).
  Result solve(const Tips& targets, const Config& seed) const { return solve(targets, seed, bounds_); }

  /// As above, within tighter bounds (e.g. the position limits intersected with a velocity box).
  Result solve(const Tips& targets, const Config& seed, const Bounds& bounds) const {
    return solve_with_restarts<Robot, Scalar>(
        [&](const Config& start) { return solve_tips_once(targets, start, bounds); }, seed, bounds,
        options_.restarts, Scalar(0));
  }

  /// A pose target (root frame) for tip `tip`.
  Result solve_pose(int tip, const Pose& target, const Config& seed) const {
    return solve_with_restarts<Robot, Scalar>(
        [&](const Config& start) { return solve_pose_once(tip, target, start); }, seed, bounds_, options_.restarts,
        Scalar(1));
  }

 private:
  template <int Rows, class DerivedJ, class DerivedE>
  Config pinv_step(const Eigen::MatrixBase<DerivedJ>& jac, const Eigen::MatrixBase<DerivedE>& e) const {
    const Eigen::Matrix<Scalar, Rows, dof> j = jac;
    return j.transpose() * internal::weighted_normal_solve(j, Config::Ones().eval(), options_.pinv_damping, e);
  }

  Result solve_tips_once(const Tips& targets, const Config& seed, const Bounds& bounds) const {
    Result r;
    r.q = bounds.clamp(seed);
    Tips positions;
    TipJacobian<Robot, Scalar> jac;
    r.status = IkStatus::max_iterations;
    for (int it = 0;; ++it) {
      Robot::tip_positions_and_jacobian(r.q, positions, jac);
      r.residual_m = (targets - positions).colwise().norm().maxCoeff();
      r.iterations = it;
      if (r.residual_m <= options_.tolerance_m) {
        r.status = IkStatus::converged;
        break;
      }
      if (it == options_.max_iterations) break;
      Config dq = Config::Zero();
      for (int t = 0; t < Robot::num_tips; ++t)
        dq += pinv_step<3>(jac.template middleRows<3>(3 * t), targets.col(t) - positions.col(t));
      const Config next = bounds.clamp(r.q + learning_rates_.cwiseProduct(dq));
      if ((next - r.q).template lpNorm<Eigen::Infinity>() == 0) {
        r.status = IkStatus::stalled;  // every step pushes against the bounds
        break;
      }
      r.q = next;
    }
    return r;
  }

  Result solve_pose_once(int tip, const Pose& target, const Config& seed) const {
    Result r;
    r.q = bounds_.clamp(seed);
    r.status = IkStatus::max_iterations;
    for (int it = 0;; ++it) {
      const Eigen::Matrix<Scalar, 6, 1> e = pose_error<Scalar>(target, Robot::tip_pose(r.q, tip));
      r.residual_m = e.template head<3>().norm();
      r.orientation_residual_rad = e.template tail<3>().norm();
      r.iterations = it;
      if (r.residual_m <= options_.tolerance_m && r.orientation_residual_rad <= options_.orientation_tolerance_rad) {
        r.status = IkStatus::converged;
        break;
      }
      if (it == options_.max_iterations) break;
      const Config dq = pinv_step<6>(Robot::tip_frame_jacobian(r.q, tip), e);
      const Config next = bounds_.clamp(r.q + learning_rates_.cwiseProduct(dq));
      if ((next - r.q).template lpNorm<Eigen::Infinity>() == 0) {
        r.status = IkStatus::stalled;
        break;
      }
      r.q = next;
    }
    return r;
  }

  Options options_;
  Bounds bounds_;
  Config learning_rates_;
};

}  // namespace hudor::retarget
