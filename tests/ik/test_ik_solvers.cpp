// Properties of DampedLeastSquaresIk and GradientDescentIk on hand-written reference models.

#include <catch2/catch.hpp>

#include <cstring>

#include "hudor/retarget/damped_least_squares_ik.hpp"
#include "hudor/retarget/gradient_descent_ik.hpp"
#include "ik_test_helpers.hpp"
#include "tree_models.hpp"

using hudor::Configuration;
using hudor::retarget::DampedLeastSquaresIk;
using hudor::retarget::GradientDescentIk;
using hudor::retarget::IkStatus;
using hudor::retarget::JointBounds;
using hudor::SplitMix64;
using hudor::test::DhJaco;
using hudor::test::PlanarHand;

static_assert(hudor::RobotModel<PlanarHand>);
static_assert(hudor::RobotModel<DhJaco>);

TEST_CASE("tree reference models: frame Jacobian matches central finite differences") {
  SplitMix64 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const Configuration<DhJaco> q = hudor::random_configuration<DhJaco>(rng);
    const Eigen::Matrix<double, 6, 6> jac = DhJaco::tip_frame_jacobian(q, 0);
    const double h = 1e-6;
    for (int j = 0; j < 6; ++j) {
      Configuration<DhJaco> qp = q, qm = q;
      qp[j] += h;
      qm[j] -= h;
      const Eigen::Isometry3d tp = DhJaco::tip_pose(qp, 0), tm = DhJaco::tip_pose(qm, 0);
      const Eigen::Vector3d v = (tp.translation() - tm.translation()) / (2 * h);
      const Eigen::AngleAxisd daa(tp.linear() * tm.linear().transpose());
      const Eigen::Vector3d w = daa.angle() * daa.axis() / (2 * h);
      CHECK((v - jac.block<3, 1>(0, j)).norm() < 1e-7);
      CHECK((w - jac.block<3, 1>(3, j)).norm() < 1e-7);
    }
  }
}

TEST_CASE("DH JACO reference: the published DH table reaches the nominal JACO2 lengths") {
  // At q = (0, pi, pi, 0, 0, 0) ... instead of a pose table, check the reach: the distance from the
  // shoulder (z = D1) to the wrist centre is bounded by D2 + d4b, attained when the elbow is straight.
  SplitMix64 rng(3);
  double max_reach = 0;
  for (int i = 0; i < 2000; ++i) {
    const Configuration<DhJaco> q = hudor::random_configuration<DhJaco>(rng);
    max_reach = std::max(max_reach, (DhJaco::tip_pose(q, 0).translation() - Eigen::Vector3d(0, 0, 0.2755)).norm());
  }
  CHECK(max_reach < 0.41 + 0.2500816549 + 0.0855633099 + 0.2027816549 + 0.0098);
  CHECK(max_reach > 0.8);
}

TEST_CASE("hand joint mask: joints shared by every tip are the arm") {
  const auto hand = hudor::retarget::hand_joint_mask<PlanarHand>();
  CHECK_FALSE(hand[0]);
  CHECK_FALSE(hand[1]);
  for (int j = 2; j < 6; ++j) CHECK(hand[j]);
  const auto single = hudor::retarget::hand_joint_mask<DhJaco>();
  for (bool h : single) CHECK_FALSE(h);
}

TEST_CASE("DLS: 99.9 % of reachable fingertip targets from nearby seeds converge below 1 mm") {
  // 4000 targets: FK of configurations uniform within the limits; seeds within +-0.3 rad per joint.
  const DampedLeastSquaresIk<PlanarHand> ik;
  SplitMix64 rng(11);
  const int samples = 4000;
  int converged = 0;
  for (int i = 0; i < samples; ++i) {
    const Configuration<PlanarHand> q = hudor::random_configuration<PlanarHand>(ik.bounds().lower, ik.bounds().upper, rng);
    const auto targets = PlanarHand::tip_positions(q);
    const auto r = ik.solve(targets, hudor::test::nearby_seed<PlanarHand>(q, 0.3, rng));
    REQUIRE(hudor::test::within_limits<PlanarHand>(r.q));
    const double err = (PlanarHand::tip_positions(r.q) - targets).colwise().norm().maxCoeff();
    CHECK(std::abs(err - r.residual_m) < 1e-12);
    if (r.status == IkStatus::converged && err < 1e-3) ++converged;
  }
  CHECK(converged >= samples * 999 / 1000);
}

TEST_CASE("DLS: joint limits hold for seeds outside them and targets beyond reach") {
  const DampedLeastSquaresIk<PlanarHand> ik;
  SplitMix64 rng(5);
  for (int i = 0; i < 200; ++i) {
    Configuration<PlanarHand> seed;
    for (int j = 0; j < 6; ++j) seed[j] = rng.uniform(-6, 6);
    Eigen::Matrix<double, 3, 2> targets;
    for (int t = 0; t < 2; ++t) targets.col(t) = Eigen::Vector3d(rng.uniform(-2, 2), rng.uniform(-2, 2), 0);
    const auto r = ik.solve(targets, seed);
    REQUIRE(hudor::test::within_limits<PlanarHand>(r.q));
  }
}

TEST_CASE("DLS: a target beyond reach gives the best effort, status unreachable") {
  const DampedLeastSquaresIk<PlanarHand> ik;
  // Both tips far along +x: the best is the arm stretched along x with the fingers straight.
  Eigen::Matrix<double, 3, 2> targets;
  targets.col(0) = Eigen::Vector3d(3, 0, 0);
  targets.col(1) = Eigen::Vector3d(3, 0, 0);
  const auto r = ik.solve(targets, Configuration<PlanarHand>::Constant(0.3));
  CHECK(r.status == IkStatus::unreachable);
  REQUIRE(hudor::test::within_limits<PlanarHand>(r.q));
  // Reach along x: 0.4 + 0.3 + 0.05 + 0.04 = 0.79 (tip offsets in y of 0.03 cost < 1 mm).
  CHECK(r.residual_m == Approx(3 - 0.79).margin(2e-3));
  CHECK(r.residual_m < (PlanarHand::tip_positions(Configuration<PlanarHand>::Constant(0.3)) - targets)
                           .colwise()
                           .norm()
                           .maxCoeff());
}

TEST_CASE("DLS: same input gives bit-identical output") {
  const DampedLeastSquaresIk<PlanarHand> ik;
  SplitMix64 rng(13);
  for (int i = 0; i < 50; ++i) {
    const Configuration<PlanarHand> q = hudor::random_configuration<PlanarHand>(ik.bounds().lower, ik.bounds().upper, rng);
    const auto targets = PlanarHand::tip_positions(q);
    const Configuration<PlanarHand> seed = hudor::test::nearby_seed<PlanarHand>(q, 0.5, rng);
    const auto a = ik.solve(targets, seed);
    const auto b = ik.solve(targets, seed);
    CHECK(std::memcmp(a.q.data(), b.q.data(), sizeof(double) * 6) == 0);
    CHECK(a.iterations == b.iterations);
  }
}

TEST_CASE("DLS: hand priority: the hand takes more of the motion than with equal weights") {
  hudor::retarget::DampedLeastSquaresOptions<PlanarHand> equal;
  equal.hand_to_arm_step_ratio = 1;
  equal.posture_gain = 0;
  hudor::retarget::DampedLeastSquaresOptions<PlanarHand> priority = equal;
  priority.hand_to_arm_step_ratio = 50;
  const DampedLeastSquaresIk<PlanarHand> ik_equal(equal), ik_priority(priority);
  SplitMix64 rng(17);
  double arm_equal = 0, arm_priority = 0;
  for (int i = 0; i < 100; ++i) {
    Configuration<PlanarHand> q = Configuration<PlanarHand>::Zero();
    q.tail<4>() << rng.uniform(-0.5, 0.5), rng.uniform(0, 1), rng.uniform(-0.5, 0.5), rng.uniform(-1, 0);
    Configuration<PlanarHand> seed = q;
    seed.tail<4>().setConstant(0.1);
    seed.tail<1>()[0] = -0.1;
    const auto targets = PlanarHand::tip_positions(q);
    const auto a = ik_equal.solve(targets, seed), b = ik_priority.solve(targets, seed);
    REQUIRE(a.status == IkStatus::converged);
    REQUIRE(b.status == IkStatus::converged);
    arm_equal += a.q.head<2>().norm();
    arm_priority += b.q.head<2>().norm();
  }
  // The arm's lever (0.7 m) against the fingers' (0.09 m) leaves it ~55 % of the motion at 50x,
  // ~98 % at 1x: W^-1 J^2 is 0.49 for the arm against 50 * 0.0081 for a finger.
  CHECK(arm_priority < 0.7 * arm_equal);
}

TEST_CASE("DLS: the posture term pulls toward the rest pose without costing accuracy") {
  // The projection is W-weighted: it shortens sum_j (q_j - rest_j)^2 / w_j, the distance in the
  // metric the step uses, where arm joints count 50 times a hand joint.
  hudor::retarget::DampedLeastSquaresOptions<PlanarHand> none;
  none.posture_gain = 0;
  hudor::retarget::DampedLeastSquaresOptions<PlanarHand> with = none;
  with.posture_gain = 0.2;
  with.rest = Configuration<PlanarHand>::Zero();
  with.rest[3] = 0.5;
  with.rest[5] = -0.5;
  const DampedLeastSquaresIk<PlanarHand> ik_none(none), ik_with(with);
  SplitMix64 rng(19);
  double dist_none = 0, dist_with = 0;
  for (int i = 0; i < 100; ++i) {
    const Configuration<PlanarHand> q = hudor::random_configuration<PlanarHand>(ik_none.bounds().lower, ik_none.bounds().upper, rng);
    const auto targets = PlanarHand::tip_positions(q);
    const Configuration<PlanarHand> seed = hudor::test::nearby_seed<PlanarHand>(q, 0.2, rng);
    const auto a = ik_none.solve(targets, seed), b = ik_with.solve(targets, seed);
    REQUIRE(b.status == IkStatus::converged);
    REQUIRE(b.residual_m <= 1e-4);
    if (a.status != IkStatus::converged) continue;
    const Configuration<PlanarHand> w = ik_with.step_weights().cwiseInverse();
    dist_none += (a.q - with.rest).cwiseAbs2().dot(w);
    dist_with += (b.q - with.rest).cwiseAbs2().dot(w);
  }
  CHECK(dist_with < dist_none);
}

TEST_CASE("DLS pose IK: random reachable JACO poses from mid-limits converge to 1e-5 with restarts") {
  hudor::retarget::DampedLeastSquaresOptions<DhJaco> options;
  options.position_tolerance_m = 1e-5;
  options.orientation_tolerance_rad = 1e-5;
  options.restarts.max_restarts = 50;
  const DampedLeastSquaresIk<DhJaco> ik(options);
  SplitMix64 rng(23);
  const int samples = 300;
  int converged = 0;
  for (int i = 0; i < samples; ++i) {
    const Configuration<DhJaco> q = hudor::random_configuration<DhJaco>(ik.bounds().lower, ik.bounds().upper, rng);
    const Eigen::Isometry3d target = DhJaco::tip_pose(q, 0);
    const auto r = ik.solve_pose(0, target, hudor::mid_limits<DhJaco>());
    REQUIRE(hudor::test::within_limits<DhJaco>(r.q));
    const Eigen::Matrix<double, 6, 1> e = hudor::retarget::pose_error<double>(target, DhJaco::tip_pose(r.q, 0));
    if (r.status == IkStatus::converged) {
      CHECK(e.head<3>().norm() <= 1e-5);
      CHECK(e.tail<3>().norm() <= 1e-5);
      ++converged;
    }
  }
  CHECK(converged == samples);
}

TEST_CASE("GD: the convergence check stops at once when every tip is already within tolerance") {
  const GradientDescentIk<PlanarHand> ik;
  CHECK(ik.learning_rates()[0] == Approx(1e-2));
  CHECK(ik.learning_rates()[2] == Approx(0.5));
  Configuration<PlanarHand> q;
  q << 0.3, -0.4, 0.2, 0.5, -0.1, -0.6;
  Eigen::Matrix<double, 3, 2> targets = PlanarHand::tip_positions(q);
  targets(0, 0) += 0.9e-3;  // one tip just inside 1 mm, the other exact
  const auto r = ik.solve(targets, q);
  CHECK(r.status == IkStatus::converged);
  CHECK(r.iterations == 0);
  targets(0, 1) += 5e-3;  // the other tip now 5 mm off: it must iterate
  const auto s = ik.solve(targets, q);
  CHECK(s.iterations > 0);
}

TEST_CASE("GD: the paper's steps reduce the error from every nearby seed and converge given iterations") {
  // With the reference's rates the arm takes 1e-2 of its share, so 50 iterations often stop
  // short of 1 mm, and even 2000 leave some targets a few mm off (measured: 274 of 300 within
  // 1 mm here, every one within 5 mm). That is the method; DampedLeastSquaresIk is the fix.
  hudor::retarget::GradientDescentOptions<PlanarHand> long_run;
  long_run.max_iterations = 2000;
  const GradientDescentIk<PlanarHand> ik, ik_long(long_run);
  SplitMix64 rng(29);
  int converged = 0;
  const int samples = 300;
  for (int i = 0; i < samples; ++i) {
    const Configuration<PlanarHand> q = hudor::random_configuration<PlanarHand>(ik.bounds().lower, ik.bounds().upper, rng);
    const auto targets = PlanarHand::tip_positions(q);
    const Configuration<PlanarHand> seed = hudor::test::nearby_seed<PlanarHand>(q, 0.1, rng);
    const double start = (PlanarHand::tip_positions(seed) - targets).colwise().norm().maxCoeff();
    const auto r = ik.solve(targets, seed);
    REQUIRE(hudor::test::within_limits<PlanarHand>(r.q));
    CHECK(r.residual_m <= start);
    const auto l = ik_long.solve(targets, seed);
    REQUIRE(hudor::test::within_limits<PlanarHand>(l.q));
    CHECK(l.residual_m < 5e-3);
    if (l.status == IkStatus::converged) {
      CHECK((PlanarHand::tip_positions(l.q) - targets).colwise().norm().maxCoeff() <= 1e-3);
      ++converged;
    }
  }
  CHECK(converged >= samples * 85 / 100);
}

TEST_CASE("GD: joint limits hold where the reference would leave them") {
  const GradientDescentIk<PlanarHand> ik;
  SplitMix64 rng(31);
  for (int i = 0; i < 200; ++i) {
    Configuration<PlanarHand> seed;
    for (int j = 0; j < 6; ++j) seed[j] = rng.uniform(-6, 6);
    Eigen::Matrix<double, 3, 2> targets;
    for (int t = 0; t < 2; ++t) targets.col(t) = Eigen::Vector3d(rng.uniform(-2, 2), rng.uniform(-2, 2), 0);
    REQUIRE(hudor::test::within_limits<PlanarHand>(ik.solve(targets, seed).q));
  }
}
