// Properties of retarget_trajectory on the hand-written planar hand.

#include <catch2/catch.hpp>

#include <cmath>

#include "hudor/retarget/damped_least_squares_ik.hpp"
#include "hudor/retarget/trajectory_retarget.hpp"
#include "ik_test_helpers.hpp"
#include "tree_models.hpp"

using hudor::Configuration;
using hudor::test::PlanarHand;
namespace rt = hudor::retarget;

namespace {

// Fingertips of a smooth joint motion at `rate_rad_s` peak speed per joint, sampled at 5 Hz.
rt::FingertipTrajectory<PlanarHand> smooth(double rate_rad_s, int frames, std::vector<Configuration<PlanarHand>>* qs = nullptr) {
  rt::FingertipTrajectory<PlanarHand> t;
  for (int k = 0; k < frames; ++k) {
    const double time = 0.2 * k;
    Configuration<PlanarHand> q;
    for (int j = 0; j < 6; ++j) q[j] = 0.3 * std::sin(rate_rad_s / 0.3 * time + j) + (j == 3 ? 0.5 : j == 5 ? -0.5 : 0.0);
    t.time_s.push_back(time);
    t.targets.push_back(PlanarHand::tip_positions(q));
    if (qs) qs->push_back(q);
  }
  return t;
}

}  // namespace

TEST_CASE("trajectory: a slow reachable motion is tracked within tolerance, every frame velocity-feasible") {
  std::vector<Configuration<PlanarHand>> qs;
  const auto traj = smooth(0.1, 40, &qs);
  const rt::DampedLeastSquaresIk<PlanarHand> ik;
  const auto frames = rt::retarget_trajectory(ik, traj, qs[0]);
  REQUIRE(frames.size() == 40);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    CHECK(frames[k].ik_status == rt::IkStatus::converged);
    CHECK(frames[k].residual_m <= 1e-4);
    CHECK(frames[k].velocity_ok);
    CHECK(frames[k].velocity_ratio <= 1.0);
    CHECK(frames[k].time_s == traj.time_s[k]);
    REQUIRE(hudor::test::within_limits<PlanarHand>(frames[k].q));
    // The residual is recomputed from FK, not copied from the solver.
    CHECK(frames[k].residual_m ==
          Approx((PlanarHand::tip_positions(frames[k].q) - traj.targets[k]).colwise().norm().maxCoeff()).margin(1e-15));
  }
}

TEST_CASE("trajectory: a step faster than the velocity limits is flagged, not clamped") {
  auto traj = smooth(0.3, 10);
  // Frame 5 jumps: the tips of a configuration 1 rad away on the shoulder, 0.2 s later (5 rad/s > 1).
  Configuration<PlanarHand> far = Configuration<PlanarHand>::Zero();
  far[0] = 1.0;
  traj.targets[5] = PlanarHand::tip_positions(far);
  const rt::DampedLeastSquaresIk<PlanarHand> ik;
  const auto frames = rt::retarget_trajectory(ik, traj, Configuration<PlanarHand>::Zero());
  CHECK_FALSE(frames[5].velocity_ok);
  CHECK(frames[5].velocity_ratio > 1.0);
  CHECK(frames[5].limiting_joint >= 0);
  CHECK_FALSE(frames[5].velocity_enforced);
  // Not clamped: the flagged frame still reaches its target.
  CHECK(frames[5].residual_m <= 1e-4);
}

TEST_CASE("trajectory: with enforcement a flagged frame stays in the velocity box and stays flagged") {
  auto traj = smooth(0.3, 10);
  Configuration<PlanarHand> far = Configuration<PlanarHand>::Zero();
  far[0] = 1.0;
  traj.targets[5] = PlanarHand::tip_positions(far);
  const rt::DampedLeastSquaresIk<PlanarHand> ik;
  rt::RetargetOptions options;
  options.enforce_velocity_limits = true;
  const auto frames = rt::retarget_trajectory(ik, traj, Configuration<PlanarHand>::Zero(), options);
  CHECK_FALSE(frames[5].velocity_ok);
  CHECK(frames[5].velocity_enforced);
  const double dt = traj.time_s[5] - traj.time_s[4];
  for (int j = 0; j < 6; ++j)
    CHECK(std::abs(frames[5].q[j] - frames[4].q[j]) <= PlanarHand::velocity_limits[j] * dt * (1 + 1e-12));
  CHECK(frames[5].residual_m > 1e-3);  // the cost of staying in the box is visible
}

TEST_CASE("trajectory: frames are warm-started, so the solution follows the motion without branch jumps") {
  std::vector<Configuration<PlanarHand>> qs;
  const auto traj = smooth(0.1, 40, &qs);
  const rt::DampedLeastSquaresIk<PlanarHand> ik;
  const auto frames = rt::retarget_trajectory(ik, traj, qs[0]);
  // The solution follows the motion instead of jumping between IK branches.
  // At 0.1 rad/s and 5 Hz a joint moves 0.02 rad per frame; the IK may redistribute it over the
  // joints (hand priority), but a jump to another branch would move them by radians.
  for (std::size_t k = 1; k < frames.size(); ++k) CHECK((frames[k].q - frames[k - 1].q).norm() < 0.15);
}

TEST_CASE("trajectory: bad input throws naming the field and the value") {
  const rt::DampedLeastSquaresIk<PlanarHand> ik;
  auto traj = smooth(0.3, 5);
  traj.time_s[3] = traj.time_s[2];
  CHECK_THROWS_WITH(rt::retarget_trajectory(ik, traj, Configuration<PlanarHand>::Zero()),
                    Catch::Contains("time_s[3]") && Catch::Contains("does not follow"));
  traj = smooth(0.3, 5);
  traj.targets[2](1, 0) = std::nan("");
  CHECK_THROWS_WITH(rt::retarget_trajectory(ik, traj, Configuration<PlanarHand>::Zero()),
                    Catch::Contains("targets[2]"));
  traj = smooth(0.3, 5);
  traj.targets.pop_back();
  CHECK_THROWS_AS(rt::retarget_trajectory(ik, traj, Configuration<PlanarHand>::Zero()), rt::RetargetError);
  CHECK_THROWS_AS(rt::retarget_trajectory(ik, rt::FingertipTrajectory<PlanarHand>{}, Configuration<PlanarHand>::Zero()),
                  rt::RetargetError);
}
