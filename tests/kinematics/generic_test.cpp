// The generic RobotModel templates: limits, clamping, random configurations, numerical Jacobians,
// fingertip errors (on the generated Allegro hand).
#include <cmath>

#include <catch2/catch.hpp>

#include <hudor/kinematics/configuration.hpp>
#include <hudor/kinematics/fingertip_error.hpp>
#include <hudor/kinematics/numerical_jacobian.hpp>
#include <hudor/robots/allegro_hand_right.hpp>
#include <hudor/robots/kinova_j2n6s300.hpp>

using Hand = hudor::robots::AllegroHandRight;
using Arm = hudor::robots::KinovaJ2n6s300;

TEST_CASE("random configurations lie within the limits and continuous joints within [-pi, pi]") {
  hudor::SplitMix64 rng(1);
  for (int n = 0; n < 1000; ++n) {
    const auto q = hudor::random_configuration<Arm>(rng);
    CHECK(hudor::within_limits<Arm>(q));
    for (int i = 0; i < Arm::dof; ++i) {
      if (Arm::joint_types[i] == hudor::JointType::continuous) {
        CHECK(std::abs(q[i]) <= std::numbers::pi);
      }
    }
  }
}

TEST_CASE("random configurations cover the whole range of each joint") {
  hudor::SplitMix64 rng(2);
  hudor::Configuration<Hand> lo = hudor::Configuration<Hand>::Constant(1e9), hi = -lo;
  for (int n = 0; n < 2000; ++n) {
    const auto q = hudor::random_configuration<Hand>(rng);
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  for (int i = 0; i < Hand::dof; ++i) {
    const double span = Hand::upper_limits[i] - Hand::lower_limits[i];
    CHECK(lo[i] - Hand::lower_limits[i] < 0.01 * span);
    CHECK(Hand::upper_limits[i] - hi[i] < 0.01 * span);
  }
}

TEST_CASE("clamping moves only out-of-limit joints, onto the nearest limit, and leaves continuous joints alone") {
  hudor::Configuration<Arm> q = hudor::mid_limits<Arm>();
  q[0] = 100.0;  // continuous
  q[1] = Arm::upper_limits[1] + 1.0;
  q[2] = Arm::lower_limits[2] - 1.0;
  const auto c = hudor::clamp_to_limits<Arm>(q);
  CHECK(c[0] == 100.0);
  CHECK(c[1] == Arm::upper_limits[1]);
  CHECK(c[2] == Arm::lower_limits[2]);
  for (int i = 3; i < Arm::dof; ++i) CHECK(c[i] == q[i]);
  CHECK_FALSE(hudor::within_limits<Arm>(q));
  CHECK(hudor::within_limits<Arm>(c));
}

TEST_CASE("clamping and the limit check do not hide NaN") {
  hudor::Configuration<Hand> q = hudor::mid_limits<Hand>();
  q[3] = std::numeric_limits<double>::quiet_NaN();
  CHECK(std::isnan(hudor::clamp_to_limits<Hand>(q)[3]));
  CHECK_FALSE(hudor::within_limits<Hand>(q));
}

TEST_CASE("mid-limits configuration is the middle of every limited joint") {
  const auto q = hudor::mid_limits<Hand>();
  for (int i = 0; i < Hand::dof; ++i) CHECK(q[i] == Approx(0.5 * (Hand::lower_limits[i] + Hand::upper_limits[i])));
}

TEST_CASE("numerical tip Jacobian agrees with the analytic one and is zero off each finger's chain") {
  hudor::SplitMix64 rng(3);
  const auto q = hudor::random_configuration<Hand>(rng);
  const auto numeric = hudor::numerical_tip_jacobian<Hand>(q, 1e-6);
  const auto analytic = Hand::tip_jacobian(q);
  CHECK((numeric - analytic).cwiseAbs().maxCoeff() < 1e-8);
  // Columns of joints outside a finger are exactly zero for that finger's tip.
  for (int t = 0; t < Hand::num_tips; ++t)
    for (int j = 0; j < Hand::dof; ++j)
      if (!Hand::tip_chains[t][j]) CHECK(numeric.block<3, 1>(3 * t, j).norm() == 0.0);
}

TEST_CASE("numerical frame Jacobian recovers the joint axis as angular velocity") {
  hudor::SplitMix64 rng(4);
  const auto q = hudor::random_configuration<Arm>(rng);
  const auto numeric = hudor::numerical_frame_jacobian<Arm>(q, 0, 1e-6);
  // Joint 0 rotates about the base z axis, whatever q: angular part (0, 0, +-1).
  CHECK(numeric.col(0).tail<3>().head<2>().norm() < 1e-9);
  CHECK(std::abs(std::abs(numeric(5, 0)) - 1.0) < 1e-9);
  CHECK((numeric - Arm::tip_frame_jacobian(q, 0)).cwiseAbs().maxCoeff() < 1e-8);
}

TEST_CASE("fingertip errors are target minus tip position and vanish at the tips themselves") {
  hudor::SplitMix64 rng(5);
  const auto q = hudor::random_configuration<Hand>(rng);
  const hudor::TipPositions<Hand> tips = Hand::tip_positions(q);
  CHECK(hudor::fingertip_errors<Hand>(q, tips).norm() == 0.0);
  hudor::TipPositions<Hand> targets = tips;
  targets(0, 1) += 0.003;  // middle tip, 3 mm along x
  targets(2, 3) -= 0.004;  // thumb tip, 4 mm along -z
  const auto e = hudor::fingertip_errors<Hand>(q, targets);
  CHECK(e(0, 1) == Approx(0.003).margin(1e-15));
  CHECK(e(2, 3) == Approx(-0.004).margin(1e-15));
  const auto d = hudor::fingertip_distances<Hand>(q, targets);
  CHECK(d[0] == 0.0);
  CHECK(d[1] == Approx(0.003));
  CHECK(d[2] == 0.0);
  CHECK(d[3] == Approx(0.004));
  CHECK(hudor::fingertip_cost<Hand>(q, targets) == Approx(0.5 * (0.003 * 0.003 + 0.004 * 0.004)));
}
