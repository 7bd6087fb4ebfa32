// The pipeline module without a simulator: back-projection, the object observer on synthetic
// frames, the three rewards behind EpisodeRewarder against the reward module, the automatic scale,
// the training log's resume rules, trainer checkpoints and PNG plots.

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <opencv2/imgproc.hpp>

#include "hudor/pipeline/checkpoint_selection.hpp"
#include "hudor/pipeline/object_observer.hpp"
#include "hudor/pipeline/plot.hpp"
#include "hudor/pipeline/rewarders.hpp"
#include "hudor/pipeline/trainer.hpp"
#include "hudor/tracking/rigid_tracker.hpp"
#include "hudor_test_support.hpp"

namespace {

namespace fs = std::filesystem;
namespace pl = hudor::pipeline;
using hudor::tracking::PointTracksf;

constexpr int k_size = 240;

pl::ObjectObserverOptions blue_options() {
  pl::ObjectObserverOptions o;
  o.mask_hsv = hudor::tracking::parse_hsv_range("100,120,80:125,255,255");
  o.grid_size = 40;
  return o;
}

// A grey frame with a 60 x 40 px blue checkerboard whose top-left corner is at (x, y).
cv::Mat square_frame(double x, double y) {
  cv::Mat frame(k_size, k_size, CV_8UC3, cv::Scalar(150, 152, 155));
  const int cell = 10;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 6; ++c) {
      const cv::Scalar colour = (r + c) % 2 ? cv::Scalar(255, 160, 90) : cv::Scalar(200, 60, 20);
      // Sub-pixel placement through an affine warp of a crisp cell would be overkill: shift whole pixels.
      const cv::Rect cell_rect(static_cast<int>(std::lround(x)) + c * cell, static_cast<int>(std::lround(y)) + r * cell, cell, cell);
      cv::rectangle(frame, cell_rect, colour, cv::FILLED);
    }
  return frame;
}

// square_frame with an 80 x 30 px green checkerboard (the object's support) whose top-left corner is at (sx, sy).
cv::Mat supported_frame(double x, double y, double sx, double sy) {
  cv::Mat frame = square_frame(x, y);
  const int cell = 10;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 8; ++c) {
      const cv::Scalar colour = (r + c) % 2 ? cv::Scalar(120, 240, 90) : cv::Scalar(60, 200, 40);
      cv::rectangle(frame, cv::Rect(static_cast<int>(std::lround(sx)) + c * cell, static_cast<int>(std::lround(sy)) + r * cell, cell, cell), colour,
                    cv::FILLED);
    }
  return frame;
}

// Tracks of `frames` frames and `points` points, point n of frame t at base_n + velocity * t.
PointTracksf moving_tracks(int frames, int points, Eigen::Vector2f velocity) {
  PointTracksf tracks(frames, points);
  for (int t = 0; t < frames; ++t)
    for (int n = 0; n < points; ++n)
      tracks.point(t, n) = Eigen::Vector2f(50.0f + 7.0f * static_cast<float>(n % 5), 60.0f + 5.0f * static_cast<float>(n / 5)) +
                           velocity * static_cast<float>(t);
  tracks.visible.setConstant(true);
  return tracks;
}

pl::HumanReference reference_from(const PointTracksf& tracks, int width, int height) {
  pl::HumanReference h;
  h.tracks = tracks;
  h.width_px = width;
  h.height_px = height;
  std::vector<cv::Mat> frames;
  for (int t = 0; t < tracks.num_frames(); ++t) frames.push_back(square_frame(20 + 3 * t, 50));
  h.features = pl::frame_features(frames);
  return h;
}

}  // namespace

TEST_CASE("back-projecting the image of a point on a horizontal plane returns the point") {
  hudor::env::CameraInfo camera;
  camera.intrinsics = {480, 480, 579.4, 579.4, 240.0, 240.0, {}};
  // A camera at (0.55, 0, 0.6) looking at (-0.05, 0, 0), OpenCV axes (x right, y down, z forward).
  const Eigen::Vector3d eye(0.55, 0.0, 0.6), target(-0.05, 0.0, 0.0);
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y = z.cross(x);
  camera.H_CW.linear() << x, y, z;
  camera.H_CW.translation() = eye;
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0.04, -0.08, 0.002), Eigen::Vector3d(-0.1, 0.12, 0.045), Eigen::Vector3d(0.2, -0.2, 0.0)}) {
    const Eigen::Vector3d c = camera.H_CW.inverse() * p;
    const Eigen::Vector2d px = camera.intrinsics.project(c);
    CHECK((pl::back_project_to_plane(camera, px, p.z()) - p).norm() < 1e-12);
  }
  // A plane above the camera is refused.
  CHECK_THROWS_AS(pl::back_project_to_plane(camera, Eigen::Vector2d(240, 240), 1.0), pl::PipelineError);
}

TEST_CASE("the mask centroid of a filled rectangle is its centre") {
  cv::Mat mask = cv::Mat::zeros(100, 120, CV_8UC1);
  cv::rectangle(mask, cv::Rect(30, 20, 41, 21), cv::Scalar(255), cv::FILLED);  // x 30..70, y 20..40
  const Eigen::Vector2d c = pl::mask_centroid_px(mask);
  CHECK(c.x() == Approx(50.0));
  CHECK(c.y() == Approx(30.0));
}

TEST_CASE("the observer's motion of a translating object is the translation over the image size") {
  pl::ObjectObserver<hudor::tracking::RigidObjectTracker> observer(hudor::tracking::RigidObjectTracker{}, blue_options(), 8);
  observer.begin(square_frame(40, 60), "synthetic");
  const Eigen::Vector2f start = observer.centroid();
  CHECK(observer.num_points() > 10);
  CHECK(observer.motion().isZero());
  for (int t = 1; t < 8; ++t) {
    observer.add(square_frame(40 + 6 * t, 60 + 3 * t));
    INFO("frame " << t);
    CHECK(observer.motion().x() == Approx(6.0 * t / k_size).margin(0.5 / k_size));
    CHECK(observer.motion().y() == Approx(3.0 * t / k_size).margin(0.5 / k_size));
    CHECK(std::abs(observer.motion().z()) < 1e-4);  // no rotation
  }
  // The centroid (normalised) moved with the square by (42, 21) px, and started inside it.
  CHECK((observer.centroid().x() - start.x()) * k_size == Approx(42.0).margin(0.5));
  CHECK((observer.centroid().y() - start.y()) * k_size == Approx(21.0).margin(0.5));
  CHECK(start.x() * k_size > 40);
  CHECK(start.x() * k_size < 100);
  const PointTracksf tracks = observer.tracks();
  CHECK(tracks.num_frames() == 8);
  CHECK_THROWS_AS(observer.add(square_frame(90, 90)), pl::PipelineError);  // past max_frames
}

TEST_CASE("with a support, the observer measures the object's motion relative to the support's image translation") {
  using Rigid = hudor::tracking::RigidObjectTracker;
  pl::ObjectObserverOptions options = blue_options();
  options.support_mask_hsv = hudor::tracking::parse_hsv_range("50,100,80:80,255,255");
  // Object and support pushed together by (5, 2) px a frame: no motion of the object on its support.
  pl::ObjectObserver<Rigid> together(Rigid{}, options, 6, Rigid{});
  together.begin(supported_frame(40, 60, 30, 130), "together");
  for (int t = 1; t < 6; ++t) {
    together.add(supported_frame(40 + 5 * t, 60 + 2 * t, 30 + 5 * t, 130 + 2 * t));
    INFO("frame " << t);
    CHECK(together.support_shift_px().x() == Approx(5.0 * t).margin(0.5));
    CHECK(together.support_shift_px().y() == Approx(2.0 * t).margin(0.5));
    CHECK(std::abs(together.motion().x()) < 0.5 / k_size);
    CHECK(std::abs(together.motion().y()) < 0.5 / k_size);
  }
  // The tracks are the object's positions less the support's shift: every frame near the first's.
  const PointTracksf relative = together.tracks();
  for (int t = 1; t < relative.num_frames(); ++t) CHECK((relative.frame(t) - relative.frame(0)).cwiseAbs().maxCoeff() < 0.5f);

  // The support still, the object moving: the motion is the object's, as without a support.
  pl::ObjectObserver<Rigid> on_support(Rigid{}, options, 6, Rigid{});
  on_support.begin(supported_frame(40, 60, 30, 130), "on support");
  for (int t = 1; t < 6; ++t) on_support.add(supported_frame(40 + 6 * t, 60 - 3 * t, 30, 130));
  CHECK(on_support.support_shift_px().norm() < 0.5f);
  CHECK(on_support.motion().x() == Approx(30.0 / k_size).margin(0.5 / k_size));
  CHECK(on_support.motion().y() == Approx(-15.0 / k_size).margin(0.5 / k_size));
  // A rebase moves the support's reference to that frame too.
  on_support.rebase();
  CHECK(on_support.support_shift_px().norm() < 1e-6f);
  CHECK(on_support.motion().norm() < 1e-6f);

  // A support mask without a tracker (or a tracker without a mask) is refused, and a support
  // missing from the first frame names its field.
  CHECK_THROWS_WITH((pl::ObjectObserver<Rigid>(Rigid{}, options, 6)), Catch::Contains("support_mask_hsv"));
  CHECK_THROWS_AS((pl::ObjectObserver<Rigid>(Rigid{}, blue_options(), 6, Rigid{})), pl::PipelineError);
  pl::ObjectObserver<Rigid> missing(Rigid{}, options, 6, Rigid{});
  CHECK_THROWS_WITH(missing.begin(square_frame(40, 60), "episode 3"), Catch::Contains("episode 3") && Catch::Contains("support_mask_hsv"));
}

TEST_CASE("an object missing from the first frame is refused, naming the episode and the mask field") {
  pl::ObjectObserver<hudor::tracking::RigidObjectTracker> observer(hudor::tracking::RigidObjectTracker{}, blue_options(), 4);
  const cv::Mat empty(k_size, k_size, CV_8UC3, cv::Scalar(150, 152, 155));
  CHECK_THROWS_WITH(observer.begin(empty, "episode 7"), Catch::Contains("episode 7") && Catch::Contains("mask_hsv"));
}

TEST_CASE("the HuDOR reward is minus the distance between the human's and the robot's object motion") {
  const int frames = 6, points = 12;
  const PointTracksf human = moving_tracks(frames, points, Eigen::Vector2f(8.0f, 0.0f));
  pl::EpisodeRewarder rewarder(pl::RewardKind::hudor, reference_from(human, 200, 100), {});
  // The same motion: zero reward everywhere.
  std::vector<cv::Mat> no_frames;
  const Eigen::VectorXd same = rewarder.raw_rewards({&no_frames, &human}, "same");
  CHECK(same.cwiseAbs().maxCoeff() < 1e-6);
  // A robot whose object stays put: r_t = -|8 t / 200| (translation normalised by the width).
  const PointTracksf still = moving_tracks(frames, points, Eigen::Vector2f(0.0f, 0.0f));
  const Eigen::VectorXd r = rewarder.raw_rewards({&no_frames, &still}, "still");
  REQUIRE(r.size() == frames);
  for (int t = 0; t < frames; ++t) CHECK(r[t] == Approx(-8.0 * t / 200.0).margin(1e-6));
  // Occluded points are scored at their estimates (the reference drops visibility too).
  PointTracksf hidden = still;
  hidden.visible.bottomRows(3).setConstant(false);
  CHECK((rewarder.raw_rewards({&no_frames, &hidden}, "hidden") - r).cwiseAbs().maxCoeff() < 1e-9);
}

TEST_CASE("Point-OT and Image-OT rewards behind EpisodeRewarder equal the reward module's") {
  const int frames = 5, points = 10;
  const PointTracksf human = moving_tracks(frames, points, Eigen::Vector2f(5.0f, 2.0f));
  const PointTracksf robot = moving_tracks(frames, points, Eigen::Vector2f(2.0f, 4.0f));
  const pl::HumanReference reference = reference_from(human, 240, 240);
  std::vector<cv::Mat> robot_frames;
  for (int t = 0; t < frames; ++t) robot_frames.push_back(square_frame(20 + 5 * t, 50 + 2 * t));

  pl::EpisodeRewarder point_ot(pl::RewardKind::point_ot, reference, {});
  hudor::reward::PointOtOptions o;
  o.normalisation = hudor::reward::ImageNormalisation{240.0, 240.0};
  const Eigen::VectorXf expected_point = hudor::reward::point_ot_rewards(human, robot, o);
  const Eigen::VectorXd got_point = point_ot.raw_rewards({&robot_frames, &robot}, "point");
  CHECK((got_point - expected_point.cast<double>()).cwiseAbs().maxCoeff() < 1e-9);
  CHECK(got_point.maxCoeff() <= 0.0);

  pl::EpisodeRewarder image_ot(pl::RewardKind::image_ot, reference, {});
  const Eigen::VectorXf expected_image = hudor::reward::image_ot_rewards(pl::frame_features(robot_frames), reference.features);
  const Eigen::VectorXd got_image = image_ot.raw_rewards({&robot_frames, &robot}, "image");
  CHECK((got_image - expected_image.cast<double>()).cwiseAbs().maxCoeff() < 1e-9);
}

TEST_CASE("the automatic scale makes the first non-zero episode total -10 and later episodes keep that scale") {
  const PointTracksf human = moving_tracks(6, 12, Eigen::Vector2f(8.0f, 0.0f));
  pl::EpisodeRewarder rewarder(pl::RewardKind::hudor, reference_from(human, 200, 100), {});
  std::vector<cv::Mat> none;
  const PointTracksf still = moving_tracks(6, 12, Eigen::Vector2f(0.0f, 0.0f));
  const PointTracksf half = moving_tracks(6, 12, Eigen::Vector2f(4.0f, 0.0f));
  CHECK(rewarder.rewards({&none, &human}, "zero").sum() == 0.0);  // a zero episode leaves it uncalibrated
  CHECK_FALSE(rewarder.scaler().calibrated());
  CHECK(rewarder.rewards({&none, &still}, "first").sum() == Approx(-10.0));
  CHECK(rewarder.rewards({&none, &half}, "second").sum() == Approx(-5.0));
  // Restored from (calibrated, scale), another rewarder scales identically.
  pl::EpisodeRewarder restored(pl::RewardKind::hudor, reference_from(human, 200, 100), {});
  restored.restore_scale(true, rewarder.scaler().scale());
  CHECK(restored.rewards({&none, &half}, "restored").sum() == rewarder.rewards({&none, &half}, "again").sum());
}

TEST_CASE("an unknown reward name is refused naming it and the three choices") {
  CHECK(pl::parse_reward_kind("point_ot") == pl::RewardKind::point_ot);
  CHECK_THROWS_WITH(pl::parse_reward_kind("dtw"), Catch::Contains("'dtw'") && Catch::Contains("hudor, point_ot, image_ot"));
}

TEST_CASE("the kept policy ends the window of learning episodes with the best mean training reward") {
  // 2 exploring episodes (never counted), then windows of 3 learning episodes.
  pl::RewardWindowSelector selector(2, 3);
  const std::vector<double> rewards{100, 100, -9, -8, -7, -2, -1, -6, -9, -9, -1};
  std::vector<int> kept;
  for (std::size_t k = 0; k < rewards.size(); ++k)
    if (selector.add(static_cast<int>(k) + 1, rewards[k])) kept.push_back(static_cast<int>(k) + 1);
  // Means: episodes 3-5 -8, 4-6 -17/3, 5-7 -10/3, 6-8 -3, 7-9 -16/3, 8-10 -8, 9-11 -19/3.
  CHECK(kept == std::vector<int>{5, 6, 7, 8});
  CHECK(selector.best_episode() == 8);
  CHECK(selector.best_mean() == Approx(-3.0));
  // Episodes come in order, rewards are finite, the settings are in range.
  CHECK_THROWS_WITH(selector.add(13, -1.0), Catch::Contains("episode 13 after episode 11"));
  CHECK_THROWS_WITH(selector.add(12, std::nan("")), Catch::Contains("non-finite"));
  CHECK_THROWS_WITH(pl::RewardWindowSelector(0, 0), Catch::Contains("window = 0"));
  // Fewer learning episodes than a window: nothing is selected.
  pl::RewardWindowSelector short_run(2, 25);
  for (int e = 1; e <= 20; ++e) CHECK_FALSE(short_run.add(e, -1.0));
  CHECK(short_run.best_episode() == 0);
}

TEST_CASE("validation is due every k learning episodes and keeps the policy with the best mean validation reward") {
  // 3 exploring episodes, then a validation of the untrained policy and one after every 4 learning
  // episodes: 3, 7, 11, 15, ...
  pl::ValidationSelector selector(3, 4);
  std::vector<int> due;
  for (int e = 1; e <= 20; ++e)
    if (selector.due(e)) due.push_back(e);
  CHECK(due == std::vector<int>{3, 7, 11, 15, 19});
  // Without exploring episodes the first is after `every` episodes.
  const pl::ValidationSelector no_exploration(0, 4);
  for (int e = 1; e <= 12; ++e) CHECK(no_exploration.due(e) == (e % 4 == 0));
  for (int last = 0; last <= 12; ++last) CHECK(no_exploration.due_between(0, last) == last / 4);
  // The count of validations still due (the ETA's) is the count of due episodes in (episode, last].
  for (int from = 0; from <= 21; ++from)
    for (int last = 0; last <= 21; ++last) {
      const auto counted = std::count_if(due.begin(), due.end(), [&](int e) { return e > from && e <= last; });
      CHECK(selector.due_between(from, last) == counted);  // 21 is not due
    }
  CHECK(selector.best_episode() == 0);
  CHECK(selector.add(3, {-6.0, -6.0}));
  CHECK(selector.add(7, {-4.0, -6.0}));
  CHECK(selector.add(11, {-2.0, -2.0}));
  CHECK_FALSE(selector.add(15, {-1.0, -3.0}));  // a tie keeps the earlier policy
  CHECK_FALSE(selector.add(19, {-3.0, -3.0}));
  CHECK(selector.best_episode() == 11);
  CHECK(selector.best_mean() == Approx(-2.0));
  CHECK(selector.rule() == pl::ValidationRule::highest_mean);
  // Only due episodes, in order, finite rewards, as many as the first validation's; the settings are in range.
  CHECK_THROWS_WITH(selector.add(19, {-1.0, -1.0}), Catch::Contains("episode 19 is not the next validation after episode 19"));
  CHECK_THROWS_WITH(selector.add(22, {-1.0, -1.0}), Catch::Contains("episode 22 is not the next validation"));
  CHECK_THROWS_WITH(selector.add(23, {-1.0, std::nan("")}), Catch::Contains("non-finite"));
  CHECK_THROWS_WITH(selector.add(23, {-1.0}), Catch::Contains("has 1 validation rewards, the first validation 2"));
  CHECK_THROWS_WITH(selector.add(23, {}), Catch::Contains("no validation rewards"));
  CHECK_THROWS_WITH(pl::ValidationSelector(0, 0), Catch::Contains("every = 0"));
  CHECK_THROWS_WITH(pl::ValidationSelector(-1, 2), Catch::Contains("explore_episodes = -1"));
}

TEST_CASE("significant_gain keeps a later policy only where a paired t test puts it above the first validated one") {
  pl::ValidationSelector selector(10, 5, pl::ValidationRule::significant_gain);
  const std::vector<double> base = {-3.0, -5.0, -1.0, -4.0, -2.0};
  CHECK(selector.add(10, base));  // the first validated policy is kept
  // A higher mean from one lucky start: differences 6, 0, -0.5, 0, -0.5 (t = 0.80 < 2.132): not kept.
  CHECK_FALSE(selector.add(15, {3.0, -5.0, -1.5, -4.0, -2.5}));
  CHECK(selector.best_episode() == 10);
  // A consistent gain: differences 0.5, 0.6, 0.4, 0.5, 0.7 (t = 10.6): kept.
  CHECK(selector.add(20, {-2.5, -4.4, -0.6, -3.5, -1.3}));
  // A higher mean than the kept one that is significant over the first: kept.
  CHECK(selector.add(25, {-2.4, -4.3, -0.5, -3.4, -1.2}));
  // A significant gain over the first but below the kept one's mean: not kept.
  CHECK_FALSE(selector.add(30, {-2.45, -4.35, -0.55, -3.45, -1.25}));
  CHECK(selector.best_episode() == 25);
  CHECK(selector.best_mean() == Approx(-2.36));
  // The highest_mean rule would have kept the lucky policy at 15.
  pl::ValidationSelector highest(10, 5);
  CHECK(highest.add(10, base));
  CHECK(highest.add(15, {3.0, -5.0, -1.5, -4.0, -2.5}));
  // One start cannot be tested.
  pl::ValidationSelector single(10, 5, pl::ValidationRule::significant_gain);
  CHECK(single.add(10, {-1.0}));
  CHECK_THROWS_WITH(single.add(15, {0.0}), Catch::Contains("at least 2 validation starts"));
  CHECK(pl::parse_validation_rule("significant_gain") == pl::ValidationRule::significant_gain);
  CHECK_FALSE(pl::parse_validation_rule("best").has_value());
}

TEST_CASE("a trainer checkpoint restores the run and refuses to load into another reward") {
  const fs::path dir = hudor::test::process_scratch_dir("pipeline_ckpt");
  const PointTracksf human = moving_tracks(6, 12, Eigen::Vector2f(8.0f, 0.0f));
  hudor::policy::ResidualPolicyConfig<4> config;
  config.learner.num_expl_steps = 0;
  config.learner.num_seed_steps = 0;
  config.learner.batch_size = 4;
  config.max_episode_steps = 10;
  pl::ResidualTrainer<4> trainer(config, pl::EpisodeRewarder(pl::RewardKind::hudor, reference_from(human, 200, 100), {}));
  // One synthetic episode of 5 actions.
  hudor::policy::ResidualObservation<float, 4> obs;
  trainer.policy().begin_episode();
  for (int t = 0; t < 5; ++t) {
    obs.targets.setConstant(0.01f * static_cast<float>(t));
    static_cast<void>(trainer.policy().act(obs));
  }
  Eigen::VectorXd rewards = Eigen::VectorXd::LinSpaced(5, -1.0, -0.2);
  trainer.policy().end_episode(rewards, obs);
  trainer.save_checkpoint(dir / "checkpoint.bin");

  pl::ResidualTrainer<4> loaded(config, pl::EpisodeRewarder(pl::RewardKind::hudor, reference_from(human, 200, 100), {}));
  loaded.load_checkpoint(dir / "checkpoint.bin");
  CHECK(loaded.policy().learner().step() == trainer.policy().learner().step());
  CHECK(loaded.policy().act(obs, true) == trainer.policy().act(obs, true));

  pl::ResidualTrainer<4> other(config, pl::EpisodeRewarder(pl::RewardKind::image_ot, reference_from(human, 200, 100), {}));
  CHECK_THROWS_WITH(other.load_checkpoint(dir / "checkpoint.bin"), Catch::Contains("trainer.reward_kind"));
}

TEST_CASE("a trainer checkpoint records what its run learned from, and one of another task, demonstration or robot is refused naming the field") {
  const fs::path dir = hudor::test::process_scratch_dir("pipeline_ckpt_identity");
  const PointTracksf human = moving_tracks(6, 12, Eigen::Vector2f(8.0f, 0.0f));
  hudor::policy::ResidualPolicyConfig<4> config;
  config.max_episode_steps = 10;
  const auto trainer = [&](const pl::RunIdentity& identity) {
    pl::ResidualTrainer<4> t(config, pl::EpisodeRewarder(pl::RewardKind::hudor, reference_from(human, 200, 100), {}));
    t.set_identity(identity);
    return t;
  };
  const pl::RunIdentity paper{"paper_sliding", "0123456789abcdef", "fedcba9876543210"};
  trainer(paper).save_checkpoint(dir / "checkpoint.bin");
  CHECK_NOTHROW(trainer(paper).load_checkpoint(dir / "checkpoint.bin"));
  CHECK_THROWS_WITH(trainer({"bread_picking", paper.demo_hash, paper.robot_hash}).load_checkpoint(dir / "checkpoint.bin"),
                    Catch::Contains("field 'trainer.task' = 'paper_sliding'") && Catch::Contains("'bread_picking'"));
  CHECK_THROWS_WITH(trainer({paper.task, "1111111111111111", paper.robot_hash}).load_checkpoint(dir / "checkpoint.bin"),
                    Catch::Contains("field 'trainer.demo_hash'") && Catch::Contains("another demonstration"));
  CHECK_THROWS_WITH(trainer({paper.task, paper.demo_hash, "2222222222222222"}).load_checkpoint(dir / "checkpoint.bin"),
                    Catch::Contains("field 'trainer.robot_hash'") && Catch::Contains("another robot"));
  CHECK_NOTHROW(trainer({}).load_checkpoint(dir / "checkpoint.bin"));  // nothing expected: nothing checked
}

TEST_CASE("durations in progress lines read as seconds, minutes and hours") {
  CHECK(pl::format_duration(4.4) == "4s");
  CHECK(pl::format_duration(65) == "1m05s");
  CHECK(pl::format_duration(3725) == "1h02m");
  CHECK(pl::format_duration(-3) == "0s");
}

TEST_CASE("plots are written as PNG files with their data and script beside them") {
  if (std::system("command -v gnuplot > /dev/null 2>&1") != 0) HUDOR_SKIP("gnuplot is not installed");
  const fs::path dir = hudor::test::process_scratch_dir("pipeline_plot");
  pl::PlotSeries a{"reward", {{1, -3}, {2, -2}, {3, -1.5}}};
  pl::PlotSeries b{"mean", {{1, -3}, {3, -2}}, "lines"};
  pl::write_plot_png(dir / "reward.png", {a, b}, {"a \"quoted\" title", "episode", "reward"});
  std::ifstream png(dir / "reward.png", std::ios::binary);
  char magic[8] = {};
  png.read(magic, 8);
  CHECK(std::string(magic + 1, 3) == "PNG");
  CHECK(fs::exists(dir / "reward.dat"));
  CHECK(fs::exists(dir / "reward.gp"));
  pl::PlotSeries bad{"nan", {{1, std::nan("")}}};
  CHECK_THROWS_WITH(pl::write_plot_png(dir / "bad.png", {bad}, {}), Catch::Contains("non-finite"));
}

TEST_CASE("rebasing makes the latest tracked frame the first of the record and the motion's reference") {
  pl::ObjectObserver<hudor::tracking::RigidObjectTracker> observer(hudor::tracking::RigidObjectTracker{}, blue_options(), 3);
  observer.begin(square_frame(40, 60), "rebase");
  observer.add(square_frame(46, 60), false);  // followed, not kept
  observer.add(square_frame(52, 60), false);
  observer.rebase();
  CHECK(observer.frames() == 1);
  CHECK(observer.motion().norm() < 1e-6);
  observer.add(square_frame(58, 63));
  CHECK(observer.frames() == 2);
  CHECK(observer.motion().x() == Approx(6.0 / k_size).margin(0.5 / k_size));
  CHECK(observer.motion().y() == Approx(3.0 / k_size).margin(0.5 / k_size));
}
