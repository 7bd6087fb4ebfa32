// The kinematics tests of one generated robot, included by a .cpp that defines
//   using Robot = ...;  HUDOR_ROBOT_NAME "..."  HUDOR_ROBOT_URDF "robots/....urdf"
// References: orocos-kdl on the same URDF (1e-10), central differences, AutoDiff, and the double
// model for float.

#include <random>
#include <vector>

#include <catch2/catch.hpp>
#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>

#include <hudor/kinematics/configuration.hpp>
#include <hudor/kinematics/numerical_jacobian.hpp>

#include "hudor_test_support.hpp"
#include "kdl_reference.hpp"

namespace {

constexpr int k_configurations = 1000;
constexpr double k_kdl_tolerance = 1e-10;  // m, rad, m/rad

std::vector<hudor::Configuration<Robot>> random_configurations(int n, unsigned seed) {
  hudor::SplitMix64 rng(seed);
  std::vector<hudor::Configuration<Robot>> qs;
  for (int i = 0; i < n; ++i) qs.push_back(hudor::random_configuration<Robot>(rng));
  return qs;
}

hudor::test::KdlReference<Robot> kdl() {
  return hudor::test::KdlReference<Robot>((hudor::test::source_dir() / HUDOR_ROBOT_URDF).string());
}

}  // namespace

TEST_CASE(HUDOR_ROBOT_NAME ": tip positions match KDL ChainFkSolverPos at 1000 random configurations") {
  auto reference = kdl();
  double worst = 0.0;
  for (const auto& q : random_configurations(k_configurations, 1)) {
    const hudor::TipPositions<Robot> p = Robot::tip_positions(q);
    for (int t = 0; t < Robot::num_tips; ++t)
      worst = std::max(worst, (p.col(t) - reference.tip_pose(q, t).translation()).cwiseAbs().maxCoeff());
  }
  INFO("largest difference " << worst << " m");
  CHECK(worst < k_kdl_tolerance);
}

TEST_CASE(HUDOR_ROBOT_NAME ": tip poses match KDL ChainFkSolverPos at 1000 random configurations") {
  auto reference = kdl();
  double worst = 0.0;
  for (const auto& q : random_configurations(k_configurations, 2)) {
    for (int t = 0; t < Robot::num_tips; ++t) {
      const Eigen::Isometry3d ours = Robot::tip_pose(q, t);
      const Eigen::Isometry3d theirs = reference.tip_pose(q, t);
      worst = std::max(worst, (ours.matrix() - theirs.matrix()).cwiseAbs().maxCoeff());
    }
  }
  INFO("largest difference " << worst);
  CHECK(worst < k_kdl_tolerance);
}

TEST_CASE(HUDOR_ROBOT_NAME ": stacked tip Jacobian matches KDL ChainJntToJacSolver at 1000 random configurations") {
  auto reference = kdl();
  double worst = 0.0;
  for (const auto& q : random_configurations(k_configurations, 3)) {
    const hudor::TipJacobian<Robot> j = Robot::tip_jacobian(q);
    for (int t = 0; t < Robot::num_tips; ++t)
      worst = std::max(worst, (j.template middleRows<3>(3 * t) - reference.tip_frame_jacobian(q, t).template topRows<3>())
                                  .cwiseAbs()
                                  .maxCoeff());
  }
  INFO("largest difference " << worst);
  CHECK(worst < k_kdl_tolerance);
}

TEST_CASE(HUDOR_ROBOT_NAME ": 6 x dof tip frame Jacobians match KDL ChainJntToJacSolver at 1000 random configurations") {
  auto reference = kdl();
  double worst = 0.0;
  for (const auto& q : random_configurations(k_configurations, 4))
    for (int t = 0; t < Robot::num_tips; ++t)
      worst = std::max(worst, (Robot::tip_frame_jacobian(q, t) - reference.tip_frame_jacobian(q, t)).cwiseAbs().maxCoeff());
  INFO("largest difference " << worst);
  CHECK(worst < k_kdl_tolerance);
}

TEST_CASE(HUDOR_ROBOT_NAME ": the fused tip pose and J_pose_q match KDL's pose and frame Jacobian at 1000 random configurations") {
  auto reference = kdl();
  double worst_pose = 0.0, worst_jacobian = 0.0;
  Eigen::Isometry3d pose;
  hudor::FrameJacobian<Robot> J_pose_q;
  for (const auto& q : random_configurations(k_configurations, 14))
    for (int t = 0; t < Robot::num_tips; ++t) {
      Robot::tip_pose(q, t, pose, J_pose_q);
      worst_pose = std::max(worst_pose, (pose.matrix() - reference.tip_pose(q, t).matrix()).cwiseAbs().maxCoeff());
      worst_jacobian = std::max(worst_jacobian, (J_pose_q - reference.tip_frame_jacobian(q, t)).cwiseAbs().maxCoeff());
    }
  INFO("largest difference: pose " << worst_pose << ", Jacobian " << worst_jacobian);
  CHECK(worst_pose < k_kdl_tolerance);
  CHECK(worst_jacobian < k_kdl_tolerance);
}

TEST_CASE(HUDOR_ROBOT_NAME ": poses of all links match KDL TreeFkSolverPos at 1000 random configurations") {
  auto reference = kdl();
  double worst = 0.0;
  std::array<Eigen::Isometry3d, Robot::num_links> poses;
  for (const auto& q : random_configurations(k_configurations, 5)) {
    Robot::link_poses(q, poses);
    for (int l = 0; l < Robot::num_links; ++l)
      worst = std::max(worst, (poses[l].matrix() - reference.link_pose(q, std::string(Robot::link_names[l])).matrix())
                                  .cwiseAbs()
                                  .maxCoeff());
  }
  INFO("largest difference " << worst);
  CHECK(worst < k_kdl_tolerance);
}

TEST_CASE(HUDOR_ROBOT_NAME ": stacked tip Jacobian matches central finite differences") {
  double worst = 0.0;
  for (const auto& q : random_configurations(100, 6))
    worst = std::max(worst, (Robot::tip_jacobian(q) - hudor::numerical_tip_jacobian<Robot>(q, 1e-6)).cwiseAbs().maxCoeff());
  INFO("largest difference " << worst);
  CHECK(worst < 1e-8);  // O(h^2) truncation + O(eps/h) rounding at h = 1e-6
}

TEST_CASE(HUDOR_ROBOT_NAME ": tip frame Jacobians match central finite differences") {
  double worst = 0.0;
  for (const auto& q : random_configurations(100, 7))
    for (int t = 0; t < Robot::num_tips; ++t)
      worst = std::max(worst, (Robot::tip_frame_jacobian(q, t) - hudor::numerical_frame_jacobian<Robot>(q, t, 1e-6))
                                  .cwiseAbs()
                                  .maxCoeff());
  INFO("largest difference " << worst);
  CHECK(worst < 1e-8);
}

TEST_CASE(HUDOR_ROBOT_NAME ": J_pose_q of the fused tip pose matches central finite differences") {
  double worst = 0.0;
  Eigen::Isometry3d pose;
  hudor::FrameJacobian<Robot> J_pose_q;
  for (const auto& q : random_configurations(100, 15))
    for (int t = 0; t < Robot::num_tips; ++t) {
      Robot::tip_pose(q, t, pose, J_pose_q);
      worst = std::max(worst, (J_pose_q - hudor::numerical_frame_jacobian<Robot>(q, t, 1e-6)).cwiseAbs().maxCoeff());
    }
  INFO("largest difference " << worst);
  CHECK(worst < 1e-8);
}

TEST_CASE(HUDOR_ROBOT_NAME ": the fused tip pose gives exactly the separate tip_pose and tip_frame_jacobian") {
  Eigen::Isometry3d pose;
  hudor::FrameJacobian<Robot> J_pose_q;
  Eigen::MatrixXd J_dynamic;
  for (const auto& q : random_configurations(100, 16))
    for (int t = 0; t < Robot::num_tips; ++t) {
      Robot::tip_pose(q, t, pose, J_pose_q);
      CHECK(pose.matrix() == Robot::tip_pose(q, t).matrix());
      CHECK(J_pose_q == Robot::tip_frame_jacobian(q, t));
      Robot::tip_pose(Eigen::VectorXd(q), t, pose, J_dynamic);  // dynamic-size q and Jacobian
      CHECK(J_dynamic == J_pose_q);
    }
}

TEST_CASE(HUDOR_ROBOT_NAME ": the fused call gives exactly the separate positions and Jacobian") {
  for (const auto& q : random_configurations(100, 8)) {
    hudor::TipPositions<Robot> p;
    hudor::TipJacobian<Robot> j;
    Robot::tip_positions_and_jacobian(q, p, j);
    CHECK(p == Robot::tip_positions(q));
    CHECK(j == Robot::tip_jacobian(q));
  }
}

TEST_CASE(HUDOR_ROBOT_NAME ": link poses of the tip links equal the tip poses") {
  std::array<Eigen::Isometry3d, Robot::num_links> poses;
  for (const auto& q : random_configurations(100, 9)) {
    Robot::link_poses(q, poses);
    for (int t = 0; t < Robot::num_tips; ++t)
      CHECK((poses[Robot::tip_links[t]].matrix() - Robot::tip_pose(q, t).matrix()).cwiseAbs().maxCoeff() < 1e-15);
  }
}

TEST_CASE(HUDOR_ROBOT_NAME ": AutoDiff derivatives of the tip positions equal the analytic Jacobian") {
  using AD = Eigen::AutoDiffScalar<Eigen::Matrix<double, Robot::dof, 1>>;
  double worst = 0.0;
  for (const auto& q : random_configurations(20, 10)) {
    hudor::Configuration<Robot, AD> qa;
    for (int i = 0; i < Robot::dof; ++i) qa[i] = AD(q[i], Robot::dof, i);
    const hudor::TipPositions<Robot, AD> p = Robot::tip_positions(qa);
    const hudor::TipJacobian<Robot> j = Robot::tip_jacobian(q);
    const hudor::TipPositions<Robot> pd = Robot::tip_positions(q);
    for (int t = 0; t < Robot::num_tips; ++t)
      for (int r = 0; r < 3; ++r) {
        worst = std::max(worst, std::abs(p(r, t).value() - pd(r, t)));
        worst = std::max(worst, (p(r, t).derivatives().transpose() - j.row(3 * t + r)).cwiseAbs().maxCoeff());
      }
  }
  INFO("largest difference " << worst);
  CHECK(worst < 1e-12);
}

TEST_CASE(HUDOR_ROBOT_NAME ": float kinematics agree with double to 1e-6") {
  // Measured: about 2e-7 m for the JACO+Allegro, some 10 float roundings of a 1 m reach.
  double worst_p = 0.0, worst_j = 0.0;
  for (const auto& q : random_configurations(200, 11)) {
    const hudor::Configuration<Robot, float> qf = q.template cast<float>();
    // Compare against double at the float-rounded q, so that only the arithmetic differs.
    const hudor::Configuration<Robot> qr = qf.template cast<double>();
    hudor::TipPositions<Robot, float> pf;
    hudor::TipJacobian<Robot, float> jf;
    Robot::tip_positions_and_jacobian(qf, pf, jf);
    worst_p = std::max(worst_p, (pf.template cast<double>() - Robot::tip_positions(qr)).cwiseAbs().maxCoeff());
    worst_j = std::max(worst_j, (jf.template cast<double>() - Robot::tip_jacobian(qr)).cwiseAbs().maxCoeff());
  }
  INFO("largest position difference " << worst_p << " m, Jacobian " << worst_j);
  CHECK(worst_p < 1e-6);
  CHECK(worst_j < 1e-6);
}

TEST_CASE(HUDOR_ROBOT_NAME ": dynamic-size q and outputs give the same results as fixed-size ones") {
  for (const auto& q : random_configurations(10, 12)) {
    const Eigen::VectorXd qd = q;
    Eigen::MatrixXd p, j, jf;
    Robot::tip_positions_and_jacobian(qd, p, j);
    CHECK(p == Robot::tip_positions(q));
    CHECK(j == Robot::tip_jacobian(q));
    Robot::tip_frame_jacobian(qd, 0, jf);
    CHECK(jf == Robot::tip_frame_jacobian(q, 0));
  }
}

TEST_CASE(HUDOR_ROBOT_NAME ": model metadata is consistent") {
  for (int l = 1; l < Robot::num_links; ++l) CHECK((Robot::link_parents[l] >= 0 && Robot::link_parents[l] < l));
  CHECK(Robot::link_parents[0] == -1);
  CHECK(Robot::link_names[0] == Robot::root_link);
  for (int t = 0; t < Robot::num_tips; ++t) CHECK(Robot::link_names[Robot::tip_links[t]] == Robot::tip_names[t]);
  for (int i = 0; i < Robot::dof; ++i) {
    CHECK(Robot::lower_limits[i] <= Robot::upper_limits[i]);
    CHECK(Robot::joint_parents[i] < i);
    CHECK((Robot::joint_types[i] == hudor::JointType::continuous) == std::isinf(Robot::upper_limits[i]));
  }
  // tip_chains marks exactly the joints whose frame-Jacobian column is not identically zero.
  const auto q = random_configurations(1, 13)[0];
  for (int t = 0; t < Robot::num_tips; ++t) {
    const hudor::FrameJacobian<Robot> j = Robot::tip_frame_jacobian(q, t);
    for (int i = 0; i < Robot::dof; ++i) CHECK(Robot::tip_chains[t][i] == (j.col(i).norm() > 0.0));
  }
}
