#pragma once
// Records a human demonstration from ROS topics into the project's demonstration folder
// (docs/demonstration_format.md), for hudor-retarget and hudor-train:
//
//   fingertips  geometry_msgs/PoseArray, in the headset frame, m: exactly four poses in the
//               order index, middle, ring, thumb (their orientation is not used); header.stamp
//               is the capture time (a VR headset app such as Open-Teach streams them at ~60 Hz)
//   camera      sensor_msgs/Image (rgb8, bgr8, mono8) + sensor_msgs/CameraInfo (K, D), header.stamp
//               the exposure time
//
// All stamps must be on one clock (ROS time, the headset's and the camera's synchronised); a
// message stamped 0, or not later than the one before it, is dropped and counted. Frames go to
// frames/NNNNNN.png as they arrive; finish() writes the other files, the pinch events being the
// first and the last fingertip sample (the whole recording is the demonstration).

#include <atomic>
#include <filesystem>
#include <mutex>
#include <string>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "hudor/retarget/demonstration.hpp"
#include "hudor/ros/camera.hpp"
#include "hudor/ros/error.hpp"
#include "hudor/ros/messages.hpp"
#include "hudor/ros/node.hpp"

namespace hudor::ros {

struct RecorderOptions {
  std::filesystem::path out_dir;                              ///< created; must not exist or be empty
  std::string fingertip_topic = "/hudor/headset/fingertips";  ///< geometry_msgs/PoseArray
  CameraTopics camera;
  std::string task;                                           ///< free text in demonstration.json
  retarget::Calibration calibration;                          ///< written as calibration.json
};

/// What the recorder has so far.
struct RecorderCounts {
  int fingertip_samples = 0;
  int frames = 0;
  int dropped = 0;  ///< messages stamped 0 or out of order
};

class DemonstrationRecorder {
 public:
  /// Subscribes on node's thread; throws RosError when out_dir exists and holds anything (a
  /// recording is never overwritten).
  DemonstrationRecorder(Node& node, RecorderOptions options) : options_(std::move(options)) {
    if (std::filesystem::exists(options_.out_dir) &&
        (!std::filesystem::is_directory(options_.out_dir) || !std::filesystem::is_empty(options_.out_dir)))
      throw RosError(options_.out_dir.string() + ": exists and is not an empty folder (a recording is never overwritten: choose another --out)");
    demo_.task = options_.task;
    demo_.calibration = options_.calibration;
    demo_.frames.source = retarget::FrameSource::images;
    demo_.frames.path = "frames";
    demo_.frames.image_extension = ".png";
    std::filesystem::create_directories(options_.out_dir / demo_.frames.path);
    auto& nh = node.handle();
    tips_sub_ = subscribe<PoseArrayMessage>(nh, options_.fingertip_topic, 100, [this](const PoseArrayMessage::ConstPtr& m) { on_tips(*m); });
    image_sub_ = subscribe<ImageMessage>(nh, options_.camera.image, 10, [this](const ImageMessage::ConstPtr& m) { on_image(*m); });
    info_sub_ = subscribe<CameraInfoMessage>(nh, options_.camera.info, 2, [this](const CameraInfoMessage::ConstPtr& m) { on_info(*m); });
  }
  DemonstrationRecorder(const DemonstrationRecorder&) = delete;
  DemonstrationRecorder& operator=(const DemonstrationRecorder&) = delete;
  ~DemonstrationRecorder() { stop(); }

  [[nodiscard]] RecorderCounts counts() const {
    std::lock_guard lock(mutex_);
    return {demo_.fingertips.size(), demo_.frames.size(), dropped_};
  }
  /// The first message that could not be used (empty when none): finish() refuses to write then.
  [[nodiscard]] std::string error() const {
    std::lock_guard lock(mutex_);
    return error_;
  }

  /// Stops recording and writes the demonstration's files; throws RosError (or RetargetError from
  /// the format's own checks) naming what is missing or wrong.
  retarget::Demonstration finish() {
    stop();
    std::lock_guard lock(mutex_);
    const std::string where = options_.out_dir.string() + ": ";
    if (!error_.empty()) throw RosError(where + "not written: " + error_);
    if (demo_.fingertips.size() < 2)
      throw RosError(where + std::to_string(demo_.fingertips.size()) + " fingertip samples on " + options_.fingertip_topic + ", need at least 2");
    if (demo_.frames.size() < 1) throw RosError(where + "no camera frame on " + options_.camera.image);
    if (!has_intrinsics_) throw RosError(where + "no camera info on " + options_.camera.info);
    demo_.fingertips.position_m = positions_.leftCols(demo_.fingertips.size());
    demo_.pinch = {demo_.fingertips.time_s.front(), demo_.fingertips.time_s.back()};
    retarget::write_demonstration(options_.out_dir, demo_);
    return demo_;
  }

 private:
  void stop() {
    tips_sub_.shutdown();
    image_sub_.shutdown();
    info_sub_.shutdown();
  }

  // A stamp the recording can use (non-zero, after the previous one), else the message is dropped.
  bool usable_stamp(double stamp_s, const std::vector<double>& times) {
    if (stamp_s > 0 && (times.empty() || stamp_s > times.back())) return true;
    ++dropped_;
    return false;
  }

  void on_tips(const PoseArrayMessage& m) {
    std::lock_guard lock(mutex_);
    if (!error_.empty()) return;
    if (m.poses.size() != retarget::k_num_fingertips) {
      error_ = options_.fingertip_topic + ": field 'poses': " + std::to_string(m.poses.size()) +
               " poses, expected 4 (index, middle, ring, thumb)";
      return;
    }
    const double t = m.header.stamp.toSec();
    if (!usable_stamp(t, demo_.fingertips.time_s)) return;
    const int k = demo_.fingertips.size();
    if (positions_.cols() <= k) positions_.conservativeResize(Eigen::NoChange, std::max<Eigen::Index>(64, 2 * positions_.cols()));
    for (int f = 0; f < retarget::k_num_fingertips; ++f) {
      const auto& p = m.poses[static_cast<std::size_t>(f)].position;
      positions_.col(k).segment<3>(3 * f) = Eigen::Vector3d(p.x, p.y, p.z);
    }
    if (!positions_.col(k).allFinite()) {
      error_ = options_.fingertip_topic + ": field 'poses[].position': a non-finite value in the sample stamped " + std::to_string(t);
      return;
    }
    demo_.fingertips.time_s.push_back(t);
  }

  void on_image(const ImageMessage& m) {
    std::lock_guard lock(mutex_);
    if (!error_.empty()) return;
    const double t = m.header.stamp.toSec();
    if (!usable_stamp(t, demo_.frames.time_s)) return;
    try {
      to_rgb_image(m, options_.camera.image, rgb_);
    } catch (const RosError& e) {
      error_ = e.what();
      return;
    }
    const cv::Mat view(rgb_.height, rgb_.width, CV_8UC3, rgb_.data.data());
    cv::cvtColor(view, bgr_, cv::COLOR_RGB2BGR);
    const auto file = options_.out_dir / demo_.frames.path / retarget::image_frame_name(demo_.frames.size(), demo_.frames.image_extension);
    if (!cv::imwrite(file.string(), bgr_)) {
      error_ = file.string() + ": cannot write the frame";
      return;
    }
    demo_.frames.time_s.push_back(t);
  }

  void on_info(const CameraInfoMessage& m) {
    std::lock_guard lock(mutex_);
    if (has_intrinsics_ || !error_.empty()) return;
    try {
      demo_.intrinsics = to_intrinsics(m, options_.camera.info);
      has_intrinsics_ = true;
    } catch (const RosError& e) {
      error_ = e.what();
    }
  }

  RecorderOptions options_;
  mutable std::mutex mutex_;
  retarget::Demonstration demo_;
  Eigen::Matrix<double, 3 * retarget::k_num_fingertips, Eigen::Dynamic> positions_;
  bool has_intrinsics_ = false;
  int dropped_ = 0;
  std::string error_;
  env::RgbImage rgb_;
  cv::Mat bgr_;
  ::ros::Subscriber tips_sub_, image_sub_, info_sub_;
};

}  // namespace hudor::ros
