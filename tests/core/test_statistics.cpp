// Student's t distribution (core/statistics.hpp) against published table values (the quantiles of
// any statistics table, e.g. NIST/SEMATECH's e-Handbook, section 1.3.6.7.2, to 3 decimals) and
// closed forms (df = 1: Cauchy, df = 2: t / sqrt(2 + t^2)), the paired test on hand-worked data, and
// the Wilson interval against its score equation and published values.

#include <array>
#include <cmath>
#include <utility>
#include <vector>

#include <catch2/catch.hpp>

#include "hudor/core/statistics.hpp"

TEST_CASE("Student's t CDF matches the closed forms at 1 and 2 degrees of freedom") {
  for (const double t : {-7.5, -2.0, -0.3, 0.0, 0.4, 1.7, 12.0}) {
    INFO("t = " << t);
    CHECK(hudor::student_t_cdf(t, 1.0) == Approx(0.5 + std::atan(t) / M_PI).margin(1e-12));
    CHECK(hudor::student_t_cdf(t, 2.0) == Approx(0.5 + t / (2.0 * std::sqrt(2.0 + t * t))).margin(1e-12));
  }
  CHECK(hudor::student_t_cdf(INFINITY, 5.0) == 1.0);
  CHECK(hudor::student_t_cdf(-INFINITY, 5.0) == 0.0);
}

TEST_CASE("Student's t quantiles match the published table") {
  struct Row {
    double p, df, t;
  };
  for (const Row& r : {Row{0.95, 1, 6.314}, Row{0.95, 4, 2.132}, Row{0.95, 9, 1.833}, Row{0.95, 19, 1.729}, Row{0.95, 29, 1.699},
                       Row{0.975, 4, 2.776}, Row{0.975, 9, 2.262}, Row{0.99, 9, 2.821}, Row{0.95, 100, 1.660}}) {
    INFO("p = " << r.p << ", df = " << r.df);
    CHECK(hudor::student_t_quantile(r.p, r.df) == Approx(r.t).margin(5e-4));
    CHECK(hudor::student_t_quantile(1.0 - r.p, r.df) == Approx(-r.t).margin(5e-4));
  }
  CHECK(hudor::student_t_quantile(0.5, 7.0) == Approx(0.0).margin(1e-10));
  CHECK_THROWS_WITH(hudor::student_t_quantile(1.0, 3.0), Catch::Contains("p = 1"));
  CHECK_THROWS_WITH(hudor::student_t_cdf(0.0, 0.0), Catch::Contains("df = 0"));
}

TEST_CASE("the paired t test: a consistent small gain is significant, a larger noisy one is not") {
  // Differences 1, 2, 3, 4: mean 2.5, sd sqrt(5/3), t = 2.5 / (sd / 2) = 3.873 > t(0.95, 3) = 2.353.
  const hudor::PairedTTest consistent = hudor::paired_t_test_greater({2, 4, 6, 8}, {1, 2, 3, 4}, 0.95);
  CHECK(consistent.mean_difference == Approx(2.5));
  CHECK(consistent.t == Approx(2.5 / (std::sqrt(5.0 / 3.0) / 2.0)));
  CHECK(consistent.critical_t == Approx(2.353).margin(5e-4));
  CHECK(consistent.significant);
  // Differences 9, -6, 8, -5: mean 1.5, t = 0.4 below the quantile.
  const hudor::PairedTTest noisy = hudor::paired_t_test_greater({10, -5, 9, -4}, {1, 1, 1, 1}, 0.95);
  CHECK(noisy.mean_difference == Approx(1.5));
  CHECK_FALSE(noisy.significant);
  // Equal differences: no spread, the sign decides.
  CHECK(hudor::paired_t_test_greater({2, 3}, {1, 2}, 0.95).significant);
  CHECK_FALSE(hudor::paired_t_test_greater({1, 2}, {1, 2}, 0.95).significant);
  CHECK_THROWS_WITH(hudor::paired_t_test_greater({1, 2, 3}, {1, 2}, 0.95), Catch::Contains("3 and 2 samples"));
}

TEST_CASE("the Wilson interval solves its score equation and matches published values") {
  // 0 of 10: [0, z^2 / (n + z^2)] = [0, 0.2775]; 7 of 10: [0.3968, 0.8922] (worked by hand); Newcombe
  // (1998, Stat. Med. 17, table II, method 3): 0 of 20 [0, 0.1611], 1 of 29 [0.0061, 0.1718].
  const auto none = hudor::wilson_interval(0, 10);
  CHECK(none[0] == Approx(0.0).margin(1e-15));
  CHECK(none[1] == Approx(0.27753).margin(1e-5));
  const auto seven = hudor::wilson_interval(7, 10);
  CHECK(seven[0] == Approx(0.3968).margin(1e-4));
  CHECK(seven[1] == Approx(0.8922).margin(1e-4));
  CHECK(hudor::wilson_interval(0, 20)[1] == Approx(0.1611).margin(1e-4));
  CHECK(hudor::wilson_interval(1, 29)[0] == Approx(0.0061).margin(1e-4));
  CHECK(hudor::wilson_interval(1, 29)[1] == Approx(0.1718).margin(1e-4));
  // Both ends of k of n satisfy (k/n - p)^2 = z^2 p (1 - p) / n.
  const double z = 1.959963984540054;
  for (const auto& [k, n] : {std::pair<long, long>{1, 2}, {18, 30}, {29, 30}, {3, 7}}) {
    const auto ci = hudor::wilson_interval(k, n);
    for (const double p : ci) {
      const double phat = static_cast<double>(k) / static_cast<double>(n);
      CHECK((phat - p) * (phat - p) == Approx(z * z * p * (1 - p) / static_cast<double>(n)).margin(1e-12));
    }
    CHECK(ci[0] < static_cast<double>(k) / static_cast<double>(n));
    CHECK(ci[1] > static_cast<double>(k) / static_cast<double>(n));
  }
  // No trials: the whole range.
  CHECK(hudor::wilson_interval(0, 0) == std::array<double, 2>{0.0, 1.0});
}
