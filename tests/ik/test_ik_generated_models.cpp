// The IK solvers on the generated JACO + Allegro (22 DOF, four fingertips) and JACO2 j2n6s300
// (6 DOF, tool frame) models.

#include <catch2/catch.hpp>

#include <cstring>

#include "hudor/retarget/damped_least_squares_ik.hpp"
#include "hudor/retarget/gradient_descent_ik.hpp"
#include "hudor/retarget/trajectory_retarget.hpp"
#include "hudor/robots/jaco_allegro.hpp"
#include "hudor/robots/hand_traits.hpp"
#include "hudor/robots/kinova_j2n6s300.hpp"
#include "ik_test_helpers.hpp"
#include "tree_models.hpp"

using hudor::Configuration;
using hudor::robots::JacoAllegro;
using hudor::robots::KinovaJ2n6s300;
namespace rt = hudor::retarget;

TEST_CASE("JACO + Allegro: the hand joints are the 16 Allegro joints, the arm the 6 JACO joints") {
  const auto hand = rt::hand_joint_mask<JacoAllegro>();
  for (int j = 0; j < 6; ++j) CHECK_FALSE(hand[j]);
  for (int j = 6; j < 22; ++j) CHECK(hand[j]);
  const rt::DampedLeastSquaresIk<JacoAllegro> ik;
  CHECK(ik.step_weights()[0] == 1);
  CHECK(ik.step_weights()[21] == 50);
}

TEST_CASE("JACO2: Kinova's published DH table and the generated URDF model give the same tool frame") {
  // robot_facts 1a: the URDF end effector is DH frame 6 to 0.1 mm (rounded URDF offsets).
  hudor::SplitMix64 rng(41);
  for (int i = 0; i < 200; ++i) {
    const Configuration<KinovaJ2n6s300> q = hudor::random_configuration<KinovaJ2n6s300>(rng);
    const Eigen::Isometry3d a = KinovaJ2n6s300::tip_pose(q, 0);
    const Eigen::Isometry3d b = hudor::test::DhJaco::tip_pose(q, 0);
    CHECK((a.translation() - b.translation()).norm() < 1e-4);
    CHECK(Eigen::AngleAxisd(a.linear() * b.linear().transpose()).angle() < 1e-3);
  }
}

TEST_CASE("DLS, JACO + Allegro: 99.9 % of reachable fingertip targets from nearby seeds converge below 1 mm") {
  // 5000 targets: FK of configurations uniform within the limits. Nearby: every joint of the
  // target configuration offset uniformly in [-0.3, 0.3] rad, then projected onto the limits.
  const rt::DampedLeastSquaresIk<JacoAllegro> ik;
  hudor::SplitMix64 rng(101);
  const int samples = 5000;
  int converged = 0;
  for (int i = 0; i < samples; ++i) {
    const Configuration<JacoAllegro> q = hudor::random_configuration<JacoAllegro>(ik.bounds().lower, ik.bounds().upper, rng);
    const auto targets = JacoAllegro::tip_positions(q);
    const auto r = ik.solve(targets, hudor::test::nearby_seed<JacoAllegro>(q, 0.3, rng));
    REQUIRE(hudor::test::within_limits<JacoAllegro>(r.q));
    const double err = (JacoAllegro::tip_positions(r.q) - targets).colwise().norm().maxCoeff();
    if (r.status == rt::IkStatus::converged && err < 1e-3) ++converged;
  }
  INFO(converged << " of " << samples);
  CHECK(converged >= samples - samples / 1000);
}

TEST_CASE("DLS, JACO + Allegro: limits hold from seeds outside them, with targets anywhere") {
  const rt::DampedLeastSquaresIk<JacoAllegro> ik;
  hudor::SplitMix64 rng(103);
  for (int i = 0; i < 100; ++i) {
    Configuration<JacoAllegro> seed;
    for (int j = 0; j < 22; ++j) seed[j] = rng.uniform(-7, 7);
    Eigen::Matrix<double, 3, 4> targets;
    for (int t = 0; t < 4; ++t) targets.col(t) = Eigen::Vector3d(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-2, 2));
    REQUIRE(hudor::test::within_limits<JacoAllegro>(ik.solve(targets, seed).q));
  }
}

TEST_CASE("DLS, JACO + Allegro: fingertip targets out of reach give the best effort, status unreachable") {
  const rt::DampedLeastSquaresIk<JacoAllegro> ik;
  const Configuration<JacoAllegro> seed = hudor::mid_limits<JacoAllegro>();
  Eigen::Matrix<double, 3, 4> targets;
  targets.colwise() = Eigen::Vector3d(3, 0, 0.3);  // 3 m away; the arm reaches about 1 m
  const auto r = ik.solve(targets, seed);
  CHECK(r.status == rt::IkStatus::unreachable);
  REQUIRE(hudor::test::within_limits<JacoAllegro>(r.q));
  const double start = (JacoAllegro::tip_positions(seed) - targets).colwise().norm().maxCoeff();
  CHECK(r.residual_m < start);
  // The tips end on the far side of the workspace: each within ~1.2 m of the base.
  CHECK(r.residual_m > 3 - 1.2);
  CHECK(r.residual_m < 3 - 0.6);
}

TEST_CASE("DLS, JACO + Allegro: cold solves with restarts are bit-identical run to run") {
  rt::DampedLeastSquaresOptions<JacoAllegro> o;
  o.restarts.max_restarts = 10;
  const rt::DampedLeastSquaresIk<JacoAllegro> ik(o);
  hudor::SplitMix64 rng(107);
  for (int i = 0; i < 20; ++i) {
    const auto targets = JacoAllegro::tip_positions(hudor::random_configuration<JacoAllegro>(ik.bounds().lower, ik.bounds().upper, rng));
    const auto a = ik.solve(targets, hudor::mid_limits<JacoAllegro>());
    const auto b = ik.solve(targets, hudor::mid_limits<JacoAllegro>());
    CHECK(std::memcmp(a.q.data(), b.q.data(), sizeof(double) * 22) == 0);
    CHECK(a.restarts == b.restarts);
    CHECK(a.status == b.status);
  }
}

TEST_CASE("DLS, JACO2: tool-frame poses from FK of random configurations converge to 1e-5 from mid-limits") {
  rt::DampedLeastSquaresOptions<KinovaJ2n6s300> o;
  o.position_tolerance_m = 1e-5;
  o.orientation_tolerance_rad = 1e-5;
  o.posture_gain = 0;
  o.max_iterations = 25;
  o.restarts.max_restarts = 200;
  const rt::DampedLeastSquaresIk<KinovaJ2n6s300> ik(o);
  hudor::SplitMix64 rng(109);
  const int samples = 500;
  int converged = 0;
  for (int i = 0; i < samples; ++i) {
    const Eigen::Isometry3d target =
        KinovaJ2n6s300::tip_pose(hudor::random_configuration<KinovaJ2n6s300>(ik.bounds().lower, ik.bounds().upper, rng), 0);
    const auto r = ik.solve_pose(0, target, hudor::mid_limits<KinovaJ2n6s300>());
    REQUIRE(hudor::test::within_limits<KinovaJ2n6s300>(r.q));
    const Eigen::Matrix<double, 6, 1> e = rt::pose_error<double>(target, KinovaJ2n6s300::tip_pose(r.q, 0));
    if (r.status == rt::IkStatus::converged && e.head<3>().norm() <= 1e-5 && e.tail<3>().norm() <= 1e-5) ++converged;
  }
  CHECK(converged == samples);
}

TEST_CASE("GD, JACO + Allegro: the paper's method never leaves the limits and never ends worse than its seed") {
  const rt::GradientDescentIk<JacoAllegro> ik;
  hudor::SplitMix64 rng(113);
  for (int i = 0; i < 300; ++i) {
    const Configuration<JacoAllegro> q = hudor::random_configuration<JacoAllegro>(ik.bounds().lower, ik.bounds().upper, rng);
    const auto targets = JacoAllegro::tip_positions(q);
    const Configuration<JacoAllegro> seed = hudor::test::nearby_seed<JacoAllegro>(q, 0.1, rng);
    const auto r = ik.solve(targets, seed);
    REQUIRE(hudor::test::within_limits<JacoAllegro>(r.q));
    CHECK(r.residual_m <= (JacoAllegro::tip_positions(seed) - targets).colwise().norm().maxCoeff());
  }
}

TEST_CASE("trajectory, JACO + Allegro: a 5 Hz demonstration-paced motion is retargeted frame to frame") {
  // Arm joints at up to 0.1 rad/s, hand joints at up to 1 rad/s, 60 frames at 5 Hz.
  const auto hand = rt::hand_joint_mask<JacoAllegro>();
  const Configuration<JacoAllegro> mid = hudor::mid_limits<JacoAllegro>();
  rt::FingertipTrajectory<JacoAllegro> traj;
  Configuration<JacoAllegro> first;
  for (int k = 0; k < 60; ++k) {
    Configuration<JacoAllegro> q;
    for (int j = 0; j < 22; ++j) {
      const double amplitude = hand[j] ? 0.3 : 0.5;
      q[j] = mid[j] + amplitude * std::sin((hand[j] ? 1.0 : 0.1) / amplitude * 0.2 * k + 0.7 * j);
    }
    if (k == 0) first = q;
    traj.time_s.push_back(0.2 * k);
    traj.targets.push_back(JacoAllegro::tip_positions(q));
  }
  const rt::DampedLeastSquaresIk<JacoAllegro> ik;
  const auto frames = rt::retarget_trajectory(ik, traj, first);
  int converged = 0;
  for (const auto& f : frames) {
    REQUIRE(hudor::test::within_limits<JacoAllegro>(f.q));
    converged += f.ik_status == rt::IkStatus::converged && f.residual_m <= 1e-4;
    CHECK(f.velocity_ok == (f.velocity_ratio <= 1.0));
  }
  CHECK(converged >= 59);
}
