#pragma once
// A small, self-contained random number generator (xoshiro256**, seeded by splitmix64) with
// explicit uniform and normal sampling, so a learner's results do not depend on the standard
// library's distributions and its whole state can be written to a checkpoint and read back.

#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "hudor/core/random.hpp"

namespace hudor::policy {

/// xoshiro256** with Box-Muller normals. The state (4 words plus one cached normal) is plain data.
class Rng {
 public:
  /// The complete generator state, as written to checkpoints.
  struct State {
    std::array<std::uint64_t, 4> s{};
    double spare_normal = 0.0;
    std::uint8_t has_spare = 0;
  };

  explicit Rng(std::uint64_t seed = 0) { reseed(seed); }

  /// Restarts the stream from a seed (splitmix64 expands it to the 256-bit state).
  void reseed(std::uint64_t seed) {
    SplitMix64 expand(seed);
    for (auto& w : state_.s) w = expand.next();
    state_.spare_normal = 0.0;
    state_.has_spare = 0;
  }

  /// The next 64 random bits.
  std::uint64_t next_u64() {
    auto& s = state_.s;
    const std::uint64_t result = rotl(s[1] * 5, 7) * 9;
    const std::uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return result;
  }

  /// Uniform on [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }

  /// Uniform on [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

  /// Uniform integer on [0, n), n > 0 (Lemire's multiply-shift; bias below 2^-32 for n < 2^32).
  std::uint64_t below(std::uint64_t n) {
    __extension__ typedef unsigned __int128 U128;
    return static_cast<std::uint64_t>((static_cast<U128>(next_u64()) * n) >> 64);
  }

  /// Standard normal by Box-Muller; the second value of each pair is kept for the next call.
  double normal() {
    if (state_.has_spare != 0) {
      state_.has_spare = 0;
      return state_.spare_normal;
    }
    const double u1 = 1.0 - uniform();  // (0, 1]: log stays finite
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double phi = 2.0 * std::numbers::pi * u2;
    state_.spare_normal = r * std::sin(phi);
    state_.has_spare = 1;
    return r * std::cos(phi);
  }

  [[nodiscard]] const State& state() const { return state_; }
  void set_state(const State& state) { state_ = state; }

  friend bool operator==(const Rng& a, const Rng& b) {
    return a.state_.s == b.state_.s && a.state_.has_spare == b.state_.has_spare &&
           (a.state_.has_spare == 0 || a.state_.spare_normal == b.state_.spare_normal);
  }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  State state_;
};

}  // namespace hudor::policy
