// A model generated at build time by hudor_generate_robot() from tests/codegen/test_robot.urdf
// (prismatic, continuous, fixed and mimic joints, unaligned axes, five tips), checked against KDL,
// central differences and hand computations of the mimic and prismatic parts.
#include <cmath>
#include <random>

#include <catch2/catch.hpp>

#include <hudor/kinematics/configuration.hpp>
#include <hudor/kinematics/numerical_jacobian.hpp>
#include <hudor_test/codegen_test_robot.hpp>

#include "kdl_reference.hpp"

using Robot = hudor::test::CodegenTestRobot;

namespace {

std::vector<hudor::Configuration<Robot>> random_configurations(int n, unsigned seed) {
  hudor::SplitMix64 rng(seed);
  std::vector<hudor::Configuration<Robot>> qs;
  for (int i = 0; i < n; ++i) qs.push_back(hudor::random_configuration<Robot>(rng));
  return qs;
}

Eigen::Matrix3d rpy(double r, double p, double y) {
  return (Eigen::AngleAxisd(y, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(p, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(r, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

}  // namespace

TEST_CASE("q holds the independent joints in URDF element order, mimic joints excluded") {
  STATIC_REQUIRE(Robot::dof == 5);
  STATIC_REQUIRE(Robot::num_tips == 5);
  STATIC_REQUIRE(Robot::num_mimic_joints == 3);
  const std::array<std::string_view, 5> names{"elbow", "slide", "spin", "finger_a", "hand_joint_1"};
  CHECK(Robot::joint_names == names);
  CHECK(Robot::joint_types[0] == hudor::JointType::revolute);
  CHECK(Robot::joint_types[1] == hudor::JointType::prismatic);
  CHECK(Robot::joint_types[2] == hudor::JointType::continuous);
  CHECK(std::isinf(Robot::lower_limits[2]));
  CHECK(std::isinf(Robot::upper_limits[2]));
  CHECK(Robot::lower_limits[1] == -0.1);
  CHECK(Robot::upper_limits[1] == 0.3);
  CHECK(Robot::velocity_limits[2] == 3.0);
  CHECK(Robot::effort_limits[1] == 100.0);
  // Tree order upstream: elbow sits below spin, which sits below slide.
  CHECK(Robot::joint_parents[0] == 2);
  CHECK(Robot::joint_parents[1] == -1);
  CHECK(Robot::joint_parents[2] == 1);
  CHECK(Robot::joint_parents[3] == 0);
  CHECK(Robot::joint_parents[4] == -1);
}

TEST_CASE("mimic joints are listed with their leader's q index, multiplier and offset") {
  const std::array<std::string_view, 3> names{"finger_b", "wrist_slide", "hand_joint_2"};
  CHECK(Robot::mimic_joint_names == names);
  CHECK(Robot::mimic_leaders == std::array<int, 3>{3, 1, 4});
  CHECK(Robot::mimic_multipliers == std::array<double, 3>{-1.5, 2.0, 2.0});
  CHECK(Robot::mimic_offsets == std::array<double, 3>{0.2, 0.01, 0.5});
}

TEST_CASE("collision shapes are taken from the URDF's collision elements") {
  REQUIRE(Robot::collision_shapes.size() == 3);
  const hudor::CollisionShape& box = Robot::collision_shapes[0];
  CHECK(box.type == hudor::ShapeType::box);
  CHECK(Robot::link_names[box.link] == "base");
  CHECK(box.size == std::array<double, 3>{0.2, 0.3, 0.05});
  CHECK(box.xyz == std::array<double, 3>{0.0, 0.0, -0.025});
  const Eigen::Matrix3d r = rpy(0, 0, 0.5);
  for (int i = 0; i < 9; ++i) CHECK(box.rotation[i] == Approx(r(i / 3, i % 3)).margin(1e-15));
  CHECK(Robot::collision_shapes[1].type == hudor::ShapeType::cylinder);
  CHECK(Robot::link_names[Robot::collision_shapes[1].link] == "link_a");
  CHECK(Robot::collision_shapes[1].size == std::array<double, 3>{0.01, 0.05, 0.0});
  CHECK(Robot::collision_shapes[2].type == hudor::ShapeType::sphere);
  CHECK(Robot::collision_shapes[2].size[0] == 0.008);
}

TEST_CASE("tip poses and frame Jacobians match KDL with mimic joints driven by their leaders") {
  hudor::test::KdlReference<Robot> kdl(HUDOR_TEST_ROBOT_URDF);
  double worst_pose = 0.0, worst_jacobian = 0.0;
  for (const auto& q : random_configurations(1000, 1)) {
    for (int t = 0; t < Robot::num_tips; ++t) {
      worst_pose = std::max(worst_pose, (Robot::tip_pose(q, t).matrix() - kdl.tip_pose(q, t).matrix()).cwiseAbs().maxCoeff());
      worst_jacobian = std::max(worst_jacobian, (Robot::tip_frame_jacobian(q, t) - kdl.tip_frame_jacobian(q, t)).cwiseAbs().maxCoeff());
    }
  }
  INFO("pose " << worst_pose << ", Jacobian " << worst_jacobian);
  CHECK(worst_pose < 1e-10);
  CHECK(worst_jacobian < 1e-10);
}

TEST_CASE("the fused tip pose and J_pose_q match KDL and central differences with mimic and prismatic joints") {
  hudor::test::KdlReference<Robot> kdl(HUDOR_TEST_ROBOT_URDF);
  double worst_kdl = 0.0, worst_fd = 0.0;
  Eigen::Isometry3d pose;
  hudor::FrameJacobian<Robot> J_pose_q;
  for (const auto& q : random_configurations(500, 6)) {
    for (int t = 0; t < Robot::num_tips; ++t) {
      Robot::tip_pose(q, t, pose, J_pose_q);
      worst_kdl = std::max(worst_kdl, (pose.matrix() - kdl.tip_pose(q, t).matrix()).cwiseAbs().maxCoeff());
      worst_kdl = std::max(worst_kdl, (J_pose_q - kdl.tip_frame_jacobian(q, t)).cwiseAbs().maxCoeff());
      worst_fd = std::max(worst_fd, (J_pose_q - hudor::numerical_frame_jacobian<Robot>(q, t)).cwiseAbs().maxCoeff());
    }
  }
  INFO("KDL " << worst_kdl << ", finite differences " << worst_fd);
  CHECK(worst_kdl < 1e-10);
  CHECK(worst_fd < 1e-8);
}

TEST_CASE("tip positions, stacked Jacobian and all link poses match KDL at 1000 random configurations") {
  hudor::test::KdlReference<Robot> kdl(HUDOR_TEST_ROBOT_URDF);
  double worst = 0.0;
  std::array<Eigen::Isometry3d, Robot::num_links> poses;
  for (const auto& q : random_configurations(1000, 2)) {
    hudor::TipPositions<Robot> p;
    hudor::TipJacobian<Robot> j;
    Robot::tip_positions_and_jacobian(q, p, j);
    for (int t = 0; t < Robot::num_tips; ++t) {
      const hudor::FrameJacobian<Robot> reference = kdl.tip_frame_jacobian(q, t);
      worst = std::max(worst, (p.col(t) - kdl.tip_pose(q, t).translation()).cwiseAbs().maxCoeff());
      worst = std::max(worst, (j.middleRows<3>(3 * t) - reference.topRows<3>()).cwiseAbs().maxCoeff());
    }
    Robot::link_poses(q, poses);
    for (int l = 0; l < Robot::num_links; ++l)
      worst = std::max(worst, (poses[l].matrix() - kdl.link_pose(q, std::string(Robot::link_names[l])).matrix()).cwiseAbs().maxCoeff());
  }
  INFO("largest difference " << worst);
  CHECK(worst < 1e-10);
}

TEST_CASE("Jacobians with mimic and prismatic joints match central finite differences") {
  double worst = 0.0;
  for (const auto& q : random_configurations(200, 3)) {
    worst = std::max(worst, (Robot::tip_jacobian(q) - hudor::numerical_tip_jacobian<Robot>(q)).cwiseAbs().maxCoeff());
    for (int t = 0; t < Robot::num_tips; ++t)
      worst = std::max(worst, (Robot::tip_frame_jacobian(q, t) - hudor::numerical_frame_jacobian<Robot>(q, t)).cwiseAbs().maxCoeff());
  }
  INFO("largest difference " << worst);
  CHECK(worst < 1e-8);
}

TEST_CASE("the planar mimic branch matches the hand computation") {
  // hand_joint_2 = 2 q4 + 0.5, links of length 1: tip = (cos a + cos b, sin a + sin b, 0),
  // a = q4, b = q4 + 2 q4 + 0.5; d tip / d q4 = (-sin a - 3 sin b, cos a + 3 cos b, 0).
  for (const auto& q : random_configurations(100, 4)) {
    const double a = q[4], b = 3.0 * q[4] + 0.5;
    const Eigen::Vector3d tip(std::cos(a) + std::cos(b), std::sin(a) + std::sin(b), 0.0);
    const Eigen::Vector3d d(-std::sin(a) - 3.0 * std::sin(b), std::cos(a) + 3.0 * std::cos(b), 0.0);
    CHECK((Robot::tip_positions(q).col(4) - tip).norm() < 1e-14);
    const hudor::FrameJacobian<Robot> j = Robot::tip_frame_jacobian(q, 4);
    CHECK((j.col(4).head<3>() - d).norm() < 1e-14);
    CHECK((j.col(4).tail<3>() - Eigen::Vector3d(0, 0, 3)).norm() < 1e-15);  // 1 + multiplier 2
    for (int c = 0; c < 4; ++c) CHECK(j.col(c).norm() == 0.0);
  }
}

TEST_CASE("a prismatic joint moves its tips along the normalised axis, mimic included") {
  // slide's axis (1, 2, 2) / 3 in the plate frame, plate rotated by the mount rpy (0.1, -0.2, 0.3).
  const Eigen::Vector3d axis = rpy(0.1, -0.2, 0.3) * Eigen::Vector3d(1, 2, 2) / 3.0;
  for (const auto& q : random_configurations(100, 5)) {
    const hudor::TipJacobian<Robot> j = Robot::tip_jacobian(q);
    CHECK((j.block<3, 1>(9, 1) - axis).norm() < 1e-15);  // tip "rotor": only slide translates it
    // tip_c also rides wrist_slide = 2 slide + 0.01 along -y of the rotor frame.
    const Eigen::Isometry3d rotor = Robot::tip_pose(q, 3);
    const Eigen::Vector3d expected = axis + 2.0 * (rotor.linear() * Eigen::Vector3d(0, -1, 0));
    CHECK((j.block<3, 1>(6, 1) - expected).norm() < 1e-14);
  }
}

TEST_CASE("joint value offsets of mimic joints shift the pose as the URDF says") {
  // finger_b = -1.5 finger_a + 0.2 about -z after a roll of pi: at finger_a = 0 it sits at +0.2 rad.
  hudor::Configuration<Robot> q = hudor::Configuration<Robot>::Zero();
  const Eigen::Isometry3d upper_to_tip_b = Robot::tip_pose(q, 0).inverse() * Robot::tip_pose(q, 1);
  // tip_a = upper * T(0, 0.03, 0.2) * T(0, 0, 0.05); tip_b = upper * T(0, -0.03, 0.2) Rx(pi) Rz(-0.2) T(0.04, 0.01, 0.03)
  const Eigen::Isometry3d upper_to_tip_a(Eigen::Translation3d(0, 0.03, 0.25));
  const Eigen::Isometry3d expected = upper_to_tip_a.inverse() * Eigen::Translation3d(0, -0.03, 0.2) *
                                     Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()) *
                                     Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitZ()) * Eigen::Translation3d(0.04, 0.01, 0.03);
  CHECK((upper_to_tip_b.matrix() - expected.matrix()).cwiseAbs().maxCoeff() < 1e-14);
}
