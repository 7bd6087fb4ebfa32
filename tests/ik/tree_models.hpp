#pragma once
// Small hand-written RobotModels for the IK tests: a tree of revolute joints with fixed origins,
// FK by products of transforms and the geometric Jacobian by cross products. Independent of
// hudor-codegen, so the solvers are checked against kinematics they do not share.

#include <array>
#include <cmath>
#include <limits>
#include <string_view>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "hudor/kinematics/robot_model.hpp"

namespace hudor::test {

struct TreeJoint {
  int parent;                    // upstream joint, -1: the root
  std::array<double, 3> xyz;     // origin in the parent joint's frame (m)
  std::array<double, 3> rpy;     // fixed-axis roll, pitch, yaw (rad)
  std::array<double, 3> axis;    // unit rotation axis in the joint frame
  double lower, upper;           // rad; +-infinity: continuous
  double offset = 0;             // rad added to q about the axis (DH theta offsets)
};

struct TreeTip {
  int joint;
  std::array<double, 3> xyz;
  std::array<double, 3> rpy;
};

inline Eigen::Isometry3d origin_transform(const std::array<double, 3>& xyz, const std::array<double, 3>& rpy) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(xyz[0], xyz[1], xyz[2]);
  t.linear() = (Eigen::AngleAxisd(rpy[2], Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy[1], Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(rpy[0], Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  return t;
}

// Spec provides: static constexpr std::array<TreeJoint, N> joints; std::array<TreeTip, T> tips.
// Joints must be listed parents first.
template <class Spec>
struct TreeModel {
  static constexpr int dof = static_cast<int>(Spec::joints.size());
  static constexpr int num_tips = static_cast<int>(Spec::tips.size());
  // Links: the root, one per joint (its child), one per tip.
  static constexpr int num_links = 1 + dof + num_tips;

  template <class T, int N>
  static constexpr std::array<T, N> filled(T v) {
    std::array<T, N> a{};
    a.fill(v);
    return a;
  }
  static constexpr std::array<std::string_view, dof> joint_names = filled<std::string_view, dof>("joint");
  static constexpr std::array<std::string_view, num_tips> tip_names = filled<std::string_view, num_tips>("tip");
  static constexpr std::array<std::string_view, num_links> link_names = filled<std::string_view, num_links>("link");
  static constexpr std::array<JointType, dof> joint_types = [] {
    std::array<JointType, dof> a{};
    for (int j = 0; j < dof; ++j)
      a[j] = Spec::joints[j].lower == -std::numeric_limits<double>::infinity() ? JointType::continuous
                                                                              : JointType::revolute;
    return a;
  }();
  static constexpr std::array<double, dof> lower_limits = [] {
    std::array<double, dof> a{};
    for (int j = 0; j < dof; ++j) a[j] = Spec::joints[j].lower;
    return a;
  }();
  static constexpr std::array<double, dof> upper_limits = [] {
    std::array<double, dof> a{};
    for (int j = 0; j < dof; ++j) a[j] = Spec::joints[j].upper;
    return a;
  }();
  static constexpr std::array<double, dof> velocity_limits = filled<double, dof>(1.0);
  static constexpr std::array<double, dof> effort_limits = filled<double, dof>(10.0);
  static constexpr std::array<int, dof> joint_parents = [] {
    std::array<int, dof> a{};
    for (int j = 0; j < dof; ++j) a[j] = Spec::joints[j].parent;
    return a;
  }();
  static constexpr std::array<int, num_links> link_parents = [] {
    std::array<int, num_links> a{};
    a[0] = -1;
    for (int j = 0; j < dof; ++j) a[1 + j] = 1 + Spec::joints[j].parent;
    for (int t = 0; t < num_tips; ++t) a[1 + dof + t] = 1 + Spec::tips[t].joint;
    return a;
  }();
  static constexpr std::array<int, num_tips> tip_links = [] {
    std::array<int, num_tips> a{};
    for (int t = 0; t < num_tips; ++t) a[t] = 1 + dof + t;
    return a;
  }();

  using Iso = Eigen::Isometry3d;

  static void joint_frames(const Eigen::Matrix<double, dof, 1>& q, std::array<Iso, dof>& frames) {
    for (int j = 0; j < dof; ++j) {
      const TreeJoint& jd = Spec::joints[j];
      const Iso parent = jd.parent < 0 ? Iso::Identity() : frames[jd.parent];
      const Eigen::Vector3d axis(jd.axis[0], jd.axis[1], jd.axis[2]);
      frames[j] = parent * origin_transform(jd.xyz, jd.rpy) * Eigen::AngleAxisd(q[j] + jd.offset, axis);
    }
  }

  static bool is_ancestor(int joint, int of_joint) {
    for (int j = of_joint; j >= 0; j = Spec::joints[j].parent)
      if (j == joint) return true;
    return false;
  }

  static Iso tip_pose(const Eigen::Matrix<double, dof, 1>& q, int tip) {
    std::array<Iso, dof> frames;
    joint_frames(q, frames);
    return frames[Spec::tips[tip].joint] * origin_transform(Spec::tips[tip].xyz, Spec::tips[tip].rpy);
  }

  static Eigen::Matrix<double, 6, dof> tip_frame_jacobian(const Eigen::Matrix<double, dof, 1>& q, int tip) {
    std::array<Iso, dof> frames;
    joint_frames(q, frames);
    const Iso pose = frames[Spec::tips[tip].joint] * origin_transform(Spec::tips[tip].xyz, Spec::tips[tip].rpy);
    Eigen::Matrix<double, 6, dof> jac = Eigen::Matrix<double, 6, dof>::Zero();
    for (int j = 0; j < dof; ++j) {
      if (!is_ancestor(j, Spec::tips[tip].joint)) continue;
      const TreeJoint& jd = Spec::joints[j];
      const Eigen::Vector3d w = frames[j].linear() * Eigen::Vector3d(jd.axis[0], jd.axis[1], jd.axis[2]);
      jac.template block<3, 1>(0, j) = w.cross(pose.translation() - frames[j].translation());
      jac.template block<3, 1>(3, j) = w;
    }
    return jac;
  }

  static Eigen::Matrix<double, 3, num_tips> tip_positions(const Eigen::Matrix<double, dof, 1>& q) {
    Eigen::Matrix<double, 3, num_tips> p;
    for (int t = 0; t < num_tips; ++t) p.col(t) = tip_pose(q, t).translation();
    return p;
  }

  static Eigen::Matrix<double, 3 * num_tips, dof> tip_jacobian(const Eigen::Matrix<double, dof, 1>& q) {
    Eigen::Matrix<double, 3 * num_tips, dof> jac;
    for (int t = 0; t < num_tips; ++t) jac.template middleRows<3>(3 * t) = tip_frame_jacobian(q, t).template topRows<3>();
    return jac;
  }

  static void tip_positions_and_jacobian(const Eigen::Matrix<double, dof, 1>& q, Eigen::Matrix<double, 3, num_tips>& p,
                                         Eigen::Matrix<double, 3 * num_tips, dof>& jac) {
    p = tip_positions(q);
    jac = tip_jacobian(q);
  }

  static void link_poses(const Eigen::Matrix<double, dof, 1>& q, std::array<Iso, num_links>& poses) {
    std::array<Iso, dof> frames;
    joint_frames(q, frames);
    poses[0] = Iso::Identity();
    for (int j = 0; j < dof; ++j) poses[1 + j] = frames[j];
    for (int t = 0; t < num_tips; ++t) poses[1 + dof + t] = tip_pose(q, t);
  }
};

constexpr double k_inf = std::numeric_limits<double>::infinity();
constexpr double k_pi = 3.14159265358979323846;

// A planar arm (2 joints) carrying two 2-joint fingers: 6 DOF, 2 tips, all axes along z.
struct PlanarHandSpec {
  static constexpr std::array<TreeJoint, 6> joints{{
      {-1, {0, 0, 0}, {0, 0, 0}, {0, 0, 1}, -2.5, 2.5},
      {0, {0.4, 0, 0}, {0, 0, 0}, {0, 0, 1}, -2.5, 2.5},
      {1, {0.3, 0.03, 0}, {0, 0, 0}, {0, 0, 1}, -1.2, 1.2},
      {2, {0.05, 0, 0}, {0, 0, 0}, {0, 0, 1}, -0.2, 1.6},
      {1, {0.3, -0.03, 0}, {0, 0, 0}, {0, 0, 1}, -1.2, 1.2},
      {4, {0.05, 0, 0}, {0, 0, 0}, {0, 0, 1}, -1.6, 0.2},
  }};
  static constexpr std::array<TreeTip, 2> tips{{{3, {0.04, 0, 0}, {0, 0, 0}}, {5, {0.04, 0, 0}, {0, 0, 0}}}};
};
using PlanarHand = TreeModel<PlanarHandSpec>;

// The JACO2 6-DOF arm from Kinova's classic DH table (robot_facts section 1a); the tip is DH
// frame 6, which is the URDF's j2n6s300_end_effector to 0.1 mm. The chain of links
// A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i) becomes joints about z whose origin is the previous
// link's fixed part, (a, 0, d) with roll alpha, and whose offset is theta_i's constant.
struct DhJacoSpec {
  static constexpr double d1 = 0.2755, d2 = 0.41, e2 = 0.0098, d4b = 0.2500816549, d5b = 0.0855633099,
                          d6b = 0.2027816549;
  static constexpr std::array<TreeJoint, 6> joints{{
      {-1, {0, 0, 0}, {0, 0, 0}, {0, 0, -1}, -k_inf, k_inf, 0},
      {0, {0, 0, d1}, {k_pi / 2, 0, 0}, {0, 0, 1}, 0.8203047484373349, 5.462880558742252, -k_pi / 2},
      {1, {d2, 0, 0}, {k_pi, 0, 0}, {0, 0, 1}, 0.33161255787892263, 5.951572749300664, k_pi / 2},
      {2, {0, 0, -e2}, {k_pi / 2, 0, 0}, {0, 0, 1}, -k_inf, k_inf, 0},
      {3, {0, 0, -d4b}, {k_pi / 3, 0, 0}, {0, 0, 1}, -k_inf, k_inf, -k_pi},
      {4, {0, 0, -d5b}, {k_pi / 3, 0, 0}, {0, 0, 1}, -k_inf, k_inf, k_pi / 2},
  }};
  static constexpr std::array<TreeTip, 1> tips{{{5, {0, 0, -d6b}, {k_pi, 0, 0}}}};
};
using DhJaco = TreeModel<DhJacoSpec>;

}  // namespace hudor::test
