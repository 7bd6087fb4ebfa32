#pragma once
// The three disjoint sets of object starts every experiment draws from (issue 25), each from its
// own seed range; TaskSession::sample_objects draws a start's object poses from its seed.
//  - train: the training episodes' starts, one per episode, the seed hashed from the run's seed
//    and the episode (training_start_seed) with the top bit set: seeds >= 2^63.
//  - dev: every choice anyone makes (masks, limits, policy and learner settings, the kept policy,
//    sweeps, the constant correction): hudor-train's validation, hudor-gap --starts N and
//    hudor-eval --starts dev draw dev starts 0, 1, ..: seeds k_dev_seed + i.
//  - test: the tables only (hudor-eval's default, --starts test): seeds k_test_seed + i. No other
//    code reads them (tests/experiment/test_start_sets.cpp and tests/apps check hudor-train and
//    hudor-gap).
// Retired (read by no code): seeds 1000..1999, the evaluation starts of the results before issue 25
// (several settings were chosen on starts 1000..1029), and 7000..7999, hudor-gap's starts then;
// the validation starts then (seeds 1000000..) are the dev starts now.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "hudor/core/random.hpp"
#include "hudor/experiment/error.hpp"

namespace hudor::experiment {

enum class StartSet { train, dev, test };

/// An object start: its set, its index in the set (the training episode, 1-based; the dev or
/// test start, 0-based) and the seed its object poses are drawn from.
struct Start {
  StartSet set = StartSet::dev;
  std::uint64_t index = 0;
  std::uint64_t seed = 0;
};

/// Starts per dev and test set (hudor-eval --configs and hudor-gap --starts are bounded by it).
inline constexpr std::uint64_t k_starts_per_set = 1000;
/// The dev starts' seeds: k_dev_seed + i, i < k_starts_per_set.
inline constexpr std::uint64_t k_dev_seed = 1000000;
/// The test starts' seeds: k_test_seed + i, i < k_starts_per_set.
inline constexpr std::uint64_t k_test_seed = 5000000;
/// Every training start's seed has this bit set (and no dev or test seed has).
inline constexpr std::uint64_t k_train_seed_bit = 1ULL << 63;

[[nodiscard]] constexpr std::string_view start_set_name(StartSet set) {
  switch (set) {
    case StartSet::train: return "train";
    case StartSet::dev: return "dev";
    case StartSet::test: return "test";
  }
  return "?";
}

/// "dev" or "test" (the sets an evaluation can draw from); nullopt for anything else.
[[nodiscard]] constexpr std::optional<StartSet> parse_evaluation_start_set(std::string_view name) {
  if (name == "dev") return StartSet::dev;
  if (name == "test") return StartSet::test;
  return std::nullopt;
}

/// The seed of training episode `episode` (1-based) of a run with seed `seed`: reproducible, in
/// the train set.
[[nodiscard]] constexpr std::uint64_t training_start_seed(std::uint64_t seed, int episode) {
  return k_train_seed_bit |
         splitmix64_mix(seed * SplitMix64::k_increment + static_cast<std::uint64_t>(episode) * 0xBF58476D1CE4E5B9ULL + 0x94D049BB133111EBULL);
}

/// The start of training episode `episode` (1-based) of the run with seed `run_seed`.
[[nodiscard]] constexpr Start train_start(std::uint64_t run_seed, int episode) {
  return {StartSet::train, static_cast<std::uint64_t>(episode), training_start_seed(run_seed, episode)};
}

/// Dev or test start i (0-based); throws ExperimentError past k_starts_per_set.
[[nodiscard]] inline Start evaluation_start(StartSet set, int i) {
  if (set == StartSet::train) throw ExperimentError("evaluation_start: the train set's starts are the training episodes' (train_start)");
  if (i < 0 || static_cast<std::uint64_t>(i) >= k_starts_per_set)
    throw ExperimentError(std::string(start_set_name(set)) + " start " + std::to_string(i) + ": each set has starts 0.." +
                          std::to_string(k_starts_per_set - 1));
  const std::uint64_t base = set == StartSet::dev ? k_dev_seed : k_test_seed;
  return {set, static_cast<std::uint64_t>(i), base + static_cast<std::uint64_t>(i)};
}
[[nodiscard]] inline Start dev_start(int i) { return evaluation_start(StartSet::dev, i); }
[[nodiscard]] inline Start test_start(int i) { return evaluation_start(StartSet::test, i); }

/// The set a seed belongs to, nullopt for a seed in none (retired or unused).
[[nodiscard]] constexpr std::optional<StartSet> start_set_of(std::uint64_t seed) {
  if ((seed & k_train_seed_bit) != 0) return StartSet::train;
  if (seed >= k_dev_seed && seed < k_dev_seed + k_starts_per_set) return StartSet::dev;
  if (seed >= k_test_seed && seed < k_test_seed + k_starts_per_set) return StartSet::test;
  return std::nullopt;
}

}  // namespace hudor::experiment
