#pragma once
// A small hand-written robot with the static members of a generated model that hudor::collision
// uses: a base, a 1-link arm, a palm and three fingers (revolute about y, about an unaligned
// axis, and prismatic + revolute), fingertip spheres on fixed joints.
//
// link  name       parent  joint (q index)                    shape
//  0    base       -       -                                   box 0.2 x 0.2 x 0.1 at z 0.05
//  1    arm        base    0 revolute z at (0, 0, 0.1)         cylinder r 0.03, l 0.3 at z 0.15
//  2    palm       arm     1 revolute y at (0, 0, 0.3)         box 0.1 x 0.1 x 0.02 at z 0.01
//  3    finger_a   palm    2 revolute y at (0.03, 0, 0.02)     box 0.02 x 0.02 x 0.06 at z 0.03
//  4    tip_a      finger_a  fixed at (0, 0, 0.06)             sphere r 0.012
//  5    finger_b   palm    3 revolute (0.6, 0.8, 0) at (-0.03, 0, 0.02)  cylinder r 0.01, l 0.06 at z 0.03
//  6    tip_b      finger_b  fixed at (0, 0, 0.06)             sphere r 0.012
//  7    finger_c   palm    4 prismatic z at (0, 0.04, 0.02)    box 0.02 x 0.02 x 0.02 at z 0.01
//  8    distal_c   finger_c  5 revolute x at (0, 0, 0.02)      box 0.02 x 0.02 x 0.04 at z 0.02

#include <array>
#include <string_view>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "hudor/kinematics/collision_shape.hpp"
#include "hudor/kinematics/robot_model.hpp"

namespace hudor::test {

struct ToyHand {
  static constexpr int dof = 6;
  static constexpr int num_links = 9;
  static constexpr std::array<std::string_view, num_links> link_names{
      "base", "arm", "palm", "finger_a", "tip_a", "finger_b", "tip_b", "finger_c", "distal_c"};
  static constexpr std::array<int, num_links> link_parents{-1, 0, 1, 2, 3, 2, 5, 2, 7};
  static constexpr std::array<int, dof> joint_links{1, 2, 3, 5, 7, 8};
  static constexpr std::array<JointType, dof> joint_types{JointType::revolute, JointType::revolute,
                                                          JointType::revolute, JointType::revolute,
                                                          JointType::prismatic, JointType::revolute};
  static constexpr std::array<std::array<double, 3>, dof> joint_axes{
      {{0, 0, 1}, {0, 1, 0}, {0, 1, 0}, {0.6, 0.8, 0}, {0, 0, 1}, {1, 0, 0}}};

  static constexpr std::array<double, 9> I{1, 0, 0, 0, 1, 0, 0, 0, 1};
  static constexpr std::array<CollisionShape, 9> collision_shapes{{
      {ShapeType::box, 0, {0.2, 0.2, 0.1}, {0, 0, 0.05}, I},
      {ShapeType::cylinder, 1, {0.03, 0.3, 0}, {0, 0, 0.15}, I},
      {ShapeType::box, 2, {0.1, 0.1, 0.02}, {0, 0, 0.01}, I},
      {ShapeType::box, 3, {0.02, 0.02, 0.06}, {0, 0, 0.03}, I},
      {ShapeType::sphere, 4, {0.012, 0, 0}, {0, 0, 0}, I},
      {ShapeType::cylinder, 5, {0.01, 0.06, 0}, {0, 0, 0.03}, I},
      {ShapeType::sphere, 6, {0.012, 0, 0}, {0, 0, 0}, I},
      {ShapeType::box, 7, {0.02, 0.02, 0.02}, {0, 0, 0.01}, I},
      {ShapeType::box, 8, {0.02, 0.02, 0.04}, {0, 0, 0.02}, I},
  }};

  using Pose = Eigen::Transform<double, 3, Eigen::Isometry>;

  static Pose revolute(const Eigen::Vector3d& origin, const Eigen::Vector3d& axis, double angle) {
    Pose t = Pose::Identity();
    t.translation() = origin;
    t.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
    return t;
  }
  static Pose translation(const Eigen::Vector3d& p) {
    Pose t = Pose::Identity();
    t.translation() = p;
    return t;
  }

  static void link_poses(const Eigen::Matrix<double, dof, 1>& q, std::array<Pose, num_links>& poses) {
    poses[0] = Pose::Identity();
    poses[1] = poses[0] * revolute({0, 0, 0.1}, Eigen::Vector3d::UnitZ(), q(0));
    poses[2] = poses[1] * revolute({0, 0, 0.3}, Eigen::Vector3d::UnitY(), q(1));
    poses[3] = poses[2] * revolute({0.03, 0, 0.02}, Eigen::Vector3d::UnitY(), q(2));
    poses[4] = poses[3] * translation({0, 0, 0.06});
    poses[5] = poses[2] * revolute({-0.03, 0, 0.02}, Eigen::Vector3d(0.6, 0.8, 0), q(3));
    poses[6] = poses[5] * translation({0, 0, 0.06});
    poses[7] = poses[2] * translation({0, 0.04, 0.02 + q(4)});
    poses[8] = poses[7] * revolute({0, 0, 0.02}, Eigen::Vector3d::UnitX(), q(5));
  }
};

// The same robot without joint metadata: hudor::collision must find the bodies and the link
// Jacobians from link_poses alone.
struct ToyHandPosesOnly {
  static constexpr int dof = ToyHand::dof;
  static constexpr int num_links = ToyHand::num_links;
  static constexpr auto link_names = ToyHand::link_names;
  static constexpr auto link_parents = ToyHand::link_parents;
  static constexpr auto collision_shapes = ToyHand::collision_shapes;
  static void link_poses(const Eigen::Matrix<double, dof, 1>& q, std::array<ToyHand::Pose, num_links>& poses) {
    ToyHand::link_poses(q, poses);
  }
};

}  // namespace hudor::test

namespace hudor::test {

// The same robot with joint_links and joint_types but no joint_axes (as hudor-codegen emits):
// the axes are identified from link_poses.
struct ToyHandNoAxes : ToyHandPosesOnly {
  static constexpr auto joint_links = ToyHand::joint_links;
  static constexpr auto joint_types = ToyHand::joint_types;
};

}  // namespace hudor::test
