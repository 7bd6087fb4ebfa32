// The real card-sliding videos of the HuDOR setup (../shared/data/real, skipped when absent).
// The orange card is found with the HSV range 0,120,100:12,255,255 (H 0-12, S 120-255, V 100-255),
// chosen from the card's pixels in the first frames (H 1-5, S 114-203, V 135-220); the pink object
// at the bottom right (H ~160-175) and the skin of the hand (S ~60-130) stay out.

#include <cmath>
#include <map>
#include <span>
#include <string>

#include <catch2/catch.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <hudor/reward/object_motion.hpp>
#include <hudor/reward/object_rewards.hpp>
#include <hudor/tracking/mask.hpp>
#include <hudor/tracking/query_points.hpp>
#include <hudor/tracking/redetecting_tracker.hpp>
#include <hudor/tracking/rigid_tracker.hpp>
#include <hudor/tracking/video.hpp>

#include "hudor_test_support.hpp"

using namespace hudor::tracking;

namespace {

const char* const k_human = "data/real/card_sliding_human.mp4";
const char* const k_robot = "data/real/card_sliding_robot.mp4";
const HsvRange k_orange_card = parse_hsv_range("0,120,100:12,255,255");

struct TrackedVideo {
  VideoFrames video;
  cv::Mat mask;
  PointTracksf tracks;
  RigidTrackStatus last_status;
};

// Read once per video: the tests below share them.
const TrackedVideo& tracked(const char* relative) {
  static std::map<std::string, TrackedVideo> cache;
  auto it = cache.find(relative);
  if (it != cache.end()) return it->second;
  TrackedVideo v;
  v.video = read_video(hudor::test::shared_dir() / relative);
  v.mask = HsvSegmenter(k_orange_card).segment(v.video.frames.front());
  RigidObjectTracker tracker;
  v.tracks = track_frames(tracker, std::span<const cv::Mat>(v.video.frames), grid_query_points(v.mask, 100));
  v.last_status = tracker.status();
  return cache.emplace(relative, std::move(v)).first->second;
}

// Only the first frame, for the mask tests.
cv::Mat first_frame(const char* relative) {
  cv::VideoCapture capture((hudor::test::shared_dir() / relative).string());
  cv::Mat frame;
  REQUIRE(capture.read(frame));
  return frame;
}

double visible_fraction(const PointTracksf& tracks, int t) {
  return static_cast<double>(tracks.visible.row(t).count()) / tracks.num_points();
}

// Mean y of the points visible in frame t (pixels, down).
double visible_centroid_y(const PointTracksf& tracks, int t) {
  double sum = 0;
  int count = 0;
  for (int n = 0; n < tracks.num_points(); ++n)
    if (tracks.visible(t, n)) {
      sum += tracks.point(t, n).y();
      ++count;
    }
  REQUIRE(count > 0);
  return sum / count;
}

void check_card_mask(const cv::Mat& mask) {
  // The card lies flat on the box top, about 65 x 30 px around (240, 206) in both videos.
  const cv::Rect box = cv::boundingRect(mask);
  INFO("card mask " << box << ", " << cv::countNonZero(mask) << " px");
  CHECK(cv::countNonZero(mask) > 1200);
  CHECK(cv::countNonZero(mask) < 2600);
  CHECK(box.width > 50);
  CHECK(box.width < 80);
  CHECK(box.height > 20);
  CHECK(box.height < 40);
  const cv::Point centre = (box.tl() + box.br()) / 2;
  CHECK(std::abs(centre.x - 240) < 20);
  CHECK(std::abs(centre.y - 206) < 12);
}

}  // namespace

TEST_CASE("the orange card is found by the colour mask in the first frame of the human video", "[tracking][real]") {
  HUDOR_REQUIRE_SHARED(k_human);
  check_card_mask(HsvSegmenter(k_orange_card).segment(first_frame(k_human)));
}

TEST_CASE("the orange card is found by the colour mask in the first frame of the robot video", "[tracking][real]") {
  HUDOR_REQUIRE_SHARED(k_robot);
  check_card_mask(HsvSegmenter(k_orange_card).segment(first_frame(k_robot)));
}

TEST_CASE("human video: the lifted card's centroid rises with most points visible throughout", "[tracking][real]") {
  HUDOR_REQUIRE_SHARED(k_human);
  const PointTracksf& tracks = tracked(k_human).tracks;
  REQUIRE(tracks.num_frames() == 98);
  REQUIRE(tracks.num_points() > 50);
  for (int t = 0; t < tracks.num_frames(); ++t) {
    INFO("frame " << t);
    CHECK(visible_fraction(tracks, t) >= 0.8);  // measured: at least 0.90
  }
  // Lifted from the box top (y ~205 px) to about y ~130 px.
  const double rise_px = visible_centroid_y(tracks, 0) - visible_centroid_y(tracks, tracks.num_frames() - 1);
  INFO("centroid rise " << rise_px << " px");
  CHECK(rise_px > 50);
  CHECK(tracks.positions.allFinite());
}

TEST_CASE("robot video: card points covered by the hand or turned edge-on end up invisible, never NaN",
          "[tracking][real]") {
  HUDOR_REQUIRE_SHARED(k_robot);
  const TrackedVideo& v = tracked(k_robot);
  const PointTracksf& tracks = v.tracks;
  REQUIRE(tracks.num_frames() == 99);
  CHECK(tracks.positions.allFinite());
  // While the hand pushes the flat card (frames 0-50), most points are followed...
  for (int t = 0; t <= 50; ++t) {
    INFO("frame " << t);
    CHECK(visible_fraction(tracks, t) >= 0.8);
  }
  // ...the card flips edge-on at frame 58 and falls behind the box: from frame 62 nothing is seen.
  for (int t = 62; t < tracks.num_frames(); ++t) {
    INFO("frame " << t);
    CHECK(tracks.visible.row(t).count() == 0);
  }
  CHECK(v.last_status == RigidTrackStatus::too_few_points);
}

TEST_CASE("object reward of the robot video against the human video is finite or refused for visibility",
          "[tracking][real][reward]") {
  HUDOR_REQUIRE_SHARED(k_human);
  HUDOR_REQUIRE_SHARED(k_robot);
  namespace reward = hudor::reward;
  reward::MotionOptions visible_only;  // the visibility counts (the default scores every point's estimate)
  visible_only.points.use_occluded_estimates = false;
  const reward::ObjectMotionf human = reward::object_motion(tracked(k_human).tracks, visible_only);
  CHECK(human.allFinite());
  const PointTracksf& robot = tracked(k_robot).tracks;
  // The whole rollout: refused, naming the visibility, because the card vanishes.
  CHECK_THROWS_WITH(reward::object_motion(robot, visible_only, "robot"),
                    Catch::Contains("robot") && Catch::Contains("visible") && Catch::Contains("frame"));
  reward::RewardWorkspace<float> workspace(robot.num_frames());
  Eigen::VectorXf rewards(reward::reward_length(human.cols(), robot.num_frames(), reward::Alignment::truncate));
  const reward::MotionResult result = reward::episode_rewards(human, robot, visible_only, {}, workspace, rewards);
  REQUIRE_FALSE(result.ok());
  CHECK(result.status == reward::MotionStatus::too_few_visible_points);
  CHECK(result.frame >= 55);  // the card is lost when it flips
  // The frames before the loss give a finite reward.
  PointTracksf before(result.frame, robot.num_points());
  before.positions = robot.positions.leftCols(static_cast<Eigen::Index>(result.frame) * robot.num_points());
  before.visible = robot.visible.topRows(result.frame);
  const Eigen::VectorXf partial = reward::object_rewards(human, reward::object_motion(before, visible_only));
  CHECK(partial.size() == result.frame);
  CHECK(partial.allFinite());
  CHECK((partial.array() <= 0).all());
  // By default every point is scored at its estimate, as training scores: the whole rollout has a reward.
  const Eigen::VectorXf whole = reward::object_rewards(reward::object_motion(tracked(k_human).tracks), reward::object_motion(robot));
  CHECK(whole.allFinite());
  CHECK((whole.array() <= 0).all());
}

namespace {

// The robot video tracked with re-detection by the card's colour prompt, at 20 fps, once.
const PointTracksf& redetected_robot_tracks() {
  static const PointTracksf tracks = [] {
    const TrackedVideo& v = tracked(k_robot);
    RedetectionOptions o;
    o.prompt = k_orange_card;
    RedetectingObjectTracker tracker(o);
    return track_frames(tracker, std::span<const cv::Mat>(v.video.frames), grid_query_points(v.mask, 100));
  }();
  return tracks;
}

// Pixels of the card's colour in a frame (every component, before any clean-up).
cv::Mat card_pixels(const cv::Mat& frame) { return hsv_in_range(frame, k_orange_card); }

}  // namespace

TEST_CASE("robot video with re-detection: every visible point lies on the card as its colour shows it", "[tracking][real]") {
  HUDOR_REQUIRE_SHARED(k_robot);
  const TrackedVideo& v = tracked(k_robot);
  const PointTracksf& tracks = redetected_robot_tracks();
  int visible = 0;
  for (int t = 0; t < tracks.num_frames(); ++t) {
    // Within 6 px of a card-coloured pixel: the hand's shadow and the card's edge blur its colour.
    cv::Mat near;
    cv::dilate(card_pixels(v.video.frames[static_cast<std::size_t>(t)]), near, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(13, 13)));
    for (int n = 0; n < tracks.num_points(); ++n) {
      if (!tracks.visible(t, n)) continue;
      ++visible;
      const auto p = tracks.point(t, n);
      INFO("frame " << t << " point " << n << " at (" << p.x() << ", " << p.y() << ")");
      CHECK(near.at<std::uint8_t>(cvRound(p.y()), cvRound(p.x())) != 0);
    }
  }
  CHECK(visible > 50 * tracks.num_points());  // most of the slide is followed
}

TEST_CASE("robot video with re-detection: the frames that show no card colour are unknown, not frozen on the box top",
          "[tracking][real]") {
  HUDOR_REQUIRE_SHARED(k_robot);
  const TrackedVideo& v = tracked(k_robot);
  const PointTracksf& tracks = redetected_robot_tracks();
  int unknown = 0;
  for (int t = 0; t < tracks.num_frames(); ++t) {
    INFO("frame " << t);
    if (cv::countNonZero(card_pixels(v.video.frames[static_cast<std::size_t>(t)])) == 0) {
      CHECK(tracks.visible.row(t).count() == 0);
      ++unknown;
    }
  }
  CHECK(unknown >= 20);  // the card edge-on in the hand: white, no orange pixel
  CHECK(tracks.positions.allFinite());
}

TEST_CASE("robot video with re-detection: the reward names each unknown frame, and holding them gives finite rewards",
          "[tracking][real][reward]") {
  HUDOR_REQUIRE_SHARED(k_human);
  HUDOR_REQUIRE_SHARED(k_robot);
  namespace reward = hudor::reward;
  const PointTracksf& robot = redetected_robot_tracks();
  reward::MotionOptions visible_only;  // the visibility counts (the default scores every point's estimate)
  visible_only.points.use_occluded_estimates = false;
  const std::vector<reward::UnknownFrame> unknown = reward::unknown_frames(robot, visible_only);
  REQUIRE_FALSE(unknown.empty());
  for (const auto& u : unknown) CHECK(robot.visible.row(u.frame).count() < 3);
  CHECK_THROWS_WITH(reward::object_motion(robot, visible_only, "robot"), Catch::Contains("frame " + std::to_string(unknown.front().frame)));
  const reward::ObjectMotionf human = reward::object_motion(tracked(k_human).tracks, visible_only);
  const reward::ObjectMotionf held = reward::object_motion_holding_unknown(robot, visible_only, "robot");
  const Eigen::VectorXf rewards = reward::object_rewards(human, held);
  CHECK(rewards.allFinite());
  CHECK((rewards.array() <= 0).all());
  for (const auto& u : unknown) CHECK(held.col(u.frame) == held.col(u.frame - 1));
}
