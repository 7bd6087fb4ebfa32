// The fingertip IK (retarget::DampedLeastSquaresIk) on the JACO2 with its own three-finger gripper
// (generated KinovaJ2n6s300Gripper: 6 arm joints, one joint per finger): what it reaches and what
// it cannot. Targets are FK of random configurations within the limits unless said otherwise.

#include <catch2/catch.hpp>

#include <algorithm>
#include <iostream>
#include <vector>

#include <Eigen/SVD>

#include "hudor/retarget/damped_least_squares_ik.hpp"
#include "hudor/robots/kinova_j2n6s300_gripper.hpp"
#include "hudor/robots/hand_traits.hpp"
#include "ik_test_helpers.hpp"

using hudor::Configuration;
using Gripper = hudor::robots::KinovaJ2n6s300Gripper;
namespace rt = hudor::retarget;

namespace {

double worst_tip_error(const Configuration<Gripper>& q, const hudor::TipPositions<Gripper>& targets) {
  return (Gripper::tip_positions(q) - targets).colwise().norm().maxCoeff();
}

}  // namespace

TEST_CASE("gripper: the three finger joints are the hand, the six arm joints move every fingertip") {
  const auto hand = rt::hand_joint_mask<Gripper>();
  for (int j = 0; j < 6; ++j) CHECK_FALSE(hand[j]);
  for (int j = 6; j < 9; ++j) CHECK(hand[j]);
  for (int t = 0; t < 3; ++t)
    for (int f = 0; f < 3; ++f) CHECK(Gripper::tip_chains[t][6 + f] == (f == t));  // finger f moves tip f only
}

TEST_CASE("gripper: the 9 x 9 fingertip Jacobian is full rank but ill-conditioned at every random configuration") {
  // Three tips on one-joint fingers: relative to the hand the tips' triangle moves along three arcs,
  // so one direction of fingertip motion needs large joint motion everywhere.
  hudor::SplitMix64 rng(213);
  std::vector<double> smallest, largest;
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Matrix<double, 9, 9> j = Gripper::tip_jacobian(hudor::random_configuration<Gripper>(rng));
    const Eigen::Matrix<double, 9, 1> sv = Eigen::JacobiSVD<Eigen::Matrix<double, 9, 9>>(j).singularValues();
    smallest.push_back(sv(8));
    largest.push_back(sv(0));
  }
  std::sort(smallest.begin(), smallest.end());
  std::sort(largest.begin(), largest.end());
  std::cout << "gripper tip Jacobian: smallest singular value median " << smallest[500] << ", largest "
            << smallest.back() << " m/rad; largest singular value median " << largest[500] << " m/rad\n";
  CHECK(smallest.back() < 0.02);   // measured 0.0146
  CHECK(smallest[500] < 0.01);     // measured 0.0043
  CHECK(largest[500] > 0.5);       // measured 1.24
}

TEST_CASE("DLS, gripper: reachable fingertip targets from nearby seeds converge below 1 mm") {
  const rt::DampedLeastSquaresIk<Gripper> ik;
  hudor::SplitMix64 rng(201);
  const int samples = 2000;
  int converged = 0;
  for (int i = 0; i < samples; ++i) {
    const Configuration<Gripper> q = hudor::random_configuration<Gripper>(ik.bounds().lower, ik.bounds().upper, rng);
    const auto targets = Gripper::tip_positions(q);
    const auto r = ik.solve(targets, hudor::test::nearby_seed<Gripper>(q, 0.3, rng));
    REQUIRE(hudor::test::within_limits<Gripper>(r.q));
    if (r.status == rt::IkStatus::converged && worst_tip_error(r.q, targets) < 1e-3) ++converged;
  }
  std::cout << "gripper DLS, nearby seeds: " << converged << " of " << samples << " converged\n";
  CHECK(converged >= samples * 99 / 100);
}

TEST_CASE("DLS, gripper: cold solves from mid-limits with 50 restarts reach random reachable targets") {
  rt::DampedLeastSquaresOptions<Gripper> o;
  o.restarts.max_restarts = 50;
  const rt::DampedLeastSquaresIk<Gripper> ik(o);
  hudor::SplitMix64 rng(203);
  const int samples = 300;
  int converged = 0;
  for (int i = 0; i < samples; ++i) {
    const auto targets = Gripper::tip_positions(hudor::random_configuration<Gripper>(ik.bounds().lower, ik.bounds().upper, rng));
    const auto r = ik.solve(targets, hudor::mid_limits<Gripper>());
    REQUIRE(hudor::test::within_limits<Gripper>(r.q));
    if (r.status == rt::IkStatus::converged && worst_tip_error(r.q, targets) < 1e-3) ++converged;
  }
  std::cout << "gripper DLS, cold with restarts: " << converged << " of " << samples << " converged\n";
  CHECK(converged >= samples * 95 / 100);
}

TEST_CASE("DLS, gripper: fingertips 2 and 3 farther apart than the fingers open are unreachable; best effort splits the gap") {
  // Tips 2 and 3 depend on fingers 2 and 3 only (q7, q8): their widest spread, over a 0.01 rad grid.
  double widest_m = 0.0;
  Configuration<Gripper> q = hudor::mid_limits<Gripper>();
  for (double a = 0.0; a <= 1.51; a += 0.01)
    for (double b = 0.0; b <= 1.51; b += 0.01) {
      q[7] = a;
      q[8] = b;
      const auto p = Gripper::tip_positions(q);
      widest_m = std::max(widest_m, (p.col(1) - p.col(2)).norm());
    }
  rt::DampedLeastSquaresOptions<Gripper> o;
  o.restarts.max_restarts = 20;
  const rt::DampedLeastSquaresIk<Gripper> ik(o);
  hudor::SplitMix64 rng(207);
  for (int i = 0; i < 50; ++i) {
    auto targets = Gripper::tip_positions(hudor::random_configuration<Gripper>(ik.bounds().lower, ik.bounds().upper, rng));
    // Push tips 2 and 3 apart symmetrically to 5 cm beyond the widest spread.
    const Eigen::Vector3d mid = 0.5 * (targets.col(1) + targets.col(2));
    const Eigen::Vector3d dir = (targets.col(1) - targets.col(2)).normalized();
    const double spread_m = widest_m + 0.05;
    targets.col(1) = mid + 0.5 * spread_m * dir;
    targets.col(2) = mid - 0.5 * spread_m * dir;
    const auto r = ik.solve(targets, hudor::mid_limits<Gripper>());
    REQUIRE(hudor::test::within_limits<Gripper>(r.q));
    CHECK(r.status != rt::IkStatus::converged);
    // One of the two tips stays at least half the excess away.
    CHECK(worst_tip_error(r.q, targets) >= 0.5 * (spread_m - widest_m) - 1e-3);
  }
  std::cout << "gripper: fingertips 2 and 3 are at most " << widest_m << " m apart\n";
  CHECK(widest_m < 0.12);
}

TEST_CASE("DLS, gripper: fingertips each moved 5 mm off a reachable triangle are reached two times in three, else approached") {
  // Three one-joint fingers: the tips' triangle has three degrees of freedom relative to the hand,
  // and the 9 x 9 tip Jacobian, though full rank, is ill-conditioned (smallest singular value
  // 2.5e-4 to 1e-2 against about 1 at random configurations). So a target moved off the reachable
  // set, as a human fingertip track is, is often reached only approximately: the best effort.
  rt::DampedLeastSquaresOptions<Gripper> o;
  o.restarts.max_restarts = 20;
  const rt::DampedLeastSquaresIk<Gripper> ik(o);
  hudor::SplitMix64 rng(211);
  const int samples = 400;
  const double offset_m = 0.005;
  int converged = 0;
  double worst_m = 0.0;
  for (int i = 0; i < samples; ++i) {
    const Configuration<Gripper> q = hudor::random_configuration<Gripper>(ik.bounds().lower, ik.bounds().upper, rng);
    auto targets = Gripper::tip_positions(q);
    for (int t = 0; t < 3; ++t)
      targets.col(t) += offset_m * Eigen::Vector3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)).normalized();
    const auto r = ik.solve(targets, q);  // seeded where the targets came from, as when tracking
    REQUIRE(hudor::test::within_limits<Gripper>(r.q));
    if (r.status == rt::IkStatus::converged) ++converged;
    worst_m = std::max(worst_m, worst_tip_error(r.q, targets));
  }
  std::cout << "gripper: tips moved " << offset_m << " m off a reachable triangle: " << converged << " of " << samples
            << " reached, worst residual " << worst_m << " m\n";
  CHECK(converged >= samples * 55 / 100);
  CHECK(worst_m <= offset_m + 1e-12);  // never worse than the seed
}
