#pragma once
// The RobotModel concept: what every generated robot header (include/hudor/robots/) provides and
// what the generic kinematics, IK and environment templates rely on.
//
// A model is a stateless type with static constexpr metadata and static, scalar-templated
// kinematics functions. q holds the independent joints only (fixed joints are folded into
// constants; a mimic joint follows its leader and is not part of q), in the order of
// `joint_names`. Positions are in metres, angles in radians, all expressed in the model's root
// link frame. Frame Jacobians are 6 x dof: rows 0-2 the linear velocity of the frame's origin,
// rows 3-5 the angular velocity, both in the root frame (KDL's convention).

#include <array>
#include <concepts>
#include <cstdint>
#include <string_view>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace hudor {

enum class JointType : std::uint8_t { revolute, continuous, prismatic };

template <class Robot>
concept RobotModel =
    requires {
      { Robot::dof } -> std::convertible_to<int>;
      { Robot::num_tips } -> std::convertible_to<int>;
      { Robot::num_links } -> std::convertible_to<int>;
      { Robot::joint_names[0] } -> std::convertible_to<std::string_view>;
      { Robot::tip_names[0] } -> std::convertible_to<std::string_view>;
      { Robot::link_names[0] } -> std::convertible_to<std::string_view>;
      { Robot::joint_types[0] } -> std::convertible_to<JointType>;
      // Position limits: +-infinity for continuous joints.
      { Robot::lower_limits[0] } -> std::convertible_to<double>;
      { Robot::upper_limits[0] } -> std::convertible_to<double>;
      { Robot::velocity_limits[0] } -> std::convertible_to<double>;  // rad/s or m/s
      { Robot::effort_limits[0] } -> std::convertible_to<double>;    // N m or N
      { Robot::joint_parents[0] } -> std::convertible_to<int>;       // upstream joint in q, -1: none
      { Robot::link_parents[0] } -> std::convertible_to<int>;        // parent link, -1: root
      { Robot::tip_links[0] } -> std::convertible_to<int>;           // link index of each tip
    } &&
    requires(const Eigen::Matrix<double, Robot::dof, 1>& q,
             Eigen::Matrix<double, 3, Robot::num_tips>& positions,
             Eigen::Matrix<double, 3 * Robot::num_tips, Robot::dof>& jacobian,
             std::array<Eigen::Transform<double, 3, Eigen::Isometry>, Robot::num_links>& link_poses) {
      { Robot::tip_positions(q) } -> std::convertible_to<Eigen::Matrix<double, 3, Robot::num_tips>>;
      { Robot::tip_jacobian(q) } -> std::convertible_to<Eigen::Matrix<double, 3 * Robot::num_tips, Robot::dof>>;
      Robot::tip_positions_and_jacobian(q, positions, jacobian);
      { Robot::tip_pose(q, 0) } -> std::convertible_to<Eigen::Transform<double, 3, Eigen::Isometry>>;
      { Robot::tip_frame_jacobian(q, 0) } -> std::convertible_to<Eigen::Matrix<double, 6, Robot::dof>>;
      Robot::link_poses(q, link_poses);
    };

template <RobotModel Robot, class Scalar = double>
using Configuration = Eigen::Matrix<Scalar, Robot::dof, 1>;
template <RobotModel Robot, class Scalar = double>
using TipPositions = Eigen::Matrix<Scalar, 3, Robot::num_tips>;
template <RobotModel Robot, class Scalar = double>
using TipJacobian = Eigen::Matrix<Scalar, 3 * Robot::num_tips, Robot::dof>;
template <RobotModel Robot, class Scalar = double>
using FrameJacobian = Eigen::Matrix<Scalar, 6, Robot::dof>;

}  // namespace hudor
