// The learning loop through the ROS bridge: a camera node publishing the real robot video's
// frames (../shared/data/real, skipped without it), the frames tracked online, and a short
// hudor-train-style run of residual RL episodes against the fake drivers.

#include <cmath>
#include <span>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <opencv2/imgproc.hpp>

#include "hudor/pipeline/trainer.hpp"
#include "hudor/retarget/damped_least_squares_ik.hpp"
#include "hudor/tracking/rigid_tracker.hpp"
#include "hudor/tracking/video.hpp"
#include "ros_test_support.hpp"

namespace {

using namespace hudor::test::bridge;
namespace pl = hudor::pipeline;
namespace tr = hudor::tracking;

const char* const k_robot_video = "data/real/card_sliding_robot.mp4";
const char* const k_human_video = "data/real/card_sliding_human.mp4";

pl::ObjectObserverOptions card_observer() {
  pl::ObjectObserverOptions o;
  o.mask_hsv = tr::parse_hsv_range("0,120,100:12,255,255");  // the orange card (tests/tracking/test_real_videos.cpp)
  o.grid_size = 100;
  return o;
}

// The human video's first `steps` frames at the control rate, tracked as the learning apps do.
pl::HumanReference human_reference(int steps) {
  const tr::VideoFrames video = tr::read_video(hudor::test::shared_dir() / k_human_video, 1.0 / k_period_s);
  REQUIRE(static_cast<int>(video.frames.size()) >= steps);
  pl::ObjectObserver<tr::RigidObjectTracker> observer(tr::RigidObjectTracker{}, card_observer(), steps);
  observer.begin(video.frames[0], "human video");
  for (int k = 1; k < steps; ++k) observer.add(video.frames[static_cast<std::size_t>(k)]);
  pl::HumanReference human;
  human.tracks = observer.tracks();
  human.width_px = video.frames[0].cols;
  human.height_px = video.frames[0].rows;
  return human;
}

// Fingertip targets of a small hand motion about home: the plan an aligned demonstration gives.
pl::RolloutPlan<Robot> plan(int steps) {
  pl::RolloutPlan<Robot> p;
  p.q_home = home();
  for (int t = 0; t < steps; ++t) {
    Configuration q = home();
    for (int j = 6; j < Robot::dof; ++j) q[j] += 0.05 * std::sin(0.3 * t + j);
    p.targets.push_back(Robot::tip_positions(q));
  }
  return p;
}

// Home with the camera's video restarted: the scene of a new episode.
hr::RosEnvironmentOptions episode_options(hudor::test::CommandSpy& spy) {
  hr::RosEnvironmentOptions o = options();
  o.place_objects = [&spy](const std::vector<env::ObjectPose>&) { spy.control("restart video"); };
  return o;
}

}  // namespace

TEST_CASE("ros: the camera's frames arrive as RGB, pixel for pixel the video's, with the camera info's intrinsics", "[ros][real]") {
  HUDOR_REQUIRE_SHARED(k_robot_video);
  Rig rig((hudor::test::shared_dir() / k_robot_video).string());
  hr::RosEnvironment<Robot> bridge(episode_options(rig.spy));
  const env::CameraInfo camera = bridge.camera();
  CHECK(camera.intrinsics.width_px == 480);
  CHECK(camera.intrinsics.height_px == 480);
  CHECK(camera.intrinsics.fx_px == 500.0);
  CHECK(camera.intrinsics.cx_px == 240.0);
  rig.spy.control("restart video");
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const env::CameraFrame& frame = bridge.camera_frame();
  CHECK(bridge.time_s() - frame.stamp_s < 0.5);
  REQUIRE(frame.image.width == 480);
  // The received frame is one of the video's first frames, exactly (raw bgr8 on the wire).
  const tr::VideoFrames video = tr::read_video(hudor::test::shared_dir() / k_robot_video);
  int matches = 0;
  for (std::size_t k = 0; k < 20; ++k) {
    cv::Mat rgb;
    cv::cvtColor(video.frames[k], rgb, cv::COLOR_BGR2RGB);
    matches += std::equal(frame.image.data.begin(), frame.image.data.end(), rgb.data);
  }
  CHECK(matches >= 1);
}

TEST_CASE("ros: a short training run through the bridge tracks the camera frames online and learns from finite rewards",
          "[ros][real][pipeline]") {
  HUDOR_REQUIRE_SHARED(k_robot_video);
  HUDOR_REQUIRE_SHARED(k_human_video);
  constexpr int steps = 10;
  constexpr int episodes = 3;
  Rig rig((hudor::test::shared_dir() / k_robot_video).string());
  hr::RosEnvironment<Robot> bridge(episode_options(rig.spy));
  auto safe = limits();
  safe.workspace_min_m = Eigen::Vector3d(-1.2, -1.2, -0.2);
  safe.workspace_max_m = Eigen::Vector3d(1.2, 1.2, 1.6);
  env::SafetyLayer robot(bridge, safe);

  hudor::policy::ResidualPolicyConfig<4> config;
  config.max_episode_steps = steps;
  config.learner.num_expl_steps = config.learner.num_seed_steps = steps - 1;  // one episode of pure exploration
  config.learner.obs_stats_steps = steps - 1;
  config.learner.batch_size = 8;
  pl::ResidualTrainer<4> trainer(config, pl::EpisodeRewarder(pl::RewardKind::hudor, human_reference(steps), pl::RewardSettings{}));
  const hudor::retarget::DampedLeastSquaresIk<Robot> ik;
  const pl::RolloutPlan<Robot> p = plan(steps);

  for (int episode = 1; episode <= episodes; ++episode) {
    INFO("episode " << episode);
    pl::ObjectObserver<tr::RigidObjectTracker> observer(tr::RigidObjectTracker{}, card_observer(), steps);
    const auto rollout = pl::run_rollout(robot, p, ik, observer, &trainer.policy(), pl::ResidualMode::explore, [](auto&) {},
                                         "episode " + std::to_string(episode));
    REQUIRE(rollout.steps() == steps - 1);
    INFO((rollout.refusals.empty() ? std::string("no refusal") : rollout.refusals.front()));
    CHECK(rollout.refusals.empty());
    REQUIRE(rollout.tracks.num_frames() == steps);
    // The card was found in the video's first frame (on the box top, around (233, 206) px) and followed.
    const Eigen::Vector2f first = rollout.tracks.frame(0).rowwise().mean();
    CHECK(std::abs(first.x() - 233.0f) < 15.0f);
    CHECK(std::abs(first.y() - 206.0f) < 15.0f);
    CHECK(rollout.tracks.visible.row(steps - 1).count() > rollout.tracks.num_points() / 2);
    const pl::EpisodeSummary s = trainer.learn(rollout, false, 0.0, "episode " + std::to_string(episode));
    CHECK(std::isfinite(s.reward));
    CHECK(std::isfinite(s.raw_reward));
    CHECK(s.raw_reward <= 0.0);
    // The robot went where the rollout sent it: the last target sent is where the fake drivers are,
    // within the lag of the last real-time step (0.022 rad seen once in a full ctest -j2 on the 2
    // cores, under 0.02 when alone).
    CHECK((robot.observe().q - robot.hold_target()).cwiseAbs().maxCoeff() < 0.03);
  }
  CHECK(trainer.episodes_done() == episodes);
  CHECK(trainer.policy().global_step() == episodes * (steps - 1));
  CHECK(std::isfinite(trainer.policy().learner().last_critic_loss()));
  CHECK(robot.num_refused() == 0);
}
