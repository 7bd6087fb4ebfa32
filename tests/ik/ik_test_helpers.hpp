#pragma once
// Shared by the IK tests: random reachable targets (FK of random configurations) and nearby seeds.

#include <cmath>

#include "hudor/retarget/ik_common.hpp"

namespace hudor::test {

// "Nearby": every joint of the target configuration moved by a uniform offset in
// [-radius_rad, radius_rad], then projected onto the limits.
template <RobotModel Robot>
Configuration<Robot> nearby_seed(const Configuration<Robot>& q, double radius_rad, SplitMix64& rng) {
  Configuration<Robot> seed = q;
  for (int j = 0; j < Robot::dof; ++j) seed[j] += rng.uniform(-radius_rad, radius_rad);
  return retarget::JointBounds<Robot>::from_model().clamp(seed);
}

template <RobotModel Robot>
bool within_limits(const Configuration<Robot>& q) {
  return retarget::JointBounds<Robot>::from_model().contains(q) && q.allFinite();
}

}  // namespace hudor::test
