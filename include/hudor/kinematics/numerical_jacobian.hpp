#pragma once
// Central-difference Jacobians of any RobotModel: the independent check of the analytic ones, and a
// fallback for quantities the generated code does not differentiate.

#include <hudor/kinematics/robot_model.hpp>

namespace hudor {

/// d tip_positions / dq by central differences, (3 num_tips) x dof, tip i in rows 3i..3i+2.
/// step: the joint perturbation (rad or m); the error is O(step^2) plus rounding O(eps / step).
template <RobotModel Robot, class Derived>
TipJacobian<Robot> numerical_tip_jacobian(const Eigen::MatrixBase<Derived>& q, double step = 1e-6) {
  eigen_assert(q.size() == Robot::dof);
  Configuration<Robot> x = q.template cast<double>();
  TipJacobian<Robot> jacobian;
  for (int j = 0; j < Robot::dof; ++j) {
    const double saved = x[j];
    x[j] = saved + step;
    const TipPositions<Robot> plus = Robot::tip_positions(x);
    x[j] = saved - step;
    const TipPositions<Robot> minus = Robot::tip_positions(x);
    x[j] = saved;
    const TipPositions<Robot> d = (plus - minus) / (2.0 * step);
    jacobian.col(j) = Eigen::Map<const Eigen::Matrix<double, 3 * Robot::num_tips, 1>>(d.data());
  }
  return jacobian;
}

/// 6 x dof frame Jacobian of one tip by central differences: rows 0-2 d position / dq, rows 3-5 the
/// angular velocity vee(dR/dq R^T), both in the root frame.
template <RobotModel Robot, class Derived>
FrameJacobian<Robot> numerical_frame_jacobian(const Eigen::MatrixBase<Derived>& q, int tip, double step = 1e-6) {
  eigen_assert(q.size() == Robot::dof && tip >= 0 && tip < Robot::num_tips);
  Configuration<Robot> x = q.template cast<double>();
  const Eigen::Matrix3d r = Robot::tip_pose(x, tip).linear();
  FrameJacobian<Robot> jacobian;
  for (int j = 0; j < Robot::dof; ++j) {
    const double saved = x[j];
    x[j] = saved + step;
    const Eigen::Isometry3d plus = Robot::tip_pose(x, tip);
    x[j] = saved - step;
    const Eigen::Isometry3d minus = Robot::tip_pose(x, tip);
    x[j] = saved;
    jacobian.col(j).template head<3>() = (plus.translation() - minus.translation()) / (2.0 * step);
    const Eigen::Matrix3d w = (plus.linear() - minus.linear()) / (2.0 * step) * r.transpose();
    jacobian.col(j).template tail<3>() = 0.5 * Eigen::Vector3d(w(2, 1) - w(1, 2), w(0, 2) - w(2, 0), w(1, 0) - w(0, 1));
  }
  return jacobian;
}

}  // namespace hudor
