// Trackers on synthetic frames whose motion is known exactly.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <vector>

#include <catch2/catch.hpp>

#include <hudor/tracking/lucas_kanade.hpp>
#include <hudor/tracking/point_tracker.hpp>
#include <hudor/tracking/rigid_tracker.hpp>
#include <hudor/tracking/tracks_file.hpp>

#include "synthetic_scene.hpp"

using namespace hudor::tracking;
using hudor::test::Box;
using hudor::test::Similarity2;
using hudor::test::WaveTexture;

namespace {

double median(std::vector<double> values) {
  REQUIRE(!values.empty());
  std::nth_element(values.begin(), values.begin() + static_cast<long>(values.size() / 2), values.end());
  return values[values.size() / 2];
}

Eigen::Vector2f truth(const Similarity2& motion, const Eigen::Matrix2Xf& queries, Eigen::Index n) {
  return motion.apply(queries.col(n).cast<double>()).cast<float>();
}

// The card-like scene: a 120 x 80 textured object over a faint static background.
struct ObjectScene {
  cv::Size size{240, 200};
  WaveTexture object{7}, background{11, 14, 0.35};
  Box box{50, 50, 170, 130};

  [[nodiscard]] Similarity2 motion(int t) const {
    Similarity2 m;
    m.centre_px = {110, 90};
    m.angle_rad = 0.004 * t;
    m.translation_px = {0.9 * t, -0.4 * t};
    return m;
  }
  [[nodiscard]] cv::Mat frame(int t, const std::vector<Box>& occluders = {}) const {
    return hudor::test::render_object_scene(size, object, box, background, motion(t), occluders);
  }
};

}  // namespace

TEST_CASE("Lucas-Kanade follows a sub-pixel moving texture to a median error under 0.1 px", "[tracking][lk]") {
  const cv::Size size(240, 240);
  const WaveTexture texture(3);
  const Eigen::Matrix2Xf queries = hudor::test::lattice_in({0, 0, 240, 240}, 40, 16);
  std::vector<cv::Mat> frames;
  std::vector<Similarity2> motions;
  for (int t = 0; t < 20; ++t) {
    Similarity2 m;
    m.centre_px = {120, 120};
    m.translation_px = {0.37 * t, -0.23 * t};  // never a whole pixel per frame
    motions.push_back(m);
    frames.push_back(hudor::test::render_moving_texture(size, texture, m));
  }
  LucasKanadeTracker tracker;
  const PointTracksf tracks = track_frames(tracker, std::span<const cv::Mat>(frames), queries);
  std::vector<double> errors;
  for (int t = 1; t < tracks.num_frames(); ++t)
    for (int n = 0; n < tracks.num_points(); ++n) {
      REQUIRE(tracks.visible(t, n));
      errors.push_back((tracks.point(t, n) - truth(motions[static_cast<std::size_t>(t)], queries, n)).norm());
    }
  const double median_error_px = median(errors);
  INFO("median error " << median_error_px << " px over " << errors.size() << " point-frames");
  CHECK(median_error_px < 0.1);
}

TEST_CASE("forward-backward check marks a point invisible when its patch is replaced, and it stays lost",
          "[tracking][lk]") {
  const cv::Size size(200, 200);
  const WaveTexture texture(5), other(99);
  const Eigen::Matrix2Xf queries = hudor::test::lattice_in({0, 0, 200, 200}, 40, 20);
  // In frames 4 to 6 the square [70, 130)^2 shows another texture; from frame 7 the first again.
  LucasKanadeTracker tracker;
  std::vector<int> inside_replaced;
  for (Eigen::Index n = 0; n < queries.cols(); ++n)  // points whose whole window is replaced
    if (std::abs(queries(0, n) - 100) <= 20 && std::abs(queries(1, n) - 100) <= 20) inside_replaced.push_back(static_cast<int>(n));
  REQUIRE(inside_replaced.size() >= 4);
  for (int t = 0; t < 10; ++t) {
    Similarity2 m;
    m.translation_px = {0.5 * t, 0.0};
    cv::Mat frame = hudor::test::render_moving_texture(size, texture, m);
    if (t >= 4 && t <= 6)
      hudor::test::render_moving_texture(size, other, m)(cv::Rect(70, 70, 60, 60)).copyTo(frame(cv::Rect(70, 70, 60, 60)));
    if (t == 0)
      tracker.initialize(frame, queries);
    else
      tracker.update(frame);
    if (t == 3) CHECK(tracker.visible().all());
    if (t >= 4) {
      for (const int n : inside_replaced) CHECK_FALSE(tracker.visible()(n));
    }
  }
  // Points far from the replaced patch are still followed.
  int far_visible = 0, far = 0;
  for (Eigen::Index n = 0; n < queries.cols(); ++n) {
    if (std::abs(queries(0, n) - 100) < 50 && std::abs(queries(1, n) - 100) < 50) continue;
    ++far;
    far_visible += tracker.visible()(n) ? 1 : 0;
  }
  CHECK(far_visible == far);
}

TEST_CASE("rigid tracker carries occluded points with the object's motion and re-acquires them",
          "[tracking][rigid]") {
  const ObjectScene scene;
  const Eigen::Matrix2Xf queries = hudor::test::lattice_in(scene.box, 8, 8);
  // A dark occluder over the object's left part in frames 5 to 12, gone from frame 13.
  const Box occluder{30, 30, 100, 150};
  RigidObjectTracker tracker;
  tracker.initialize(scene.frame(0), queries);
  std::vector<double> carried_errors, visible_errors;
  for (int t = 1; t <= 20; ++t) {
    const bool covered = t >= 5 && t <= 12;
    tracker.update(scene.frame(t, covered ? std::vector<Box>{occluder} : std::vector<Box>{}));
    REQUIRE(tracker.status() == RigidTrackStatus::tracking);
    const Similarity2 m = scene.motion(t);
    for (Eigen::Index n = 0; n < queries.cols(); ++n) {
      const Eigen::Vector2f p = truth(m, queries, n);
      const double error_px = (tracker.positions().col(n) - p).norm();
      if (covered && occluder.contains(p.x(), p.y())) {
        INFO("frame " << t << " point " << n);
        CHECK_FALSE(tracker.visible()(n));
        carried_errors.push_back(error_px);
      } else if (tracker.visible()(n)) {
        visible_errors.push_back(error_px);
      }
    }
    if (t >= 14) {
      INFO("frame " << t);
      CHECK(tracker.visible().count() >= static_cast<long>(0.95 * queries.cols()));  // re-acquired
    }
  }
  REQUIRE(carried_errors.size() > 300);
  CHECK(*std::max_element(carried_errors.begin(), carried_errors.end()) < 1.0);  // carried by the motion
  CHECK(median(carried_errors) < 0.3);
  // Measured points: patches on the object's rim and beside the occluder's edge also see what
  // does not move with the object, so a few err by up to about 2 px before RANSAC drops them.
  CHECK(median(visible_errors) < 0.2);
  std::sort(visible_errors.begin(), visible_errors.end());
  CHECK(visible_errors[visible_errors.size() * 95 / 100] < 1.0);
  CHECK(visible_errors.back() < 2.5);
}

TEST_CASE("rigid tracker reports too few points in the visibility, never made-up positions",
          "[tracking][rigid]") {
  const ObjectScene scene;
  const Eigen::Matrix2Xf queries = hudor::test::lattice_in(scene.box, 8, 8);
  const Box everything{0, 0, 240, 200};
  RigidObjectTracker tracker;
  tracker.initialize(scene.frame(0), queries);
  tracker.update(scene.frame(1));
  REQUIRE(tracker.status() == RigidTrackStatus::tracking);
  const Eigen::Matrix2Xf before = tracker.positions();
  tracker.update(scene.frame(2, {everything}));
  CHECK(tracker.status() == RigidTrackStatus::too_few_points);
  CHECK_FALSE(tracker.visible().any());
  CHECK(tracker.positions().allFinite());
  CHECK((tracker.positions() - before).cwiseAbs().maxCoeff() == 0.0f);  // the last estimates, kept
}

TEST_CASE("rigid tracker recovers when an object uncovered in place is seen again", "[tracking][rigid]") {
  const ObjectScene scene;
  const Eigen::Matrix2Xf queries = hudor::test::lattice_in(scene.box, 8, 8);
  RigidObjectTracker tracker;
  tracker.initialize(scene.frame(0), queries);
  tracker.update(scene.frame(0, {{0, 0, 240, 200}}));
  REQUIRE(tracker.status() == RigidTrackStatus::too_few_points);
  tracker.update(scene.frame(0));
  CHECK(tracker.status() == RigidTrackStatus::tracking);
  CHECK(tracker.visible().count() >= static_cast<long>(0.95 * queries.cols()));
  CHECK((tracker.positions() - queries).cwiseAbs().maxCoeff() < 0.5f);
}

TEST_CASE("homography model follows a similarity motion too", "[tracking][rigid]") {
  const ObjectScene scene;
  const Eigen::Matrix2Xf queries = hudor::test::lattice_in(scene.box, 8, 8);
  RigidTrackerOptions options;
  options.motion_model = MotionModel::homography;
  RigidObjectTracker tracker(options);
  tracker.initialize(scene.frame(0), queries);
  for (int t = 1; t <= 8; ++t) tracker.update(scene.frame(t));
  REQUIRE(tracker.status() == RigidTrackStatus::tracking);
  std::vector<double> errors;
  for (Eigen::Index n = 0; n < queries.cols(); ++n)
    errors.push_back((tracker.positions().col(n) - truth(scene.motion(8), queries, n)).norm());
  CHECK(*std::max_element(errors.begin(), errors.end()) < 1.0);
  CHECK(median(errors) < 0.2);
}

TEST_CASE("trackers reject query points outside the frame and frames of another size", "[tracking][errors]") {
  const cv::Mat frame(100, 120, CV_8UC1, cv::Scalar(100));
  Eigen::Matrix2Xf queries(2, 1);
  queries << 130, 10;
  LucasKanadeTracker lk;
  CHECK_THROWS_WITH(lk.initialize(frame, queries), Catch::Contains("query point 0") && Catch::Contains("outside"));
  queries << 10, 10;
  lk.initialize(frame, queries);
  CHECK_THROWS_WITH(lk.update(cv::Mat(100, 100, CV_8UC1)), Catch::Contains("100x100") && Catch::Contains("120x100"));
  queries << std::nanf(""), 10;
  RigidObjectTracker rigid;
  CHECK_THROWS_AS(rigid.initialize(frame, queries), TrackingError);
  CHECK_THROWS_WITH(rigid.initialize(frame, Eigen::Matrix2Xf(2, 0)), Catch::Contains("N = 0"));
}

TEST_CASE("tracker options out of range are refused, naming the field", "[tracking][errors]") {
  LucasKanadeOptions lk;
  lk.window_px = 1;
  CHECK_THROWS_WITH(LucasKanadeTracker(lk), Catch::Contains("window_px"));
  RigidTrackerOptions rigid;
  rigid.min_points = 1;
  CHECK_THROWS_WITH(RigidObjectTracker(rigid), Catch::Contains("min_points"));
  rigid = {};
  rigid.lucas_kanade.forward_backward_limit_px = 0;
  CHECK_THROWS_WITH(RigidObjectTracker(rigid), Catch::Contains("forward_backward_limit_px"));
}

TEST_CASE("tracks-file tracker serves the precomputed tracks frame by frame", "[tracking][file]") {
  PointTracksf tracks(3, 2);
  for (int t = 0; t < 3; ++t)
    for (int n = 0; n < 2; ++n) tracks.point(t, n) << 10.0f * t + n, 5.0f * n;
  tracks.visible(2, 1) = false;
  TracksFileTracker tracker(tracks);
  const std::vector<int> frames{0, 1, 2};
  const PointTracksf served = track_frames(tracker, std::span<const int>(frames), Eigen::Matrix2Xf(2, 0));
  CHECK(served.positions == tracks.positions);
  CHECK((served.visible == tracks.visible).all());
  CHECK_THROWS_WITH(tracker.update(3), Catch::Contains("frame 3"));
  CHECK_THROWS_WITH(tracker.initialize(0, Eigen::Matrix2Xf(2, 5)), Catch::Contains("5 query points"));
}

TEST_CASE("tracks-file tracker reads CoTracker-shaped tracks with their visibility", "[tracking][file]") {
  PointTracksf tracks(4, 3);
  for (int t = 0; t < 4; ++t)
    for (int n = 0; n < 3; ++n) tracks.point(t, n) << 1.5f * t, 2.0f * n + 0.25f;
  tracks.visible(3, 0) = false;
  const auto file = std::filesystem::temp_directory_path() / "hudor_test_tracks_file.npy";
  write_tracks(file, tracks);
  TracksFileTracker tracker = TracksFileTracker::from_file(file);
  tracker.initialize(3, Eigen::Matrix2Xf(2, 0));
  CHECK(tracker.positions() == tracks.frame(3));
  CHECK_FALSE(tracker.visible()(0));
  CHECK(tracker.visible()(1));
  std::filesystem::remove(file);
  std::filesystem::remove(visibility_path(file));
  CHECK_THROWS_AS(TracksFileTracker::from_file(file), TrackingError);
}

TEST_CASE("tracks-file tracker refuses empty tracks", "[tracking][file]") {
  CHECK_THROWS_WITH(TracksFileTracker(PointTracksf(0, 0)), Catch::Contains("empty"));
}
