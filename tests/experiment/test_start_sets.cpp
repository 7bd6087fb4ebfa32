// The three start sets (experiment/start_sets.hpp): disjoint seed ranges, each seed classified into
// the set it came from, the retired evaluation and gap seeds in none. That hudor-train (its
// validation included) and hudor-gap draw no test start is checked on the apps' own logs in
// tests/apps/test_train_eval.cpp and test_gap.cpp.

#include <cstdint>

#include <catch2/catch.hpp>

#include "hudor/core/arguments.hpp"
#include "hudor/experiment/start_sets.hpp"

namespace ex = hudor::experiment;

TEST_CASE("the train, dev and test seed ranges are disjoint") {
  constexpr std::uint64_t dev_end = ex::k_dev_seed + ex::k_starts_per_set, test_end = ex::k_test_seed + ex::k_starts_per_set;
  // dev and test: two intervals that do not overlap, both below the train set's bit.
  STATIC_REQUIRE((dev_end <= ex::k_test_seed || test_end <= ex::k_dev_seed));
  STATIC_REQUIRE(dev_end <= ex::k_train_seed_bit);
  STATIC_REQUIRE(test_end <= ex::k_train_seed_bit);
  // Every seed of the two intervals is classified into its own set, and the ones beside them into none.
  for (std::uint64_t i = 0; i < ex::k_starts_per_set; ++i) {
    CHECK(ex::start_set_of(ex::dev_start(static_cast<int>(i)).seed) == ex::StartSet::dev);
    CHECK(ex::start_set_of(ex::test_start(static_cast<int>(i)).seed) == ex::StartSet::test);
  }
  CHECK_FALSE(ex::start_set_of(ex::k_dev_seed - 1).has_value());
  CHECK_FALSE(ex::start_set_of(dev_end).has_value());
  CHECK_FALSE(ex::start_set_of(ex::k_test_seed - 1).has_value());
  CHECK_FALSE(ex::start_set_of(test_end).has_value());
  // Every training seed has the train bit (it is or-ed in), for any run seed and episode.
  for (std::uint64_t run : {0ULL, 1ULL, 2ULL, 42ULL, 0xFFFFFFFFFFFFFFFFULL})
    for (int episode = 1; episode <= 2000; ++episode) {
      const ex::Start s = ex::train_start(run, episode);
      REQUIRE(s.set == ex::StartSet::train);
      REQUIRE(ex::start_set_of(s.seed) == ex::StartSet::train);
    }
}

TEST_CASE("the evaluation seeds used before the start sets are retired: no set holds them") {
  for (std::uint64_t seed = 1000; seed < 2000; ++seed) CHECK_FALSE(ex::start_set_of(seed).has_value());  // hudor-eval's, 1000..1029 used
  for (std::uint64_t seed = 7000; seed < 8000; ++seed) CHECK_FALSE(ex::start_set_of(seed).has_value());  // hudor-gap's
}

TEST_CASE("a dev or test start past the set's size, or an evaluation start from the train set, is refused") {
  CHECK(ex::dev_start(0).seed == ex::k_dev_seed);
  CHECK(ex::test_start(29).seed == ex::k_test_seed + 29);
  CHECK(ex::test_start(29).index == 29);
  CHECK_THROWS_WITH(ex::test_start(static_cast<int>(ex::k_starts_per_set)), Catch::Contains("test start 1000"));
  CHECK_THROWS_WITH(ex::dev_start(-1), Catch::Contains("dev start -1"));
  CHECK_THROWS(ex::evaluation_start(ex::StartSet::train, 0));
  // hudor-eval --configs and hudor-gap --starts cannot ask for more starts than a set has.
  STATIC_REQUIRE(hudor::SizeBounds::configs <= static_cast<int>(ex::k_starts_per_set));
}

TEST_CASE("the evaluation's set names are parsed and printed alike") {
  CHECK(ex::parse_evaluation_start_set("test") == ex::StartSet::test);
  CHECK(ex::parse_evaluation_start_set("dev") == ex::StartSet::dev);
  CHECK_FALSE(ex::parse_evaluation_start_set("train").has_value());
  CHECK(ex::start_set_name(ex::StartSet::dev) == "dev");
}
