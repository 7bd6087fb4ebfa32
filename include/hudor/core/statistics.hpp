#pragma once
// Small statistics the experiments need, with no dependency: Student's t distribution (its CDF
// through the regularised incomplete beta function, and its quantile by bisection on the CDF), the
// one-sided paired t test built on them, and the Wilson score interval of a success count (the
// evaluation rows' successes_ci95). Tested against published table values.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace hudor {

namespace internal {

/// The continued fraction of the regularised incomplete beta function (Lentz's method; converges
/// fast for x < (a + 1) / (a + b + 2)).
inline double incomplete_beta_fraction(double a, double b, double x) {
  constexpr double tiny = 1e-300, eps = 1e-15;
  double c = 1.0, d = 1.0 - (a + b) * x / (a + 1.0);
  if (std::fabs(d) < tiny) d = tiny;
  d = 1.0 / d;
  double h = d;
  for (int m = 1; m <= 500; ++m) {
    const double m2 = 2.0 * m;
    double aa = m * (b - m) * x / ((a + m2 - 1.0) * (a + m2));
    d = 1.0 + aa * d;
    if (std::fabs(d) < tiny) d = tiny;
    c = 1.0 + aa / c;
    if (std::fabs(c) < tiny) c = tiny;
    d = 1.0 / d;
    h *= d * c;
    aa = -(a + m) * (a + b + m) * x / ((a + m2) * (a + m2 + 1.0));
    d = 1.0 + aa * d;
    if (std::fabs(d) < tiny) d = tiny;
    c = 1.0 + aa / c;
    if (std::fabs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::fabs(delta - 1.0) < eps) break;
  }
  return h;
}

}  // namespace internal

/// The regularised incomplete beta function I_x(a, b), a, b > 0, x in [0, 1].
[[nodiscard]] inline double regularized_incomplete_beta(double a, double b, double x) {
  if (!(a > 0) || !(b > 0) || !(x >= 0 && x <= 1))
    throw std::invalid_argument("regularized_incomplete_beta: a = " + std::to_string(a) + ", b = " + std::to_string(b) + ", x = " + std::to_string(x) +
                                " (needs a, b > 0 and x in [0, 1])");
  if (x == 0.0 || x == 1.0) return x;
  const double front = std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x));
  if (x < (a + 1.0) / (a + b + 2.0)) return front * internal::incomplete_beta_fraction(a, b, x) / a;
  return 1.0 - front * internal::incomplete_beta_fraction(b, a, 1.0 - x) / b;
}

/// P(T <= t) for Student's t distribution with df > 0 degrees of freedom.
[[nodiscard]] inline double student_t_cdf(double t, double df) {
  if (!(df > 0)) throw std::invalid_argument("student_t_cdf: df = " + std::to_string(df) + " is not positive");
  if (std::isnan(t)) throw std::invalid_argument("student_t_cdf: t is NaN");
  if (std::isinf(t)) return t > 0 ? 1.0 : 0.0;
  // tail = I_x(df/2, 1/2) / 2 with x = df / (df + t^2); near t = 0 x is near 1, where the symmetry
  // I_x(a, b) = 1 - I_(1-x)(b, a) is evaluated with 1 - x = t^2 / (df + t^2) exactly.
  const double a = df / 2.0, b = 0.5, x = df / (df + t * t), y = t * t / (df + t * t);
  const double tail = 0.5 * (x < (a + 1.0) / (a + b + 2.0) ? regularized_incomplete_beta(a, b, x) : 1.0 - regularized_incomplete_beta(b, a, y));
  return t > 0 ? 1.0 - tail : tail;
}

/// The t with P(T <= t) = p, p in (0, 1), df > 0 (bisection to 1e-12 relative).
[[nodiscard]] inline double student_t_quantile(double p, double df) {
  if (!(p > 0 && p < 1)) throw std::invalid_argument("student_t_quantile: p = " + std::to_string(p) + " is not in (0, 1)");
  if (!(df > 0)) throw std::invalid_argument("student_t_quantile: df = " + std::to_string(df) + " is not positive");
  double lo = -1.0, hi = 1.0;
  while (student_t_cdf(lo, df) > p) lo *= 2.0;
  while (student_t_cdf(hi, df) < p) hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * std::max(1.0, std::fabs(hi)); ++i) {
    const double mid = 0.5 * (lo + hi);
    (student_t_cdf(mid, df) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

/// The one-sided paired t test of "a's mean exceeds b's" over paired samples a_i, b_i (n >= 2):
/// the mean difference, its t statistic and whether t exceeds Student's quantile at `confidence`
/// with n - 1 degrees of freedom. Differences that are all equal give t = +-inf (or 0 when all 0).
struct PairedTTest {
  double mean_difference = 0;
  double t = 0;
  double critical_t = 0;
  bool significant = false;
};

[[nodiscard]] inline PairedTTest paired_t_test_greater(const std::vector<double>& a, const std::vector<double>& b, double confidence) {
  if (a.size() != b.size() || a.size() < 2)
    throw std::invalid_argument("paired_t_test_greater: " + std::to_string(a.size()) + " and " + std::to_string(b.size()) +
                                " samples (needs the same number, at least 2)");
  if (!(confidence > 0 && confidence < 1)) throw std::invalid_argument("paired_t_test_greater: confidence = " + std::to_string(confidence) + " is not in (0, 1)");
  const auto n = static_cast<double>(a.size());
  double mean = 0;
  for (std::size_t i = 0; i < a.size(); ++i) mean += a[i] - b[i];
  mean /= n;
  double ss = 0;
  for (std::size_t i = 0; i < a.size(); ++i) ss += (a[i] - b[i] - mean) * (a[i] - b[i] - mean);
  const double se = std::sqrt(ss / (n - 1.0) / n);
  PairedTTest r;
  r.mean_difference = mean;
  r.t = se > 0 ? mean / se : (mean > 0 ? INFINITY : (mean < 0 ? -INFINITY : 0.0));
  r.critical_t = student_t_quantile(confidence, n - 1.0);
  r.significant = r.t > r.critical_t;
  return r;
}

/// The Wilson score interval (fractions) of `successes` in `n` trials at z (1.96: 95 %); [0, 1] for n = 0.
[[nodiscard]] inline std::array<double, 2> wilson_interval(long successes, long n, double z = 1.959963984540054) {
  if (n <= 0) return {0.0, 1.0};
  const double p = static_cast<double>(successes) / static_cast<double>(n), nn = static_cast<double>(n), z2 = z * z;
  const double centre = (p + z2 / (2 * nn)) / (1 + z2 / nn);
  const double half = z / (1 + z2 / nn) * std::sqrt(p * (1 - p) / nn + z2 / (4 * nn * nn));
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

}  // namespace hudor
