// The re-detecting tracker on a synthetic orange card with known motion: it follows the card,
// marks the frames in which the card cannot be seen unknown (no point visible), and finds the card
// again by its colour prompt where it reappears; the rigid tracker alone stays where it lost it.

#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

#include <catch2/catch.hpp>
#include <opencv2/imgproc.hpp>

#include <hudor/tracking/redetecting_tracker.hpp>
#include <hudor/tracking/video_trackers.hpp>

#include "synthetic_scene.hpp"

using namespace hudor::tracking;
using hudor::test::Box;
using hudor::test::WaveTexture;

namespace {

const HsvRange k_orange = parse_hsv_range("0,120,100:12,255,255");
const Box k_card{60, 90, 180, 150};  // 120 x 60 px in frame 0
constexpr int k_hidden_from = 10, k_hidden_to = 14, k_frames = 25;

// The card's translation in frame t: 2 px/frame to the right, and while hidden it is carried 24 px
// further right and 12 px up (as a hand lifts a card seen edge-on).
Eigen::Vector2d card_shift(int t) {
  Eigen::Vector2d s(2.0 * t, 0.0);
  if (t > k_hidden_to) s += Eigen::Vector2d(24.0, -12.0);
  return s;
}
bool hidden(int t) { return t >= k_hidden_from && t <= k_hidden_to; }

// A textured orange card over a grey textured table (BGR).
cv::Mat render(int t) {
  static const WaveTexture card(3, 14, 1.0), table(9, 14, 0.15);  // a faint table, as in test_trackers.cpp
  cv::Mat frame(240, 320, CV_8UC3);
  const Eigen::Vector2d s = card_shift(t);
  for (int y = 0; y < frame.rows; ++y)
    for (int x = 0; x < frame.cols; ++x) {
      const double u = x - s.x(), v = y - s.y();
      cv::Vec3b& p = frame.at<cv::Vec3b>(y, x);
      if (!hidden(t) && k_card.contains(u, v)) {
        const double r = std::clamp(190.0 + 1.6 * (card(u, v) - 128.0), 105.0, 255.0);  // bright enough for the prompt
        p = cv::Vec3b(cv::saturate_cast<uchar>(0.15 * r), cv::saturate_cast<uchar>(0.45 * r), cv::saturate_cast<uchar>(r));
      } else {
        const auto g = cv::saturate_cast<uchar>(table(x, y));
        p = cv::Vec3b(g, g, g);
      }
    }
  return frame;
}

struct Run {
  PointTracksf tracks;
  std::vector<ObjectFrameState> states;
};

template <class Tracker>
Run run(Tracker tracker, const Eigen::Matrix2Xf& queries) {
  std::vector<cv::Mat> frames;
  for (int t = 0; t < k_frames; ++t) frames.push_back(render(t));
  Run r;
  r.tracks = PointTracksf(k_frames, static_cast<int>(queries.cols()));
  tracker.initialize(frames[0], queries);
  for (int t = 0; t < k_frames; ++t) {
    if (t > 0) tracker.update(frames[static_cast<std::size_t>(t)]);
    r.tracks.frame(t) = tracker.positions();
    r.tracks.visible.row(t) = tracker.visible().transpose();
    if constexpr (requires { tracker.state(); }) r.states.push_back(tracker.state());
  }
  return r;
}

// The distances of frame t's points from where the card carries them (px), sorted.
std::vector<double> errors_px(const PointTracksf& tracks, const Eigen::Matrix2Xf& queries, int t) {
  const Eigen::Vector2f s = card_shift(t).cast<float>();
  const Eigen::VectorXf e = (tracks.frame(t) - (queries.colwise() + s)).colwise().norm().transpose();
  std::vector<double> out(e.data(), e.data() + e.size());
  std::sort(out.begin(), out.end());
  return out;
}

Eigen::Matrix2Xf card_queries() { return hudor::test::lattice_in(k_card, 8, 8); }

RedetectingObjectTracker redetecting() {
  RedetectionOptions o;
  o.prompt = k_orange;
  return RedetectingObjectTracker(o);
}

}  // namespace

TEST_CASE("re-detection: the card is followed while seen, unknown while it cannot be seen, found again where it reappears",
          "[tracking][redetection]") {
  const Eigen::Matrix2Xf queries = card_queries();
  const Run r = run(redetecting(), queries);
  for (int t = 0; t < k_frames; ++t) {
    INFO("frame " << t << ": " << to_string(r.states[static_cast<std::size_t>(t)]));
    if (hidden(t)) {
      CHECK(r.states[static_cast<std::size_t>(t)] == ObjectFrameState::unknown);
      CHECK(r.tracks.visible.row(t).count() == 0);
    } else {
      CHECK(r.states[static_cast<std::size_t>(t)] != ObjectFrameState::unknown);
      CHECK(r.tracks.visible.row(t).count() >= 0.8 * queries.cols());
      const std::vector<double> e = errors_px(r.tracks, queries, t);
      CHECK(e[e.size() / 2] < 0.5);  // median
      CHECK(e.back() < 2.0);
    }
  }
  CHECK(r.states[k_hidden_to + 1] == ObjectFrameState::redetected);
  CHECK(r.states.back() == ObjectFrameState::tracked);  // point tracking resumed after the re-detection
  CHECK(r.tracks.positions.allFinite());
}

TEST_CASE("re-detection: no point is visible where the card is not", "[tracking][redetection]") {
  const Eigen::Matrix2Xf queries = card_queries();
  const Run r = run(redetecting(), queries);
  for (int t = 0; t < k_frames; ++t) {
    const Eigen::Vector2d s = card_shift(t);
    for (int n = 0; n < r.tracks.num_points(); ++n) {
      if (!r.tracks.visible(t, n)) continue;
      const auto p = r.tracks.point(t, n);
      INFO("frame " << t << " point " << n << " at (" << p.x() << ", " << p.y() << ")");
      CHECK_FALSE(hidden(t));
      CHECK(Box{k_card.x0 - 2, k_card.y0 - 2, k_card.x1 + 2, k_card.y1 + 2}.contains(p.x() - s.x(), p.y() - s.y()));
    }
  }
}

TEST_CASE("re-detection: the rigid tracker alone leaves its estimates where it lost the card (its default is unchanged)",
          "[tracking][redetection]") {
  const Eigen::Matrix2Xf queries = card_queries();
  const Run r = run(RigidObjectTracker{}, queries);
  // Once the card is gone it searches only near its last estimates: every point ends 20 px and
  // more from the card, which it never finds again.
  CHECK(errors_px(r.tracks, queries, k_frames - 1).front() > 20.0);
}

TEST_CASE("track_video runs the tracker it is named, and the unknown frames are the hidden ones", "[tracking][redetection]") {
  const Eigen::Matrix2Xf queries = card_queries();
  std::vector<cv::Mat> frames;
  for (int t = 0; t < k_frames; ++t) frames.push_back(render(t));
  VideoTrackingOptions options;
  options.tracker = video_tracker("redetect");
  CHECK_THROWS_WITH(track_video(frames, queries, options), Catch::Contains("colour prompt"));
  options.prompt = k_orange;
  const PointTracksf redetected = track_video(frames, queries, options);
  const Run direct = run(redetecting(), queries);
  CHECK(redetected.positions == direct.tracks.positions);
  CHECK((redetected.visible == direct.tracks.visible).all());
  std::vector<int> hidden_frames;
  for (int t = k_hidden_from; t <= k_hidden_to; ++t) hidden_frames.push_back(t);
  CHECK(unknown_object_frames(redetected) == hidden_frames);
  options.tracker = video_tracker("rigid");
  CHECK(track_video(frames, queries, options).positions == run(RigidObjectTracker{}, queries).tracks.positions);
  options.tracker = video_tracker("lk");
  CHECK(track_video(frames, queries, options).positions == run(LucasKanadeTracker{}, queries).tracks.positions);
  CHECK_THROWS_WITH(video_tracker("cotracker"), Catch::Contains("'cotracker'") && Catch::Contains("rigid, lk, redetect"));
}

TEST_CASE("re-detection: options out of range are refused naming the field", "[tracking][redetection]") {
  RedetectionOptions o;
  o.prompt = k_orange;
  o.max_jump_px = 0;
  CHECK_THROWS_WITH(RedetectingObjectTracker(o), Catch::Contains("max_jump_px"));
  o = RedetectionOptions{};
  o.min_mask_pixels = 0;
  CHECK_THROWS_WITH(RedetectingObjectTracker(o), Catch::Contains("min_mask_pixels"));
}
