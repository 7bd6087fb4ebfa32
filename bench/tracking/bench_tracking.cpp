// Tracking speed: 500 points on 480 x 480 frames, on one core (cv::setNumThreads(1)).
// items_per_second is frames per second. Frames are the tests' analytic moving texture, played
// forwards then backwards so the points are never lost and every frame does the full work.
//
//   hudor-bench-tracking --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

#include <algorithm>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>

#include <hudor/tracking/lucas_kanade.hpp>
#include <hudor/tracking/query_points.hpp>
#include <hudor/tracking/rigid_tracker.hpp>

#include "synthetic_scene.hpp"

namespace {

using hudor::test::Similarity2;
using hudor::test::WaveTexture;

constexpr int k_points = 500;

// The machine is shared: the fastest repetition is the one least disturbed by other work.
double fastest(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }
constexpr int k_side_px = 480;

struct Sequence {
  std::vector<cv::Mat> frames;  // grey, forwards then backwards
  Eigen::Matrix2Xf queries;
};

const Sequence& sequence(bool colour) {
  static Sequence grey_sequence, colour_sequence;
  Sequence& s = colour ? colour_sequence : grey_sequence;
  if (!s.frames.empty()) return s;
  const WaveTexture texture(3);
  std::vector<cv::Mat> forward;
  for (int t = 0; t < 16; ++t) {
    Similarity2 m;
    m.centre_px = {240, 240};
    m.angle_rad = 0.002 * t;
    m.translation_px = {1.7 * t, -0.9 * t};
    cv::Mat grey = hudor::test::render_moving_texture({k_side_px, k_side_px}, texture, m);
    if (colour) {
      cv::Mat bgr;
      cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);  // what a video reader hands over
      forward.push_back(bgr);
    } else {
      forward.push_back(grey);
    }
  }
  s.frames = forward;
  for (int t = static_cast<int>(forward.size()) - 2; t > 0; --t) s.frames.push_back(forward[static_cast<std::size_t>(t)]);
  // 500 points spread by farthest-point sampling over the centre, clear of the border.
  cv::Mat mask = cv::Mat::zeros(k_side_px, k_side_px, CV_8UC1);
  mask(cv::Rect(60, 60, 360, 360)).setTo(255);
  s.queries = hudor::tracking::sampled_query_points(mask, k_points);
  return s;
}

template <class Tracker>
void run(benchmark::State& state, Tracker& tracker, bool colour) {
  cv::setNumThreads(1);
  const Sequence& s = sequence(colour);
  tracker.initialize(s.frames[0], s.queries);
  std::size_t t = 1;
  long visible = 0, frames = 0;
  for (auto _ : state) {
    tracker.update(s.frames[t]);
    visible += tracker.visible().count();
    ++frames;
    t = (t + 1) % s.frames.size();
    if (t == 0) {  // a full loop: start again from the first frame
      state.PauseTiming();
      tracker.initialize(s.frames[0], s.queries);
      t = 1;
      state.ResumeTiming();
    }
  }
  state.SetItemsProcessed(frames);
  state.counters["points"] = k_points;
  state.counters["visible_fraction"] = static_cast<double>(visible) / (static_cast<double>(frames) * k_points);
}

void BM_LucasKanade_500_points_480px(benchmark::State& state) {
  hudor::tracking::LucasKanadeTracker tracker;
  run(state, tracker, state.range(0) != 0);
}
BENCHMARK(BM_LucasKanade_500_points_480px)->ArgName("bgr")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", fastest);

void BM_LucasKanade_forward_backward_only_500_points_480px(benchmark::State& state) {
  hudor::tracking::LucasKanadeOptions options;
  options.min_patch_correlation = -1;  // no patch check: the cost of the check itself
  hudor::tracking::LucasKanadeTracker tracker(options);
  run(state, tracker, false);
}
BENCHMARK(BM_LucasKanade_forward_backward_only_500_points_480px)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", fastest);

void BM_RigidObjectTracker_500_points_480px(benchmark::State& state) {
  hudor::tracking::RigidObjectTracker tracker;
  run(state, tracker, false);
}
BENCHMARK(BM_RigidObjectTracker_500_points_480px)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", fastest);

}  // namespace

BENCHMARK_MAIN();
