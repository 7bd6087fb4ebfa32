// hudor-record-demo against a real ROS master on loopback: a publisher in the test streams the
// headset's fingertips (PoseArray, 60 Hz) and a camera (Image + CameraInfo, 15 Hz) with known
// stamps; the recording is a demonstration folder that the loader accepts sample for sample and
// that hudor-retarget turns into a joint trajectory.

#include <cmath>
#include <fstream>
#include <string>

#include <catch2/catch.hpp>

#include "hudor/retarget/calibration.hpp"
#include "hudor/retarget/demonstration.hpp"
#include "hudor/vision/demonstration_frames.hpp"
#include "ros_test_support.hpp"

namespace {

using namespace hudor::test::bridge;
namespace fs = std::filesystem;
namespace rt = hudor::retarget;

constexpr double k_tip_rate_hz = 60.0;
constexpr double k_frame_rate_hz = 15.0;
constexpr double k_t0_s = 1000.0;  // the stamps' origin (ROS time of the headset's clock)

// The fingertips of sample k (headset frame = robot base frame under the identity calibration):
// the hand's FK along a small reachable motion.
hudor::TipPositions<Robot> tips(int k) {
  Configuration q = home();
  for (int j = 6; j < Robot::dof; ++j) q[j] += 0.1 * std::sin(0.05 * k + j);
  return Robot::tip_positions(q);
}

struct Publisher {
  explicit Publisher(hr::Node& node) {
    auto& nh = node.handle();
    tip_pub = nh.advertise<hr::PoseArrayMessage>("/hudor/headset/fingertips", 100);
    image_pub = nh.advertise<hr::ImageMessage>("/camera/color/image_raw", 10);
    info_pub = nh.advertise<hr::CameraInfoMessage>("/camera/color/camera_info", 10);
  }
  void tip(int k) {
    hr::PoseArrayMessage m;
    m.header.stamp = ros::Time(k_t0_s + k / k_tip_rate_hz);
    m.header.frame_id = "headset";
    const auto p = tips(k);
    for (int f = 0; f < 4; ++f) {
      geometry_msgs::Pose_<hr::RosAllocator<void>> pose;
      pose.position.x = p(0, f);
      pose.position.y = p(1, f);
      pose.position.z = p(2, f);
      pose.orientation.w = 1.0;
      m.poses.push_back(pose);
    }
    tip_pub.publish(m);
  }
  void frame(int j) {
    hr::ImageMessage m;
    m.header.stamp = ros::Time(k_t0_s + j / k_frame_rate_hz);
    m.width = 64;
    m.height = 48;
    m.encoding = "rgb8";
    m.step = 64 * 3;
    m.data.assign(64 * 48 * 3, static_cast<std::uint8_t>(j % 256));
    image_pub.publish(m);
    hr::CameraInfoMessage info;
    info.header.stamp = m.header.stamp;
    info.width = 64;
    info.height = 48;
    info.K = {50.0, 0.0, 32.0, 0.0, 51.0, 24.0, 0.0, 0.0, 1.0};
    info.D = {0.01, -0.02, 0.0, 0.0, 0.0};
    info_pub.publish(info);
  }
  ros::Publisher tip_pub, image_pub, info_pub;
};

fs::path identity_calibration(const fs::path& dir) {
  const fs::path file = dir / "calibration.json";
  rt::save_calibration(file, rt::Calibration{});
  return file;
}

}  // namespace

TEST_CASE("ros: hudor-record-demo writes the published fingertips and frames, with their stamps, and hudor-retarget reads them",
          "[ros][apps]") {
  hudor::test::RosMaster master;
  const fs::path dir = hudor::test::process_scratch_dir("hudor_record_demo");
  fs::remove_all(dir / "demo");
  const fs::path calibration = identity_calibration(dir);
  hudor::test::ChildProcess recorder(
      {HUDOR_RECORD_DEMO_EXE, "--out", (dir / "demo").string(), "--calibration", calibration.string(), "--duration", "1.5", "--task", "card_sliding"});
  hr::Node node("hudor_record_test");
  Publisher publisher(node);
  int status = -1;
  int published_frames = 0;
  for (int k = 0; k < 20 * 60 && status < 0; ++k) {
    publisher.tip(k);
    if (k % 4 == 0) publisher.frame(published_frames++);
    std::this_thread::sleep_for(std::chrono::duration<double>(1.0 / k_tip_rate_hz));
    status = recorder.wait(0.0);
  }
  if (status < 0) status = recorder.wait(10.0);
  REQUIRE(status == 0);

  const rt::Demonstration demo = rt::load_demonstration(dir / "demo");
  hudor::vision::check_demonstration_frames(dir / "demo", demo);
  CHECK(demo.task == "card_sliding");
  // 1.5 s of a 60 Hz stream, each sample where and when it was published.
  const int n = demo.fingertips.size();
  CHECK(n >= 60);
  CHECK(n <= 110);
  for (int s = 0; s < n; ++s) {
    const double t = demo.fingertips.time_s[static_cast<std::size_t>(s)];
    const int k = static_cast<int>(std::lround((t - k_t0_s) * k_tip_rate_hz));
    INFO("sample " << s << " at " << t << " s");
    REQUIRE(t == Approx(k_t0_s + k / k_tip_rate_hz).margin(1e-6));
    CHECK((demo.fingertips.position_m.col(s).reshaped(3, 4) - tips(k)).cwiseAbs().maxCoeff() < 1e-12);
  }
  CHECK(demo.pinch.start_s == demo.fingertips.time_s.front());
  CHECK(demo.pinch.end_s == demo.fingertips.time_s.back());
  // The frames and the camera's intrinsics and distortion.
  CHECK(demo.frames.size() >= 10);
  for (int j = 0; j < demo.frames.size(); ++j) {
    const double t = demo.frames.time_s[static_cast<std::size_t>(j)];
    CHECK((t - k_t0_s) * k_frame_rate_hz == Approx(std::round((t - k_t0_s) * k_frame_rate_hz)).margin(1e-4));
  }
  CHECK(demo.intrinsics.width_px == 64);
  CHECK(demo.intrinsics.fy_px == 51.0);
  CHECK(demo.intrinsics.distortion.size() == 5);
  // Recorded beside --out and renamed into place: no staging folder is left.
  for (const auto& entry : fs::directory_iterator(dir)) CHECK_FALSE(entry.path().filename().string().ends_with(".tmp"));

  hudor::test::ChildProcess retarget({HUDOR_RETARGET_EXE, "--demo", (dir / "demo").string(), "--calibration", calibration.string(), "--out",
                                      (dir / "trajectory.csv").string()});
  REQUIRE(retarget.wait(120.0) == 0);
  std::ifstream csv(dir / "trajectory.csv");
  std::string line;
  int rows = 0;
  while (std::getline(csv, line)) rows += !line.empty() && line[0] != '#';
  CHECK(rows >= 7);  // a header and one row per 5 Hz step of about 1.5 s
}

TEST_CASE("ros: hudor-record-demo never records over an existing folder", "[ros][apps]") {
  hudor::test::RosMaster master;
  const fs::path dir = hudor::test::process_scratch_dir("hudor_record_demo_existing");
  fs::create_directories(dir / "demo");
  std::ofstream(dir / "demo" / "notes.txt") << "mine\n";
  hudor::test::ChildProcess recorder({HUDOR_RECORD_DEMO_EXE, "--out", (dir / "demo").string(), "--calibration",
                                      identity_calibration(dir).string(), "--duration", "1"});
  CHECK(recorder.wait(30.0) == 1);
  std::ifstream notes(dir / "demo" / "notes.txt");
  std::string text;
  std::getline(notes, text);
  CHECK(text == "mine");
}

TEST_CASE("ros: hudor-record-demo leaves no folder when the recording fails", "[ros][apps]") {
  hudor::test::RosMaster master;
  const fs::path dir = hudor::test::process_scratch_dir("hudor_record_demo_failed");
  fs::remove_all(dir / "demo");
  // Nothing is published: no fingertip sample within --wait.
  hudor::test::ChildProcess recorder({HUDOR_RECORD_DEMO_EXE, "--out", (dir / "demo").string(), "--calibration",
                                      identity_calibration(dir).string(), "--wait", "1", "--duration", "1"});
  CHECK(recorder.wait(30.0) == 1);
  CHECK_FALSE(fs::exists(dir / "demo"));
  for (const auto& entry : fs::directory_iterator(dir)) CHECK_FALSE(entry.path().filename().string().ends_with(".tmp"));
}
