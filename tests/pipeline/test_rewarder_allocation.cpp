// EpisodeRewarder's HuDOR and Point-OT scoring allocates nothing once it has scored an episode as
// long: Eigen's allocations are made assertion failures (EIGEN_RUNTIME_NO_MALLOC), every other
// heap allocation is counted with a replaced global operator new.

#define EIGEN_RUNTIME_NO_MALLOC

#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <opencv2/core.hpp>

#include "allocation_counter.hpp"
#include "hudor/pipeline/rewarders.hpp"


namespace {

namespace pl = hudor::pipeline;
using hudor::tracking::PointTracksf;

// Point n of frame t at a grid position + velocity * t, some points hidden in later frames.
PointTracksf moving_tracks(int frames, int points, Eigen::Vector2f velocity) {
  PointTracksf tracks(frames, points);
  for (int t = 0; t < frames; ++t)
    for (int n = 0; n < points; ++n) {
      tracks.point(t, n) = Eigen::Vector2f(50.0f + 7.0f * static_cast<float>(n % 8), 60.0f + 5.0f * static_cast<float>(n / 8)) +
                           velocity * static_cast<float>(t);
      tracks.visible(t, n) = t < 2 || n % 3 != 0;
    }
  return tracks;
}

}  // namespace

TEST_CASE("EpisodeRewarder scores HuDOR and Point-OT episodes without allocating once it has scored one as long") {
  const int frames = 20, points = 64;
  pl::HumanReference human;
  human.tracks = moving_tracks(frames, points, Eigen::Vector2f(4.0f, 1.0f));
  human.width_px = human.height_px = 240;
  const PointTracksf robot = moving_tracks(frames, points, Eigen::Vector2f(2.0f, 2.0f));
  const std::vector<cv::Mat> no_frames;
  for (const pl::RewardKind kind : {pl::RewardKind::hudor, pl::RewardKind::point_ot}) {
    INFO(pl::reward_name(kind));
    for (const bool occluded : {true, false}) {
      INFO("use_occluded_estimates " << occluded);
      pl::RewardSettings settings;
      settings.points.use_occluded_estimates = occluded;
      const pl::EpisodeRewarder rewarder(kind, human, settings);
      const std::string what = "episode";
      Eigen::VectorXd first, again;
      rewarder.raw_rewards({&no_frames, &robot}, what, first);
      again.resize(frames);
      const auto score = [&] {
        Eigen::internal::set_is_malloc_allowed(false);
        rewarder.raw_rewards({&no_frames, &robot}, what, again);
        Eigen::internal::set_is_malloc_allowed(true);
      };
#ifdef HUDOR_COUNT_ALLOCATIONS
      CHECK(hudor::test::allocations::during(score) == 0);
#else
      score();
#endif
      CHECK(again == first);
      CHECK(first.maxCoeff() <= 0.0);
      CHECK(first.minCoeff() < 0.0);
    }
  }
}
