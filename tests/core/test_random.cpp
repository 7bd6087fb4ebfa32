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

TEST_CASE("the project's normal draws are the same on every platform and standard normal") {
  // Box-Muller on SplitMix64 (no standard-library distribution): these values were printed by
  // glibc's libm; another libm may differ in the last bits of log and cos, hence the 1e-14.
  hudor::SplitMix64 g(0);
  CHECK(hudor::standard_normal(g) == Approx(-1.8839083333524405).epsilon(1e-14));
  CHECK(hudor::standard_normal(g) == Approx(0.22760793546360525).epsilon(1e-14));
  CHECK(hudor::standard_normal(g) == Approx(-0.22143788059715477).epsilon(1e-14));
  CHECK(hudor::standard_normal(g) == Approx(0.083418544195663927).epsilon(1e-14));
  // Two uniforms a draw.
  hudor::SplitMix64 a(3), b(3);
  static_cast<void>(hudor::standard_normal(a));
  static_cast<void>(b.next());
  static_cast<void>(b.next());
  CHECK(a.next() == b.next());
  // Mean 0 and variance 1 (200,000 draws: standard errors 0.0022 and 0.0032).
  hudor::SplitMix64 q(7);
  double sum = 0, sum2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = hudor::normal(q, 2.0, 0.5);
    sum += x;
    sum2 += x * x;
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  CHECK(mean == Approx(2.0).margin(0.5 * 0.01));
  CHECK(var == Approx(0.25).margin(0.25 * 0.015));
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
