#pragma once
// Fingertip trajectory -> joint trajectory: each frame is solved warm-started from the previous
// frame's solution, and the step between frames is checked against the joint velocity limits.
// A step that would break them is flagged in the frame (velocity_ok = false, with the joint and
// the ratio), never silently clamped; on request the frame is re-solved inside the velocity box
// (then velocity_enforced says so and the residual shows what it cost).

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "hudor/retarget/error.hpp"
#include "hudor/retarget/ik_common.hpp"

namespace hudor::retarget {

/// Fingertip targets over time, in the robot's root frame (metres, seconds).
template <RobotModel Robot>
struct FingertipTrajectory {
  std::vector<double> time_s;                ///< strictly increasing
  std::vector<TipPositions<Robot>> targets;  ///< one 3 x num_tips matrix per frame
};

template <RobotModel Robot>
struct RetargetedFrame {
  double time_s = 0;
  Configuration<Robot> q = Configuration<Robot>::Zero();
  IkStatus ik_status = IkStatus::max_iterations;
  Eigen::Matrix<double, 1, Robot::num_tips> tip_residual_m;  ///< |FK(q) - target| per tip
  double residual_m = 0;                                     ///< the largest of them
  /// |q_k - q_{k-1}| <= velocity_limit_scale * v_max dt for every joint (the first frame: true).
  bool velocity_ok = true;
  double velocity_ratio = 0;  ///< max_j |q_k - q_{k-1}|_j / (scale v_max_j dt): > 1 breaks a limit
  int limiting_joint = -1;    ///< the joint of velocity_ratio (-1 on the first frame)
  bool velocity_enforced = false;  ///< q was re-solved within the velocity box
};

struct RetargetOptions {
  double velocity_limit_scale = 1.0;     ///< fraction of the model's velocity limits allowed
  bool enforce_velocity_limits = false;  ///< re-solve a flagged frame inside the velocity box
};

/// Throws RetargetError naming the field and the value unless the trajectory is non-empty,
/// its sizes agree, its times strictly increase and everything is finite.
template <RobotModel Robot>
void validate(const FingertipTrajectory<Robot>& trajectory) {
  const auto fail = [](const std::string& what) { throw RetargetError("fingertip trajectory: " + what); };
  if (trajectory.time_s.empty()) fail("no frames");
  if (trajectory.time_s.size() != trajectory.targets.size()) {
    std::ostringstream m;
    m << "time_s has " << trajectory.time_s.size() << " entries but targets has " << trajectory.targets.size();
    fail(m.str());
  }
  for (std::size_t k = 0; k < trajectory.time_s.size(); ++k) {
    std::ostringstream m;
    if (!std::isfinite(trajectory.time_s[k])) {
      m << "time_s[" << k << "] = " << trajectory.time_s[k] << " is not finite";
      fail(m.str());
    }
    if (k > 0 && !(trajectory.time_s[k] > trajectory.time_s[k - 1])) {
      m << "time_s[" << k << "] = " << trajectory.time_s[k] << " does not follow time_s[" << k - 1
        << "] = " << trajectory.time_s[k - 1];
      fail(m.str());
    }
    if (!trajectory.targets[k].allFinite()) {
      m << "targets[" << k << "] holds a non-finite coordinate";
      fail(m.str());
    }
  }
}

/// Retargets every frame with `solver` (anything with solve(targets, seed, bounds) -> IkResult,
/// e.g. DampedLeastSquaresIk or GradientDescentIk), starting from `initial`.
template <RobotModel Robot, class Solver>
std::vector<RetargetedFrame<Robot>> retarget_trajectory(const Solver& solver,
                                                        const FingertipTrajectory<Robot>& trajectory,
                                                        const Configuration<Robot>& initial,
                                                        const RetargetOptions& options = {}) {
  validate(trajectory);
  if (!(options.velocity_limit_scale > 0) || !std::isfinite(options.velocity_limit_scale)) {
    std::ostringstream m;
    m << "retarget options: velocity_limit_scale = " << options.velocity_limit_scale << " must be positive";
    throw RetargetError(m.str());
  }
  const JointBounds<Robot> limits = JointBounds<Robot>::from_model();
  std::vector<RetargetedFrame<Robot>> frames(trajectory.time_s.size());
  Configuration<Robot> previous = limits.clamp(initial);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    RetargetedFrame<Robot>& f = frames[k];
    f.time_s = trajectory.time_s[k];
    const TipPositions<Robot>& target = trajectory.targets[k];
    auto result = solver.solve(target, previous, limits);
    if (k > 0) {
      const double dt = trajectory.time_s[k] - trajectory.time_s[k - 1];
      Configuration<Robot> max_step;
      for (int j = 0; j < Robot::dof; ++j) max_step[j] = options.velocity_limit_scale * Robot::velocity_limits[j] * dt;
      const auto ratio = [&](const Configuration<Robot>& q) {
        int worst = 0;
        const double r = ((q - previous).cwiseAbs().cwiseQuotient(max_step)).maxCoeff(&worst);
        return std::pair<double, int>(r, worst);
      };
      const auto [r, worst] = ratio(result.q);
      f.velocity_ratio = r;
      f.limiting_joint = worst;
      f.velocity_ok = r <= 1.0;
      if (!f.velocity_ok && options.enforce_velocity_limits) {
        JointBounds<Robot> box;
        box.lower = limits.lower.cwiseMax(previous - max_step);
        box.upper = limits.upper.cwiseMin(previous + max_step);
        result = solver.solve(target, previous, box);
        f.velocity_enforced = true;
      }
    }
    f.q = result.q;
    f.ik_status = result.status;
    f.tip_residual_m = (Robot::tip_positions(f.q) - target).colwise().norm();
    f.residual_m = f.tip_residual_m.maxCoeff();
    previous = f.q;
  }
  return frames;
}

}  // namespace hudor::retarget
