// hudor-track run as a user runs it: a real video in, tracks and pictures out; bad arguments and
// bad files give a non-zero exit and one line naming the argument or file and its value.

#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <catch2/catch.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <hudor/tracking/tracks_io.hpp>

#include "hudor_test_support.hpp"
#include "synthetic_scene.hpp"

namespace fs = std::filesystem;

namespace {

const char* const k_human = "data/real/card_sliding_human.mp4";
const char* const k_robot = "data/real/card_sliding_robot.mp4";

fs::path scratch() { return hudor::test::process_scratch_dir("hudor_test_track_cli"); }

struct Outcome {
  int exit_code;
  std::string output;  // stdout and stderr together
};

// Runs hudor-track with the arguments; its output goes through a file beside the scratch outputs.
Outcome track(const std::string& arguments) {
  const fs::path log = scratch() / "log.txt";
  std::ostringstream command;
  command << '"' << HUDOR_TRACK_CLI << "\" " << arguments << " > \"" << log.string() << "\" 2>&1";
  const int status = std::system(command.str().c_str());
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, text.str()};
}

std::string quoted(const fs::path& path) {
  std::ostringstream out;
  out << '"' << path.string() << '"';
  return out.str();
}

std::string human_video() { return quoted(hudor::test::shared_dir() / k_human); }

void check_one_line_error(const Outcome& outcome, const std::string& names) {
  INFO(outcome.output);
  CHECK(outcome.exit_code != 0);
  CHECK(outcome.output.find(names) != std::string::npos);
  CHECK(std::count(outcome.output.begin(), outcome.output.end(), '\n') == 1);
}

}  // namespace

TEST_CASE("hudor-track writes tracks, visibility and a contact sheet at 5 Hz", "[tracking][cli]") {
  HUDOR_REQUIRE_SHARED(k_human);
  const fs::path out = scratch() / "human.npy", sheet = scratch() / "human_sheet.png", overlay = scratch() / "human.mp4";
  const Outcome outcome = track("--video " + human_video() + " --hsv 0,120,100:12,255,255 --rate 5 --points 64 --out " +
                                quoted(out) + " --contact-sheet " + quoted(sheet) + " --overlay " + quoted(overlay));
  INFO(outcome.output);
  REQUIRE(outcome.exit_code == 0);
  const hudor::tracking::PointTracksf tracks = hudor::tracking::read_tracks<float>(out);  // strict reader
  CHECK(fs::exists(hudor::tracking::visibility_path(out)));
  CHECK(tracks.num_frames() == 49);  // 98 frames at 10 Hz, one in two
  CHECK(tracks.num_points() == 64);
  CHECK(tracks.visible.row(0).all());
  const cv::Mat picture = cv::imread(sheet.string());
  CHECK_FALSE(picture.empty());
  cv::VideoCapture video(overlay.string());
  REQUIRE(video.isOpened());
  int frames = 0;
  for (cv::Mat f; video.read(f);) ++frames;
  CHECK(frames == 49);
  fs::remove_all(scratch());
}

TEST_CASE("hudor-track rejects bad arguments with one line naming them", "[tracking][cli]") {
  // Each run loads OpenCV's ~250 shared libraries: a few representative cases, the parsers
  // themselves are tested in-process (test_masks.cpp).
  check_one_line_error(track("--bogus 1"), "--bogus");
  check_one_line_error(track("--video v.mp4 --out t.npy"), "--mask and --hsv");
  check_one_line_error(track("--video v.mp4 --hsv 0,120,100:200,255,255 --out t.npy"), "H = 200");
  check_one_line_error(track("--video v.mp4 --hsv 0,1,2:3,4,5 --grid 0 --out t.npy"), "--grid '0'");
  check_one_line_error(track("--video v.mp4 --hsv 0,1,2:3,4,5 --out /nonexistent_dir/t.npy"), "/nonexistent_dir");
  check_one_line_error(track("--video v.mp4 --mask m.png --tracker redetect --out t.npy"), "give --hsv");
}

TEST_CASE("hudor-track names a missing or unreadable video or mask file", "[tracking][cli]") {
  const fs::path not_video = scratch() / "not_a_video.mp4";
  std::ofstream(not_video) << "hello";
  const std::string out = " --out " + quoted(scratch() / "t.npy");
  check_one_line_error(track("--video /nonexistent/clip.mp4 --hsv 0,1,2:3,4,5" + out), "/nonexistent/clip.mp4");
  check_one_line_error(track("--video " + quoted(not_video) + " --hsv 0,1,2:3,4,5" + out), "not_a_video.mp4");
  if (fs::exists(hudor::test::shared_dir() / k_human)) {
    check_one_line_error(track("--video " + human_video() + " --mask /nonexistent/mask.png" + out), "/nonexistent/mask.png");
    check_one_line_error(track("--video " + human_video() + " --hsv 0,120,100:12,255,255 --rate 30" + out), "30 Hz");
  }
  fs::remove_all(scratch());
}

TEST_CASE("hudor-track follows a synthetic video's known motion from a mask PNG, subsampled on timestamps",
          "[tracking][cli]") {
  // 40 frames at 20 fps of a textured object moving (1.1, 0.6) px and 0.003 rad per frame, stored
  // losslessly (FFV1); the mask PNG is the object's first-frame box, 8 px inside its edges.
  const hudor::test::WaveTexture object(7), background(11, 14, 0.35);
  const hudor::test::Box box{60, 60, 180, 150};
  const auto motion = [](int t) {
    hudor::test::Similarity2 m;
    m.centre_px = {120, 105};
    m.angle_rad = 0.003 * t;
    m.translation_px = {1.1 * t, 0.6 * t};
    return m;
  };
  const fs::path video_file = scratch() / "synthetic.avi", mask_file = scratch() / "mask.png", out = scratch() / "s.npy";
  {
    cv::VideoWriter writer(video_file.string(), cv::VideoWriter::fourcc('F', 'F', 'V', '1'), 20.0, {240, 200}, true);
    if (!writer.isOpened()) HUDOR_SKIP("OpenCV has no FFV1 encoder here");
    for (int t = 0; t < 40; ++t) {
      cv::Mat grey = hudor::test::render_object_scene({240, 200}, object, box, background, motion(t), {}), bgr;
      cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
      writer.write(bgr);
    }
  }
  cv::Mat mask = cv::Mat::zeros(200, 240, CV_8UC1);
  mask(cv::Rect(68, 68, 104, 74)).setTo(255);
  REQUIRE(cv::imwrite(mask_file.string(), mask));
  const Outcome outcome = track("--video " + quoted(video_file) + " --mask " + quoted(mask_file) +
                                " --points 40 --rate 5 --out " + quoted(out));
  INFO(outcome.output);
  REQUIRE(outcome.exit_code == 0);
  const hudor::tracking::PointTracksf tracks = hudor::tracking::read_tracks<float>(out);
  REQUIRE(tracks.num_frames() == 10);  // source frames 0, 4, ..., 36
  REQUIRE(tracks.num_points() == 40);
  std::vector<double> errors;
  for (int k = 1; k < tracks.num_frames(); ++k)
    for (int n = 0; n < tracks.num_points(); ++n) {
      CHECK(tracks.visible(k, n));
      const Eigen::Vector2d truth = motion(4 * k).apply(motion(0).inverse(tracks.point(0, n).cast<double>()));
      errors.push_back((tracks.point(k, n).cast<double>() - truth).norm());
    }
  std::sort(errors.begin(), errors.end());
  INFO("median error " << errors[errors.size() / 2] << " px, worst " << errors.back() << " px");
  // Measured 0.14 px and 0.92 px: steps of 5 px with 0.7 degrees of rotation, drift over 9 steps.
  CHECK(errors[errors.size() / 2] < 0.25);
  CHECK(errors.back() < 1.5);
  fs::remove_all(scratch());
}

TEST_CASE("hudor-track --tracker redetect lists the robot video's unknown frames and leaves no point visible in them",
          "[tracking][cli][real]") {
  HUDOR_REQUIRE_SHARED(k_robot);
  const fs::path out = scratch() / "robot.npy";
  const Outcome outcome = track("--video " + quoted(hudor::test::shared_dir() / k_robot) +
                                " --hsv 0,120,100:12,255,255 --rate 5 --tracker redetect --out " + quoted(out));
  INFO(outcome.output);
  REQUIRE(outcome.exit_code == 0);
  const hudor::tracking::PointTracksf tracks = hudor::tracking::read_tracks<float>(out);
  REQUIRE(tracks.num_frames() == 25);
  const std::size_t listed = outcome.output.find("unknown (no point visible) in ");
  REQUIRE(listed != std::string::npos);
  std::istringstream line(outcome.output.substr(listed + 30));
  int count = 0;
  line >> count;
  std::string frames_word;
  line >> frames_word;
  int unknown = 0;
  for (int t; line >> t;) {
    CHECK(tracks.visible.row(t).count() == 0);
    ++unknown;
  }
  CHECK(unknown == count);
  CHECK(count >= 5);  // the card edge-on in the hand at the end of the video
  for (int t = 0; t < 15; ++t) CHECK(tracks.visible.row(t).count() > 0);  // the slide is followed
}

TEST_CASE("hudor-track bounds its size arguments, the bound in the message, before any work", "[tracking][cli]") {
  // Issue 14: --grid 30000 took 9.5 GB and --grid 100000 ended in std::bad_alloc.
  for (const auto& [arguments, bound] : {std::pair<std::string, std::string>{"--grid 30000", "[2, 500]"}, {"--grid 100000", "[2, 500]"},
                                         {"--points 1000000", "[1, 10000]"}, {"--rate 1e9", "at most 1000"}}) {
    const Outcome outcome = track("--video v.mp4 --hsv 0,1,2:3,4,5 " + arguments + " --out " + quoted(scratch() / "t.npy"));
    INFO(arguments << ": " << outcome.output);
    CHECK(outcome.exit_code == 2);
    check_one_line_error(outcome, bound);
  }
}

TEST_CASE("hudor-track refuses an output below a regular file with one line naming it", "[tracking][cli]") {
  std::ofstream(scratch() / "plain") << "x";
  const Outcome outcome = track("--video v.mp4 --hsv 0,1,2:3,4,5 --out " + quoted(scratch() / "plain" / "t.npy"));
  CHECK(outcome.exit_code == 1);
  check_one_line_error(outcome, "is a file, not a folder");
  fs::remove_all(scratch());
}
