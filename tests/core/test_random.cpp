// The one generator (core/random.hpp) against splitmix64's published reference output, and the
// generators built on it: policy::Rng's seeding and the random configurations, bit for bit as
// before they shared it (the values were printed by the code before the change).

#include <cmath>
#include <cstdint>

#include <catch2/catch.hpp>

#include "hudor/core/random.hpp"
#include "hudor/kinematics/configuration.hpp"
#include "hudor/policy/rng.hpp"
#include "hudor/robots/kinova_j2n6s300.hpp"

TEST_CASE("SplitMix64 gives splitmix64's reference output and uniforms in [lo, hi)") {
  hudor::SplitMix64 rng(0);  // Vigna's splitmix64.c from seed 0
  CHECK(rng.next() == 0xE220A8397B1DCDAFULL);
  CHECK(rng.next() == 0x6E789E6AA1B965F4ULL);
  CHECK(rng.next() == 0x06C45D188009454FULL);
  static_assert(hudor::SplitMix64(0).next() == 0xE220A8397B1DCDAFULL, "usable at compile time");
  hudor::SplitMix64 u(9);
  for (int i = 0; i < 1000; ++i) {
    const double x = u.uniform(-2.0, 3.0);
    CHECK(x >= -2.0);
    CHECK(x < 3.0);
  }
}

TEST_CASE("policy::Rng expands its seed with SplitMix64 as it did with its own copy") {
  hudor::policy::Rng rng(42);
  CHECK(rng.next_u64() == 1546998764402558742ULL);
}

TEST_CASE("mid_limits is 0 on continuous joints and the middle of the range elsewhere") {
  using Arm = hudor::robots::KinovaJ2n6s300;
  const auto q = hudor::mid_limits<Arm, float>();
  for (int j = 0; j < Arm::dof; ++j) {
    if (Arm::joint_types[j] == hudor::JointType::continuous) CHECK(q[j] == 0.0f);
    else CHECK(q[j] == Approx(0.5 * (Arm::lower_limits[j] + Arm::upper_limits[j])));
  }
  // Random configurations within given bounds, the unbounded joints in [-pi, pi).
  hudor::SplitMix64 rng(5);
  auto lower = hudor::lower_limits<Arm>(), upper = hudor::upper_limits<Arm>();
  lower[1] = upper[1] = 1.25;  // a joint pinned by its bounds
  for (int n = 0; n < 200; ++n) {
    const auto r = hudor::random_configuration<Arm>(lower, upper, rng);
    CHECK(r[1] == 1.25);
    CHECK(std::abs(r[0]) <= 3.14159266);
    CHECK(hudor::within_limits<Arm>(r));
  }
}
