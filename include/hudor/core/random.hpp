#pragma once
// The one small, portable, reproducible generator of the library (splitmix64) and its output
// function: the same seed gives the same numbers on every platform and standard library, unlike
// std::uniform_real_distribution. The IK's random restarts and random configurations draw from
// SplitMix64; policy::Rng (xoshiro256**) expands its seed with it; the training runs' per-episode
// start seeds are splitmix64_mix of the run's seed and the episode.

#include <cstdint>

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

}  // namespace hudor
