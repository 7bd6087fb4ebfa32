#pragma once
// Weighted damped least squares (Levenberg-Marquardt) inverse kinematics for any RobotModel.
//
// One iteration solves  min ||S (e - J dq)||^2 + lambda ||dq||^2_W  within the joint bounds:
//   dq = W^-1 J^T (J W^-1 J^T + lambda I)^-1 e  (an m x m system, m = task rows),
// where W^-1 = diag(joint step weights): hand joints move hand_to_arm_step_ratio (50) times more
// readily than arm joints, the priority the paper's learning rates give the hand.
//  - Damping: error-based (Sugihara 2011), lambda = scale * (0.5 e^T e) + floor, with Nielsen's
//    back-off on a rejected step (scale *= nu, nu *= 2) and its decay on acceptance.
//  - Hard bounds: an active set. A joint whose step would leave its box is fixed at the bound and
//    the step is re-solved for the others, so every iterate, and the result, is inside the box.
//    If that step does not lower the cost, a truncated one (stopped at the first bound) is tried.
//  - Posture: z = posture_gain (rest - q) projected into the (W-weighted) null space of the task,
//    dq = J#(e - J z) + z, only while the residual exceeds posture_residual_m (1 mm) so the last
//    iterations are pure Gauss-Newton; a step whose cost does not fall is retried without it.
//    It also keeps joints off their limits along a trajectory (measured in bench/ik).
//  - Collision (optional): rows appended to the task, residual (margin - distance) with the
//    distance gradient, active only below the margin (see NoCollisionTerm for the interface).
//  - Random restarts (optional, TRAC-IK style): after the seed, configurations drawn uniformly
//    in the bounds from a fixed generator seed, so results stay bit-identical unless a wall-clock
//    budget is set.
// Status: converged (task within tolerance and, with a collision term, no contact); unreachable
// (a local minimum within the bounds: the projected gradient vanishes, or at the iteration limit
// the cost fell by under 1 % over 10 iterations); stalled (20 steps without progress);
// max_iterations. The task rows are unweighted metres for tips; for a pose, metres and radians
// times orientation_weight_m_per_rad.
// Nothing allocates (fixed-size matrices; a collision term may, FCL's GJK does); the solver is
// const and thread-safe without a collision term (CollisionConstraintRows holds a workspace).

#include <cmath>

#include "hudor/retarget/ik_common.hpp"

namespace hudor::retarget {

/// The collision interface DampedLeastSquaresIk accepts, and its no-op default. A term fills
/// up to max_rows rows: residual r_k = margin - distance_k (> 0 when too close, else the row is
/// zero) and jacobian row k = d distance_k / dq, and returns the smallest distance (m).
/// hudor::collision::CollisionConstraintRows (FCL, collision/self_collision.hpp) is one.
struct NoCollisionTerm {
  static constexpr int max_rows = 0;
};

template <class Term, class Robot, class Scalar>
concept CollisionTerm =
    (Term::max_rows == 0) ||
    requires(const Term& term, const Configuration<Robot, Scalar>& q, Eigen::Matrix<Scalar, Term::max_rows, 1>& r,
             Eigen::Matrix<Scalar, Term::max_rows, Robot::dof>& jac) {
      { term.rows(q, r, jac) } -> std::convertible_to<Scalar>;
    };

/// Settings of DampedLeastSquaresIk; the defaults suit the JACO + Allegro fingertip problem.
template <RobotModel Robot, class Scalar = double>
struct DampedLeastSquaresOptions {
  int max_iterations = 100;                   ///< per attempt
  Scalar position_tolerance_m = 1e-4;         ///< per tip (tips), or of the frame origin (pose)
  Scalar orientation_tolerance_rad = 1e-4;    ///< pose targets only
  Scalar hand_to_arm_step_ratio = 50;         ///< W^-1 of hand joints over arm joints
  Scalar damping_scale = 1;                   ///< initial lambda / (0.5 e^T e)
  Scalar damping_floor = 1e-9;                ///< lambda's lower bound (m^2)
  Scalar posture_gain = 0.05;                 ///< fraction of (rest - q) per iteration, null space
  Scalar posture_residual_m = 1e-3;           ///< the posture acts only while the residual exceeds it
  Configuration<Robot, Scalar> rest = mid_limits<Robot, Scalar>();  ///< posture target
  Scalar orientation_weight_m_per_rad = 1;    ///< pose targets: metres one radian is worth
  std::array<Scalar, Robot::num_tips> tip_weights = filled_array<Scalar, Robot::num_tips>(Scalar(1));  ///< 0 ignores a tip
  Scalar gradient_tolerance = 1e-7;           ///< W^-1 |J^T e|_inf / |e| (m/rad): stop, local minimum
  Scalar stationary_tolerance = 1e-3;         ///< the same at the end: unreachable rather than stalled
  Scalar flat_cost_fraction = 1e-2;           ///< cost fall over the last 10 iterations: below, unreachable
  int stall_iterations = 20;                  ///< rejected or negligible steps in a row
  RestartOptions restarts;                    ///< none by default
};

template <RobotModel Robot, class Scalar = double, class Collision = NoCollisionTerm>
  requires CollisionTerm<Collision, Robot, Scalar>
class DampedLeastSquaresIk {
 public:
  static constexpr int dof = Robot::dof;
  using Config = Configuration<Robot, Scalar>;
  using Tips = TipPositions<Robot, Scalar>;
  using Pose = Eigen::Transform<Scalar, 3, Eigen::Isometry>;
  using Result = IkResult<Robot, Scalar>;
  using Bounds = JointBounds<Robot, Scalar>;

  using Options = DampedLeastSquaresOptions<Robot, Scalar>;

  explicit DampedLeastSquaresIk(Options options = {}, Collision collision = {},
                                Bounds bounds = Bounds::from_model())
      : options_(std::move(options)), collision_(std::move(collision)), bounds_(bounds) {
    const std::array<bool, dof> hand = hand_joint_mask<Robot>();
    for (int j = 0; j < dof; ++j) step_weights_[j] = hand[j] ? options_.hand_to_arm_step_ratio : Scalar(1);
  }

  const Options& options() const { return options_; }
  const Bounds& bounds() const { return bounds_; }
  /// W^-1: how readily each joint moves (arm 1, hand hand_to_arm_step_ratio).
  const Config& step_weights() const { return step_weights_; }

  /// Fingertip position targets (3 x num_tips, root frame), warm-started from seed. A seed
  /// outside the bounds is projected onto them first.
  Result solve(const Tips& targets, const Config& seed) const { return solve(targets, seed, bounds_); }

  /// As above, within tighter bounds (e.g. the position limits intersected with a velocity box).
  Result solve(const Tips& targets, const Config& seed, const Bounds& bounds) const {
    TipTask task{targets, options_};
    return solve_with_restarts(task, seed, bounds);
  }

  /// A full pose target (position and orientation, root frame) for tip `tip` (e.g. a tool frame).
  Result solve_pose(int tip, const Pose& target, const Config& seed) const {
    return solve_pose(tip, target, seed, bounds_);
  }

  Result solve_pose(int tip, const Pose& target, const Config& seed, const Bounds& bounds) const {
    PoseTask task{tip, target, options_};
    return solve_with_restarts(task, seed, bounds);
  }

 private:

  struct TipTask {
    static constexpr int rows = 3 * Robot::num_tips;
    const Tips& targets;
    const Options& options;

    template <class E, class J>
    void evaluate(const Config& q, E& e, J& jac, Scalar& residual_m, Scalar& orientation_rad) const {
      Tips positions;
      TipJacobian<Robot, Scalar> tip_jac;
      Robot::tip_positions_and_jacobian(q, positions, tip_jac);
      residual_m = 0;
      orientation_rad = 0;
      for (int t = 0; t < Robot::num_tips; ++t) {
        const Scalar w = options.tip_weights[t];
        const Eigen::Matrix<Scalar, 3, 1> d = targets.col(t) - positions.col(t);
        if (w > 0) residual_m = std::max(residual_m, d.norm());
        e.template segment<3>(3 * t) = w * d;
        jac.template middleRows<3>(3 * t) = w * tip_jac.template middleRows<3>(3 * t);
      }
    }

    bool converged(Scalar residual_m, Scalar) const { return residual_m <= options.position_tolerance_m; }
  };

  struct PoseTask {
    static constexpr int rows = 6;
    int tip;
    const Pose& target;
    const Options& options;

    template <class E, class J>
    void evaluate(const Config& q, E& e, J& jac, Scalar& residual_m, Scalar& orientation_rad) const {
      const Eigen::Matrix<Scalar, 6, 1> d = pose_error<Scalar>(target, Robot::tip_pose(q, tip));
      residual_m = d.template head<3>().norm();
      orientation_rad = d.template tail<3>().norm();
      const Scalar w = options.orientation_weight_m_per_rad;
      e.template head<3>() = d.template head<3>();
      e.template segment<3>(3) = w * d.template tail<3>();
      const FrameJacobian<Robot, Scalar> frame_jac = Robot::tip_frame_jacobian(q, tip);
      jac.template topRows<3>() = frame_jac.template topRows<3>();
      jac.template middleRows<3>(3) = w * frame_jac.template bottomRows<3>();
    }

    bool converged(Scalar residual_m, Scalar orientation_rad) const {
      return residual_m <= options.position_tolerance_m && orientation_rad <= options.orientation_tolerance_rad;
    }
  };

  template <class Task>
  static constexpr int total_rows = Task::rows + Collision::max_rows;

  // The stacked residual at q: task rows, then collision rows.
  template <class Task>
  struct Evaluation {
    Eigen::Matrix<Scalar, total_rows<Task>, 1> e;
    Eigen::Matrix<Scalar, total_rows<Task>, dof> jac;
    Scalar residual_m = 0;
    Scalar orientation_rad = 0;
    Scalar cost = 0;  // 0.5 e^T e
    Scalar clearance_m = std::numeric_limits<Scalar>::infinity();  // smallest collision distance
  };

  template <class Task>
  void evaluate(const Task& task, const Config& q, Evaluation<Task>& ev) const {
    task.evaluate(q, ev.e, ev.jac, ev.residual_m, ev.orientation_rad);
    if constexpr (Collision::max_rows > 0) {
      Eigen::Matrix<Scalar, Collision::max_rows, 1> r;
      Eigen::Matrix<Scalar, Collision::max_rows, dof> jc;
      ev.clearance_m = collision_.rows(q, r, jc);
      ev.e.template tail<Collision::max_rows>() = r;
      ev.jac.template bottomRows<Collision::max_rows>() = jc;
    }
    ev.cost = Scalar(0.5) * ev.e.squaredNorm();
  }

  // The bound-constrained LM step at q (active set: violators fixed at their bound, re-solve).
  // kind: clamp (a joint that would cross its bound is held at it, the rest re-solved) or truncate
  // (joints at a bound pushing outward are held, the step is shortened to the first bound hit).
  enum class StepKind { clamp, truncate };

  template <class Task>
  Config constrained_step(const Evaluation<Task>& ev, const Config& q, const Bounds& bounds, Scalar lambda,
                          bool with_posture, StepKind kind) const {
    constexpr int m = total_rows<Task>;
    std::array<bool, dof> fixed{};
    Config dq_fixed = Config::Zero();
    Config dq = Config::Zero();
    Config posture = Config::Zero();
    if (with_posture) posture = options_.posture_gain * (options_.rest - q);
    for (int pass = 0; pass <= dof; ++pass) {
      Config winv = step_weights_;
      Config z = posture;
      for (int j = 0; j < dof; ++j)
        if (fixed[j]) winv[j] = z[j] = 0;
      const Eigen::Matrix<Scalar, m, 1> rhs = ev.e - ev.jac * (dq_fixed + z);
      const Eigen::Matrix<Scalar, m, 1> y = internal::weighted_normal_solve(ev.jac, winv, lambda, rhs);
      dq = winv.cwiseProduct(ev.jac.transpose() * y) + z + dq_fixed;
      bool violated = false;
      for (int j = 0; j < dof; ++j) {
        if (fixed[j]) continue;
        const Scalar next = q[j] + dq[j];
        if (next < bounds.lower[j] || next > bounds.upper[j]) {
          const bool at_bound = next < bounds.lower[j] ? q[j] <= bounds.lower[j] : q[j] >= bounds.upper[j];
          if (kind == StepKind::truncate && !at_bound) continue;
          fixed[j] = true;
          dq_fixed[j] = (next < bounds.lower[j] ? bounds.lower[j] : bounds.upper[j]) - q[j];
          violated = true;
        }
      }
      if (!violated) break;
    }
    if (kind == StepKind::truncate) {
      Scalar alpha = 1;
      for (int j = 0; j < dof; ++j) {
        if (fixed[j]) continue;
        if (q[j] + dq[j] > bounds.upper[j]) alpha = std::min(alpha, (bounds.upper[j] - q[j]) / dq[j]);
        if (q[j] + dq[j] < bounds.lower[j]) alpha = std::min(alpha, (bounds.lower[j] - q[j]) / dq[j]);
      }
      dq *= alpha;
    }
    return dq;
  }

  // |J^T e|_inf over the joints free to move in the descent direction, relative to |e|.
  template <class Task>
  Scalar relative_projected_gradient(const Evaluation<Task>& ev, const Config& q, const Bounds& bounds) const {
    const Config g = ev.jac.transpose() * ev.e;  // descent direction for q
    Scalar worst = 0;
    for (int j = 0; j < dof; ++j) {
      const bool blocked = (q[j] <= bounds.lower[j] && g[j] < 0) || (q[j] >= bounds.upper[j] && g[j] > 0);
      if (!blocked) worst = std::max(worst, std::abs(g[j] * step_weights_[j]));
    }
    const Scalar e_norm = ev.e.norm();
    return e_norm > 0 ? worst / e_norm : Scalar(0);
  }

  template <class Task>
  Result solve_once(const Task& task, const Config& seed, const Bounds& bounds) const {
    Result best;
    Config q = bounds.clamp(seed);
    Evaluation<Task> ev;
    evaluate(task, q, ev);
    // Rank, not row count, decides redundancy; a posture step the task rejects is retried without.
    const bool redundant = options_.posture_gain > 0;
    Scalar scale = options_.damping_scale;
    Scalar nu = 2;
    int idle = 0;
    int it = 0;
    best.status = IkStatus::max_iterations;
    constexpr int window = 10;
    std::array<Scalar, window> history{};  // the cost at the start of the last `window` iterations
    for (; it < options_.max_iterations; ++it) {
      history[it % window] = ev.cost;
      // Converged: the task within tolerance and no contact (the margin itself is a soft goal).
      if (task.converged(ev.residual_m, ev.orientation_rad) && ev.clearance_m >= 0) {
        best.status = IkStatus::converged;
        break;
      }
      if (relative_projected_gradient(ev, q, bounds) <= options_.gradient_tolerance) {
        best.status = IkStatus::unreachable;
        break;
      }
      const Scalar lambda = scale * ev.cost + options_.damping_floor;
      bool accepted = false;
      Evaluation<Task> trial;
      Config q_trial;
      // Posture only while the task error is coarse: the last iterations are pure Gauss-Newton, so the
      // null-space motion's second-order disturbance does not hold convergence back.
      const bool posture = redundant && ev.residual_m > options_.posture_residual_m;
      // Attempts: clamped step with posture, clamped without, truncated without; then more damping.
      for (int attempt = posture ? 0 : 1; attempt < 3 && !accepted; ++attempt) {
        q_trial = bounds.clamp(q + constrained_step(ev, q, bounds, lambda, attempt == 0,
                                                    attempt == 2 ? StepKind::truncate : StepKind::clamp));
        evaluate(task, q_trial, trial);
        accepted = trial.cost < ev.cost;
      }
      if (accepted) {
        const Scalar gain = (ev.cost - trial.cost) / ev.cost;
        idle = gain < Scalar(1e-12) ? idle + 1 : 0;
        q = q_trial;
        ev = trial;
        scale = std::max(scale / Scalar(3), Scalar(1e-6));
        nu = 2;
      } else {
        ++idle;
        scale *= nu;
        nu *= 2;
      }
      if (idle >= options_.stall_iterations || !std::isfinite(scale)) {
        best.status = IkStatus::stalled;
        ++it;
        break;
      }
    }
    // Out of iterations at a near-stationary point, or with the cost all but flat over the last
    // iterations: a local minimum within the bounds, so the target is out of reach from
    // here (LM converges only linearly to a singular optimum such as a stretched arm).
    if (best.status == IkStatus::max_iterations) {
      const bool flat = it >= window && history[it % window] - ev.cost <= options_.flat_cost_fraction * ev.cost;
      if (flat || relative_projected_gradient(ev, q, bounds) <= options_.stationary_tolerance)
        best.status = IkStatus::unreachable;
    }
    // Iterates only ever decrease the cost, so the last accepted q is the best one.
    best.q = q;
    best.residual_m = ev.residual_m;
    best.orientation_residual_rad = ev.orientation_rad;
    best.clearance_m = ev.clearance_m;
    best.iterations = it;
    return best;
  }

  template <class Task>
  Result solve_with_restarts(const Task& task, const Config& seed, const Bounds& bounds) const {
    return retarget::solve_with_restarts<Robot, Scalar>(
        [&](const Config& start) { return solve_once(task, start, bounds); }, seed, bounds, options_.restarts,
        options_.orientation_weight_m_per_rad);
  }

  Options options_;
  Collision collision_;
  Bounds bounds_;
  Config step_weights_;
};

/// The cold first step of a trajectory: fingertip targets solved from seed (a rest or home pose,
/// far from them) by the default DLS with max_restarts reproducible random restarts if seed does
/// not converge. A collision-aware solver then refines it, warm-started from here.
template <RobotModel Robot>
[[nodiscard]] Configuration<Robot> cold_start(const TipPositions<Robot>& targets, const Configuration<Robot>& seed, int max_restarts = 50) {
  DampedLeastSquaresOptions<Robot> options;
  options.restarts.max_restarts = max_restarts;
  return DampedLeastSquaresIk<Robot>(options).solve(targets, seed).q;
}

}  // namespace hudor::retarget
