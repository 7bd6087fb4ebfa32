#pragma once
// The one small, portable, reproducible generator of the library (splitmix64), its output
// function and the project's own distributions on it: the same seed gives the same numbers on
// every platform and standard library, unlike std::mt19937_64 with std::uniform_real_distribution
// or std::normal_distribution (whose algorithms each standard library chooses). The IK's random
// restarts and random configurations, the simulator's object starts and headset errors draw from
// SplitMix64; policy::Rng (xoshiro256**) expands its seed with it; the training runs' per-episode
// start seeds are splitmix64_mix of the run's seed and the episode.

#include <cmath>
#include <cstdint>
#include <numbers>

namespace hudor {

/// splitmix64's output function: a bijective mix of 64 bits (Steele, Lea and Flood 2014).
[[nodiscard]] constexpr std::uint64_t splitmix64_mix(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

/// The splitmix64 generator: a 64-bit counter advanced by the golden-ratio increment, mixed.
class SplitMix64 {
 public:
  static constexpr std::uint64_t k_increment = 0x9E3779B97F4A7C15ULL;

  explicit constexpr SplitMix64(std::uint64_t seed) : state_(seed) {}

  constexpr std::uint64_t next() { return splitmix64_mix(state_ += k_increment); }

  /// Uniform in [0, 1) with 53 random bits.
  constexpr double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

  /// Uniform in [lo, hi).
  constexpr double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

 private:
  std::uint64_t state_;
};

/// A standard normal draw from g by the Box-Muller transform (two uniforms per draw; the pair's
/// second value is not kept, so every draw advances g by two). The uniforms are exact on every
/// platform; the result goes through std::log, std::sqrt and std::cos, which IEEE 754 fixes for
/// sqrt and glibc, libc++'s platforms and MSVC compute to within an ulp for the others.
[[nodiscard]] inline double standard_normal(SplitMix64& g) {
  const double u1 = 1.0 - g.uniform();  // (0, 1]: the log stays finite
  const double u2 = g.uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

/// A normal draw with mean `mean` and standard deviation `sigma` (standard_normal scaled).
[[nodiscard]] inline double normal(SplitMix64& g, double mean, double sigma) { return mean + sigma * standard_normal(g); }

}  // namespace hudor
