// Object motion and the object-oriented reward against analytic answers.

// Lets the allocation-free test turn Eigen's heap allocation into an assertion failure.
#define EIGEN_RUNTIME_NO_MALLOC

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "hudor/reward/object_rewards.hpp"

using hudor::reward::Alignment;
using hudor::reward::MotionOptions;
using hudor::reward::MotionStatus;
using hudor::reward::object_motion;
using hudor::reward::object_rewards;
using hudor::reward::RewardError;
using hudor::reward::RewardOptions;
using hudor::tracking::PointTracksd;

namespace {

// A random object in frame 0: N points scattered around (300, 200) px.
Eigen::Matrix2Xd random_object(int points, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 40.0);
  Eigen::Matrix2Xd p(2, points);
  for (int n = 0; n < points; ++n) p.col(n) << 300.0 + normal(rng), 200.0 + 0.5 * normal(rng);
  return p;
}

// Tracks of an object moved rigidly: frame t is rotated by theta(t) about its centroid, then shifted by d(t).
template <class Theta, class Shift>
PointTracksd rigid_tracks(const Eigen::Matrix2Xd& object, int frames, Theta theta, Shift shift) {
  const Eigen::Vector2d c = object.rowwise().mean();
  PointTracksd tracks(frames, static_cast<int>(object.cols()));
  for (int t = 0; t < frames; ++t) {
    const Eigen::Matrix2d rotation = Eigen::Rotation2Dd(theta(t)).toRotationMatrix();
    tracks.frame(t) = (rotation * (object.colwise() - c)).colwise() + (c + shift(t));
  }
  return tracks;
}

Eigen::Vector2d shift_of(int t) { return {3.0 * t, -1.5 * t + 0.1 * t * t}; }

}  // namespace

TEST_CASE("identical trajectories give reward 0") {
  const auto tracks = rigid_tracks(random_object(50, 1), 12, [](int t) { return 0.05 * t; }, shift_of);
  const auto motion = object_motion(tracks);
  RewardOptions options;
  options.rotation = true;
  const Eigen::VectorXd rewards = object_rewards(motion, motion, options);
  REQUIRE(rewards.size() == 12);
  CHECK(rewards.cwiseAbs().maxCoeff() == 0.0);
}

TEST_CASE("a pure translation gives the translation and a zero rotation term") {
  const auto tracks = rigid_tracks(random_object(40, 2), 10, [](int) { return 0.0; }, shift_of);
  const auto motion = object_motion(tracks);
  for (int t = 0; t < 10; ++t) {
    CHECK(motion(0, t) == Approx(shift_of(t).x()).margin(1e-9));
    CHECK(motion(1, t) == Approx(shift_of(t).y()).margin(1e-9));
    CHECK(motion(2, t) == Approx(0.0).margin(1e-8));
  }
}

TEST_CASE("a rigid rotation about the centroid gives -sin(theta) times the mean squared radius") {
  const auto object = random_object(60, 3);
  const double mean_radius2 = (object.colwise() - object.rowwise().mean()).colwise().squaredNorm().mean();
  const auto theta = [](int t) { return 0.3 * t - 0.6; };
  const auto tracks = rigid_tracks(object, 8, theta, [](int) { return Eigen::Vector2d(5.0, 7.0); });
  const auto motion = object_motion(tracks);
  for (int t = 0; t < 8; ++t) {
    const double dtheta = theta(t) - theta(0);
    CHECK(motion(2, t) == Approx(-std::sin(dtheta) * mean_radius2).margin(1e-7));
    CHECK(motion(0, t) == Approx(0.0).margin(1e-9));  // rotating about the centroid does not move it
  }
}

TEST_CASE("permuting the point order leaves motion and reward unchanged") {
  const auto object = random_object(30, 4);
  const auto human = rigid_tracks(object, 9, [](int t) { return 0.02 * t; }, shift_of);
  const auto robot = rigid_tracks(object, 9, [](int t) { return -0.01 * t; }, [](int t) -> Eigen::Vector2d { return 0.8 * shift_of(t); });
  std::vector<int> order(30);
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), std::mt19937(5));
  PointTracksd permuted(9, 30);
  for (int t = 0; t < 9; ++t)
    for (int n = 0; n < 30; ++n) permuted.point(t, n) = robot.point(t, order[static_cast<std::size_t>(n)]);
  const auto human_motion = object_motion(human);
  const Eigen::VectorXd original = object_rewards(human_motion, object_motion(robot));
  const Eigen::VectorXd after = object_rewards(human_motion, object_motion(permuted));
  for (int t = 0; t < 9; ++t) CHECK(after(t) == Approx(original(t)).margin(1e-9));
}

TEST_CASE("the reward is minus the distance between robot and human translations") {
  const auto object = random_object(20, 6);
  const auto human = rigid_tracks(object, 6, [](int) { return 0.0; }, shift_of);
  const auto robot = rigid_tracks(object, 6, [](int) { return 0.0; }, [](int t) { return Eigen::Vector2d(2.0 * t, 0.0); });
  const Eigen::VectorXd rewards = object_rewards(object_motion(human), object_motion(robot));
  for (int t = 0; t < 6; ++t)
    CHECK(rewards(t) == Approx(-(Eigen::Vector2d(2.0 * t, 0.0) - shift_of(t)).norm()).margin(1e-9));
}

TEST_CASE("with rotation the reward includes the rotation term difference") {
  const auto object = random_object(25, 7);
  const auto human = object_motion(rigid_tracks(object, 5, [](int t) { return 0.1 * t; }, shift_of));
  const auto robot = object_motion(rigid_tracks(object, 5, [](int) { return 0.0; }, shift_of));
  RewardOptions options;
  options.rotation = true;
  const Eigen::VectorXd rewards = object_rewards(human, robot, options);
  for (int t = 0; t < 5; ++t) CHECK(rewards(t) == Approx(-std::abs(human(2, t) - robot(2, t))).margin(1e-7));
  options.rotation = false;
  CHECK(object_rewards(human, robot, options).cwiseAbs().maxCoeff() < 1e-9);
}

TEST_CASE("visible-only, hidden points do not move the centroid") {
  const auto object = random_object(10, 8);
  auto tracks = rigid_tracks(object, 4, [](int) { return 0.0; }, shift_of);
  // Point 3 is occluded in frame 2 and its stale position is far away; point 5 is hidden in frame 0.
  tracks.point(2, 3) << 5000.0, -5000.0;
  tracks.visible(2, 3) = false;
  tracks.point(0, 5) << -900.0, 900.0;
  tracks.visible(0, 5) = false;
  MotionOptions visible_only;
  visible_only.points.use_occluded_estimates = false;
  const auto motion = object_motion(tracks, visible_only);
  for (int t = 0; t < 4; ++t) {
    CHECK(motion(0, t) == Approx(shift_of(t).x()).margin(1e-9));
    CHECK(motion(1, t) == Approx(shift_of(t).y()).margin(1e-9));
    CHECK(motion(2, t) == Approx(0.0).margin(1e-8));
  }
}

TEST_CASE("too few visible points is a status or a RewardError, never NaN") {
  auto tracks = rigid_tracks(random_object(5, 9), 4, [](int) { return 0.0; }, shift_of);
  for (int n = 0; n < 4; ++n) tracks.visible(2, n) = false;
  MotionOptions options;
  options.points = {.min_visible_points = 2, .use_occluded_estimates = false};
  hudor::reward::ObjectMotiond motion(3, 4);
  const auto result = object_motion(tracks, options, motion);
  CHECK(result.status == MotionStatus::too_few_visible_points);
  CHECK(result.frame == 2);
  CHECK(result.visible_points == 1);
  CHECK_THROWS_WITH(object_motion(tracks, options, "robot"),
                    Catch::Contains("robot") && Catch::Contains("'visible'") && Catch::Contains("frame 2 has 1"));
  options.points.min_visible_points = 1;
  CHECK(object_motion(tracks, options).allFinite());
}

TEST_CASE("use_occluded_estimates (the default) scores every point at its tracked position: the same motion as all points visible") {
  // Occluded points carried with the object (as the rigid tracker does): with the option, the
  // motion is the one of the fully visible tracks; without it, of the visible points only.
  const auto object = random_object(40, 12);
  const PointTracksd all = rigid_tracks(object, 6, [](int t) { return 0.04 * t; }, shift_of);
  PointTracksd occluded = all;
  for (int n = 0; n < 40; ++n) {
    occluded.visible(0, n) = n % 7 != 0;      // some hidden in frame 0
    for (int t = 3; t < 6; ++t) occluded.visible(t, n) = n < 10;  // most hidden later
  }
  CHECK(MotionOptions{}.points.use_occluded_estimates);
  const auto expected = object_motion(all);
  const auto got = object_motion(occluded);
  CHECK((got - expected).cwiseAbs().maxCoeff() < 1e-9);
  // Without the option the frames differ (other point sets), and the hidden points would fail a
  // frame with a higher minimum; with it no frame ever lacks points.
  MotionOptions visible_only;
  visible_only.points.use_occluded_estimates = false;
  CHECK((object_motion(occluded, visible_only) - expected).cwiseAbs().maxCoeff() > 1e-6);
  for (int n = 0; n < 40; ++n) occluded.visible(4, n) = false;
  MotionOptions strict;
  strict.points = {.min_visible_points = 5, .use_occluded_estimates = false};
  CHECK_THROWS_AS(object_motion(occluded, strict), RewardError);
  strict.points.use_occluded_estimates = true;
  CHECK((object_motion(occluded, strict) - expected).cwiseAbs().maxCoeff() < 1e-9);
}

TEST_CASE("frame_motion against a prepared first frame equals object_motion of the tracks from that frame") {
  // Online use (an observer restarts its record at frame 3): frames 3.. against frame 3.
  const auto object = random_object(30, 13);
  PointTracksd tracks = rigid_tracks(object, 9, [](int t) { return 0.03 * t; }, shift_of);
  for (int n = 0; n < 30; ++n)
    for (int t = 0; t < 9; ++t) tracks.visible(t, n) = (n + t) % 5 != 0;
  PointTracksd from3(6, 30);
  for (int t = 0; t < 6; ++t) {
    from3.frame(t) = tracks.frame(t + 3);
    for (int n = 0; n < 30; ++n) from3.visible(t, n) = tracks.visible(t + 3, n);
  }
  for (const bool every : {false, true}) {
    MotionOptions options;
    options.points.use_occluded_estimates = every;
    const auto expected = object_motion(from3, options);
    hudor::reward::MotionWorkspace<double> workspace(30);
    hudor::reward::set_first_frame(tracks, 3, options, workspace);
    for (int t = 3; t < 9; ++t) {
      Eigen::Vector3d m;
      REQUIRE(hudor::reward::frame_motion(tracks, t, options, workspace, m).ok());
      CHECK((m - expected.col(t - 3)).cwiseAbs().maxCoeff() < 1e-9);
    }
  }
}

TEST_CASE("the sparse reward is zero before the last k frames") {
  const auto object = random_object(20, 10);
  const auto human = object_motion(rigid_tracks(object, 10, [](int) { return 0.0; }, shift_of));
  const auto robot = object_motion(rigid_tracks(object, 10, [](int) { return 0.0; }, [](int) { return Eigen::Vector2d(1, 1); }));
  RewardOptions options;
  options.last_frames = 5;
  const Eigen::VectorXd sparse = object_rewards(human, robot, options);
  const Eigen::VectorXd dense = object_rewards(human, robot);
  for (int t = 0; t < 5; ++t) CHECK(sparse(t) == 0.0);
  for (int t = 5; t < 10; ++t) CHECK(sparse(t) == dense(t));
  options.last_frames = 50;  // more than the episode: every frame
  CHECK(object_rewards(human, robot, options) == dense);
}

TEST_CASE("truncation compares the first min(T_R, T_H) frames") {
  const auto object = random_object(20, 11);
  const auto human = object_motion(rigid_tracks(object, 12, [](int) { return 0.0; }, shift_of));
  const auto robot = object_motion(rigid_tracks(object, 7, [](int) { return 0.0; }, shift_of));
  const Eigen::VectorXd rewards = object_rewards(human, robot);
  REQUIRE(rewards.size() == 7);
  CHECK(rewards.cwiseAbs().maxCoeff() < 1e-9);
  CHECK(object_rewards(robot, human).size() == 7);
}

TEST_CASE("resampling maps the human trajectory onto the robot's frames") {
  const auto object = random_object(20, 12);
  // The same straight motion over the same duration, sampled at 11 and at 21 frames.
  const auto human = object_motion(rigid_tracks(object, 11, [](int) { return 0.0; },
                                                [](int t) { return Eigen::Vector2d(6.0 * t, -2.0 * t); }));
  const auto robot = object_motion(rigid_tracks(object, 21, [](int) { return 0.0; },
                                                [](int t) { return Eigen::Vector2d(3.0 * t, -1.0 * t); }));
  RewardOptions options;
  options.alignment = Alignment::resample;
  const Eigen::VectorXd rewards = object_rewards(human, robot, options);
  REQUIRE(rewards.size() == 21);
  CHECK(rewards.cwiseAbs().maxCoeff() < 1e-9);
  options.alignment = Alignment::truncate;
  CHECK(object_rewards(human, robot, options).size() == 11);
}

TEST_CASE("normalisation divides translations by the image size and the rotation term by w h 2 pi") {
  const auto object = random_object(30, 13);
  const auto tracks = rigid_tracks(object, 5, [](int t) { return 0.1 * t; }, shift_of);
  const auto pixels = object_motion(tracks);
  MotionOptions options;
  options.normalisation = hudor::reward::ImageNormalisation{};
  CHECK(options.normalisation->width_px == 640.0);
  CHECK(options.normalisation->height_px == 480.0);
  const auto normalised = object_motion(tracks, options);
  for (int t = 0; t < 5; ++t) {
    CHECK(normalised(0, t) == Approx(pixels(0, t) / 640.0).margin(1e-12));
    CHECK(normalised(1, t) == Approx(pixels(1, t) / 480.0).margin(1e-12));
    CHECK(normalised(2, t) == Approx(pixels(2, t) / (640.0 * 480.0 * 2.0 * M_PI)).margin(1e-12));
  }
}

TEST_CASE("float and double tracks give the same motion") {
  const auto tracks = rigid_tracks(random_object(200, 14), 6, [](int t) { return 0.05 * t; }, shift_of);
  hudor::tracking::PointTracksf tracks_f(6, 200);
  tracks_f.positions = tracks.positions.cast<float>();
  const auto motion = object_motion(tracks);
  const auto motion_f = object_motion(tracks_f);
  CHECK((motion.cast<float>() - motion_f).cwiseAbs().maxCoeff() < 2e-3f * std::max(1.0f, motion_f.cwiseAbs().maxCoeff()));
}

TEST_CASE("auto-scaling makes the first episode's total -10 and keeps that scale") {
  hudor::reward::EpisodeRewardScaler scaler;
  Eigen::VectorXd zero = Eigen::VectorXd::Zero(3);
  scaler.apply(zero);
  CHECK_FALSE(scaler.calibrated());
  Eigen::VectorXd first(3), second(3);
  first << -1.0, -2.0, -1.0;
  second << -4.0, 0.0, -4.0;
  scaler.apply(first);
  CHECK(scaler.calibrated());
  CHECK(first.sum() == Approx(-10.0));
  scaler.apply(second);
  CHECK(second.sum() == Approx(-20.0));
  CHECK_THROWS_AS(hudor::reward::EpisodeRewardScaler(10.0), RewardError);
}

TEST_CASE("an episode's reward allocates nothing given a workspace") {
  const auto object = random_object(100, 15);
  const auto human = object_motion(rigid_tracks(object, 30, [](int t) { return 0.01 * t; }, shift_of));
  const auto robot = rigid_tracks(object, 30, [](int) { return 0.0; }, [](int t) -> Eigen::Vector2d { return 0.5 * shift_of(t); });
  hudor::reward::RewardWorkspace<double> workspace(30, 100);
  Eigen::VectorXd rewards(30);
  RewardOptions options;
  options.rotation = true;
  options.alignment = Alignment::resample;
  Eigen::internal::set_is_malloc_allowed(false);
  const auto result = hudor::reward::episode_rewards(human, robot, MotionOptions{}, options, workspace, rewards);
  Eigen::internal::set_is_malloc_allowed(true);
  REQUIRE(result.ok());
  CHECK(rewards == object_rewards(human, object_motion(robot), options));
}

TEST_CASE("bad reward inputs are refused naming the field") {
  PointTracksd empty(0, 0);
  CHECK_THROWS_WITH(object_motion(empty), Catch::Contains("'shape'"));
  PointTracksd no_points(4, 0);
  CHECK_THROWS_WITH(object_motion(no_points, {}, "human"), Catch::Contains("human") && Catch::Contains("0 points"));
  PointTracksd nan(2, 3);
  nan.point(1, 1).y() = std::nan("");
  CHECK_THROWS_WITH(object_motion(nan), Catch::Contains("'positions'"));
  MotionOptions zero_min;
  zero_min.points.min_visible_points = 0;
  CHECK_THROWS_WITH(object_motion(PointTracksd(2, 3), zero_min), Catch::Contains("'min_visible_points'"));
  const Eigen::MatrixXd two_rows = Eigen::MatrixXd::Zero(2, 4);
  const Eigen::Matrix3Xd motion = Eigen::Matrix3Xd::Zero(3, 4);
  CHECK_THROWS_WITH(object_rewards(two_rows, motion), Catch::Contains("human motion") && Catch::Contains("'rows'"));
  CHECK_THROWS_WITH(object_rewards(motion, Eigen::Matrix3Xd(3, 0)), Catch::Contains("robot motion") &&
                                                                       Catch::Contains("'frames'"));
  RewardOptions negative;
  negative.last_frames = -1;
  CHECK_THROWS_WITH(object_rewards(motion, motion, negative), Catch::Contains("'last_frames'"));
}

TEST_CASE("axis importance weights the human motion's axes 0, 1, 2 by the rank of their spread") {
  // Translation x barely moves, y moves most, the rotation term in between.
  Eigen::Matrix<double, 3, 5> human;
  human << 0.0, 0.001, 0.0, 0.001, 0.0,  //
      0.0, 0.1, 0.2, 0.3, 0.4,           //
      0.0, 0.01, 0.03, 0.02, 0.05;
  CHECK(hudor::reward::axis_importance_weights(human, true) == Eigen::Vector3d(0, 2, 1));
  // Without rotation only tx and ty are ranked; rot is not compared.
  CHECK(hudor::reward::axis_importance_weights(human, false) == Eigen::Vector3d(0, 1, 0));
  // With weights (0, 1, 0) the reward is minus the ty difference alone.
  Eigen::Matrix<double, 3, 5> robot = human;
  robot.row(0).array() += 0.5;
  robot.row(1).array() += 0.02;
  RewardOptions options;
  options.axis_weights = hudor::reward::axis_importance_weights(human, false);
  const Eigen::VectorXd r = object_rewards(human, robot, options);
  for (int t = 0; t < 5; ++t) CHECK(r(t) == Approx(-0.02));
}

TEST_CASE("frames without enough visible points are the unknown frames, each named with its count") {
  auto tracks = rigid_tracks(random_object(40, 7), 8, [](int) { return 0.0; }, shift_of);
  for (int n = 0; n < 40; ++n) {
    tracks.visible(3, n) = false;
    tracks.visible(4, n) = n < 2;
  }
  MotionOptions visible_only;
  visible_only.points.use_occluded_estimates = false;
  const auto unknown = hudor::reward::unknown_frames(tracks, visible_only);
  REQUIRE(unknown.size() == 2);
  CHECK(unknown[0].frame == 3);
  CHECK(unknown[0].visible_points == 0);
  CHECK(unknown[1].frame == 4);
  CHECK(unknown[1].visible_points == 2);
  CHECK(hudor::reward::unknown_frames(tracks).empty());  // the default scores them at their estimates
}

TEST_CASE("an unknown frame held at the last known motion, the known frames as object_motion gives them") {
  auto tracks = rigid_tracks(random_object(40, 8), 8, [](int t) { return 0.03 * t; }, shift_of);
  MotionOptions visible_only;  // frames are unknown only when the visibility counts
  visible_only.points.use_occluded_estimates = false;
  const auto all_known = object_motion(tracks, visible_only);
  for (int n = 0; n < 40; ++n) tracks.visible(3, n) = tracks.visible(4, n) = false;
  const auto held = hudor::reward::object_motion_holding_unknown(tracks, visible_only);
  for (int t : {0, 1, 2, 5, 6, 7}) CHECK((held.col(t) - all_known.col(t)).cwiseAbs().maxCoeff() < 1e-9);
  CHECK(held.col(3) == all_known.col(2));
  CHECK(held.col(4) == all_known.col(2));
  for (int n = 0; n < 40; ++n) tracks.visible(0, n) = false;
  CHECK_THROWS_WITH(hudor::reward::object_motion_holding_unknown(tracks, visible_only, "r.npy"), Catch::Contains("r.npy") && Catch::Contains("frame 0"));
}
