// Student's t distribution (core/statistics.hpp) against published table values (the quantiles of
// any statistics table, e.g. NIST/SEMATECH's e-Handbook, section 1.3.6.7.2, to 3 decimals) and
// closed forms (df = 1: Cauchy, df = 2: t / sqrt(2 + t^2)), and the paired test on hand-worked data.

#include <cmath>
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
