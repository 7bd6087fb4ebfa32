#pragma once
// Fingertip errors of any RobotModel against target positions: what fingertip IK and retargeting
// minimise.

#include <hudor/kinematics/robot_model.hpp>

namespace hudor {

/// target - tip position for every tip (m, root frame), 3 x num_tips.
template <RobotModel Robot, class DerivedQ, class DerivedT>
TipPositions<Robot, typename DerivedQ::Scalar> fingertip_errors(const Eigen::MatrixBase<DerivedQ>& q,
                                                               const Eigen::MatrixBase<DerivedT>& targets) {
  static_assert(DerivedT::RowsAtCompileTime == 3 || DerivedT::RowsAtCompileTime == Eigen::Dynamic);
  eigen_assert(targets.rows() == 3 && targets.cols() == Robot::num_tips);
  using S = typename DerivedQ::Scalar;
  return targets.template cast<S>() - Robot::tip_positions(q);
}

/// Euclidean distance of every tip from its target (m).
template <RobotModel Robot, class DerivedQ, class DerivedT>
Eigen::Matrix<typename DerivedQ::Scalar, Robot::num_tips, 1> fingertip_distances(const Eigen::MatrixBase<DerivedQ>& q,
                                                                                 const Eigen::MatrixBase<DerivedT>& targets) {
  return fingertip_errors<Robot>(q, targets).colwise().norm().transpose();
}

/// Half the sum of squared fingertip errors (m^2), the least-squares objective of fingertip IK.
template <RobotModel Robot, class DerivedQ, class DerivedT>
typename DerivedQ::Scalar fingertip_cost(const Eigen::MatrixBase<DerivedQ>& q, const Eigen::MatrixBase<DerivedT>& targets) {
  using S = typename DerivedQ::Scalar;
  return S(0.5) * fingertip_errors<Robot>(q, targets).squaredNorm();
}

}  // namespace hudor
