// hudor-record-demo --out DIR --calibration FILE [--duration S] [--wait S] [--task NAME]
//                   [--fingertips TOPIC] [--image TOPIC] [--camera-info TOPIC] [--force]
// Records a human demonstration from ROS (the headset's fingertips as geometry_msgs/PoseArray in
// the headset frame: index, middle, ring, thumb; the camera's Image and CameraInfo; see
// include/hudor/ros/demonstration_recorder.hpp) into DIR in the demonstration format, which
// hudor-retarget and hudor-train read. Stops --duration seconds after the first fingertip sample,
// or on Ctrl-C (SIGINT or SIGTERM: the recording is finished and kept). Prints its counts once a second.
// The recording is written into a staging folder beside DIR and renamed into place when finished:
// DIR holds a whole demonstration or nothing (an error leaves no folder); a DIR that holds files is
// refused unless --force.

#include <chrono>
#include <iostream>
#include <thread>

#include "hudor/core/cleanup.hpp"
#include "hudor/core/files.hpp"
#include "hudor/core/app_main.hpp"
#include "hudor/retarget/calibration.hpp"
#include "hudor/ros/demonstration_recorder.hpp"

namespace {

constexpr const char* k_usage =
    "usage: hudor-record-demo --out DIR --calibration FILE [--duration S] [--wait S] [--task NAME]"
    " [--fingertips TOPIC] [--image TOPIC] [--camera-info TOPIC] [--force]";

int run(int argc, char** argv) {
  const hudor::Arguments args(argc, argv, {"--out", "--calibration", "--duration", "--wait", "--task", "--fingertips", "--image", "--camera-info"},
                                    {"--force"});
  hudor::ros::RecorderOptions options;
  const std::filesystem::path out = args.required("--out");
  options.calibration = hudor::retarget::load_calibration(args.required("--calibration"));
  options.task = args.text("--task", "");
  options.fingertip_topic = args.text("--fingertips", options.fingertip_topic);
  options.camera.image = args.text("--image", options.camera.image);
  options.camera.info = args.text("--camera-info", options.camera.info);
  const double duration_s = args.has("--duration") ? args.positive_at_most("--duration", 0, hudor::SizeBounds::duration_s) : 1e9;  // default: until Ctrl-C
  const double wait_s = args.positive_at_most("--wait", 30.0, hudor::SizeBounds::duration_s);
  hudor::check_output_not_input<hudor::ros::RosError>(out, "--out", args.required("--calibration"), "--calibration", true);
  hudor::StagedDirectory staged(out, args.has("--force"), "--out");
  options.out_dir = staged.path();

  hudor::ros::Node node("hudor_record_demo");
  hudor::ros::DemonstrationRecorder recorder(node, options);
  using Clock = std::chrono::steady_clock;
  const auto started = Clock::now();
  std::cerr << "hudor-record-demo: waiting for " << options.fingertip_topic << " and " << options.camera.image << "\n";
  auto first_sample = Clock::time_point::max();
  auto next_report = started + std::chrono::seconds(1);
  while (!hudor::stop_requested()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const auto now = Clock::now();
    const hudor::ros::RecorderCounts c = recorder.counts();
    if (!recorder.error().empty()) break;
    if (c.fingertip_samples > 0 && first_sample == Clock::time_point::max()) first_sample = now;
    if (first_sample == Clock::time_point::max() && now - started > std::chrono::duration<double>(wait_s))
      throw hudor::ros::RosError("no fingertip sample on " + options.fingertip_topic + " within --wait " + std::to_string(wait_s) + " s");
    if (first_sample != Clock::time_point::max() && now - first_sample >= std::chrono::duration<double>(duration_s)) break;
    if (now >= next_report) {
      std::cerr << "hudor-record-demo: " << c.fingertip_samples << " fingertip samples, " << c.frames << " frames, " << c.dropped << " dropped\n";
      next_report += std::chrono::seconds(1);
    }
  }
  const hudor::retarget::Demonstration demo = recorder.finish();
  staged.commit();
  const hudor::ros::RecorderCounts c = recorder.counts();
  std::cout << "hudor-record-demo: " << c.fingertip_samples << " fingertip samples over " << demo.pinch.end_s - demo.pinch.start_s << " s, "
            << c.frames << " frames, " << c.dropped << " messages dropped (stamp 0 or out of order) -> " << out.string() << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return hudor::run_main("hudor-record-demo", k_usage, argc, argv, run, hudor::Signals::stop_at_safe_point); }
