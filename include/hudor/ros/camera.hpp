#pragma once
// The camera as two ROS topics: sensor_msgs/Image (rgb8, bgr8 or mono8) and sensor_msgs/CameraInfo
// (the pinhole K of the rectified stream). CameraFeed keeps the latest of each, converted to the
// environment's RgbImage, and stamps a frame on the bridge's steady clock at its exposure: the
// receipt time less the transport delay the header stamp shows (header on ROS time).

#include <condition_variable>
#include <cstring>
#include <limits>
#include <mutex>
#include <string>

#include <ros/ros.h>

#include "hudor/env/environment.hpp"
#include "hudor/ros/clock.hpp"
#include "hudor/ros/error.hpp"
#include "hudor/ros/messages.hpp"
#include "hudor/ros/node.hpp"

namespace hudor::ros {

struct CameraTopics {
  std::string image = "/camera/color/image_raw";
  std::string info = "/camera/color/camera_info";
};

/// An Image message as 8-bit RGB into out (reusing its buffer); throws RosError naming the topic,
/// the field and the value for an encoding other than rgb8, bgr8, mono8 or a size that does not add up.
inline void to_rgb_image(const ImageMessage& msg, const std::string& topic, env::RgbImage& out) {
  int channels = 0;
  if (msg.encoding == "rgb8" || msg.encoding == "bgr8") channels = 3;
  else if (msg.encoding == "mono8") channels = 1;
  else throw RosError(topic + ": field 'encoding': value '" + to_std_string(msg.encoding) + "' is not rgb8, bgr8 or mono8");
  if (msg.width == 0 || msg.height == 0)
    throw RosError(topic + ": fields 'width', 'height': an empty image (" + std::to_string(msg.width) + " x " + std::to_string(msg.height) + ")");
  if (msg.step < msg.width * static_cast<unsigned>(channels))
    throw RosError(topic + ": field 'step': value " + std::to_string(msg.step) + " is less than width * " + std::to_string(channels));
  if (msg.data.size() < static_cast<std::size_t>(msg.step) * msg.height)
    throw RosError(topic + ": field 'data': " + std::to_string(msg.data.size()) + " bytes, step * height = " +
                   std::to_string(static_cast<std::size_t>(msg.step) * msg.height));
  const int w = static_cast<int>(msg.width), h = static_cast<int>(msg.height);
  out.width = w;
  out.height = h;
  out.data.resize(static_cast<std::size_t>(w) * h * 3);
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* row = msg.data.data() + static_cast<std::size_t>(y) * msg.step;
    std::uint8_t* dst = out.pixel(0, y);
    if (msg.encoding == "rgb8") {
      std::memcpy(dst, row, static_cast<std::size_t>(w) * 3);
    } else if (msg.encoding == "bgr8") {
      for (int x = 0; x < w; ++x) {
        dst[3 * x] = row[3 * x + 2];
        dst[3 * x + 1] = row[3 * x + 1];
        dst[3 * x + 2] = row[3 * x];
      }
    } else {
      for (int x = 0; x < w; ++x) dst[3 * x] = dst[3 * x + 1] = dst[3 * x + 2] = row[x];
    }
  }
}

/// The intrinsics of a CameraInfo message (K row-major: fx 0 cx / 0 fy cy / 0 0 1; D the distortion
/// coefficients); throws RosError naming the topic and the field for a non-positive size or focal length.
[[nodiscard]] inline CameraIntrinsics to_intrinsics(const CameraInfoMessage& msg, const std::string& topic) {
  CameraIntrinsics k;
  k.width_px = static_cast<int>(msg.width);
  k.height_px = static_cast<int>(msg.height);
  k.fx_px = msg.K[0];
  k.cx_px = msg.K[2];
  k.fy_px = msg.K[4];
  k.cy_px = msg.K[5];
  k.distortion.assign(msg.D.begin(), msg.D.end());
  if (k.width_px <= 0 || k.height_px <= 0)
    throw RosError(topic + ": fields 'width', 'height': " + std::to_string(k.width_px) + " x " + std::to_string(k.height_px) + " is empty");
  if (!(k.fx_px > 0) || !(k.fy_px > 0))
    throw RosError(topic + ": field 'K': focal lengths fx = " + std::to_string(k.fx_px) + ", fy = " + std::to_string(k.fy_px) + " must be positive");
  return k;
}

/// The latest image and camera info of a camera, received on a Node's thread, read from any other.
class CameraFeed {
 public:
  CameraFeed(::ros::NodeHandle& handle, CameraTopics topics, const SteadySeconds& clock) : topics_(std::move(topics)), clock_(clock) {
    image_sub_ = subscribe<ImageMessage>(handle, topics_.image, 2, [this](const ImageMessage::ConstPtr& m) { on_image(m); });
    info_sub_ = subscribe<CameraInfoMessage>(handle, topics_.info, 2, [this](const CameraInfoMessage::ConstPtr& m) { on_info(m); });
  }
  CameraFeed(const CameraFeed&) = delete;
  CameraFeed& operator=(const CameraFeed&) = delete;
  ~CameraFeed() {
    image_sub_.shutdown();
    info_sub_.shutdown();
  }

  [[nodiscard]] const CameraTopics& topics() const { return topics_; }

  /// Waits until a frame exposed after `after_s` (bridge clock) and a camera info are there, at
  /// most timeout_s; throws RosError naming the topic that stayed quiet.
  void wait(double after_s, double timeout_s) const {
    std::unique_lock lock(mutex_);
    const auto fresh = [&] { return !frame_.image.empty() && frame_.stamp_s > after_s; };
    if (!changed_.wait_until(lock, clock_.at(clock_.now() + timeout_s), [&] { return fresh() && has_info_; }))
      throw RosError((fresh() ? topics_.info : topics_.image) + ": no message within " + std::to_string(timeout_s) +
                     " s (is the camera driver running, and publishing on this topic?)");
  }

  /// Copies the latest frame into out (reusing its buffer); throws RosError for a message it could not use.
  void latest(env::CameraFrame& out) const {
    std::lock_guard lock(mutex_);
    if (!error_.empty()) throw RosError(error_);
    if (frame_.image.empty()) throw RosError(topics_.image + ": no image received yet");
    out.stamp_s = frame_.stamp_s;
    out.image.width = frame_.image.width;
    out.image.height = frame_.image.height;
    out.image.data.assign(frame_.image.data.begin(), frame_.image.data.end());
  }
  /// The latest intrinsics; throws RosError when none came or they disagree with the image size.
  [[nodiscard]] env::CameraIntrinsics intrinsics() const {
    std::lock_guard lock(mutex_);
    if (!error_.empty()) throw RosError(error_);
    if (!has_info_) throw RosError(topics_.info + ": no camera info received yet");
    if (!frame_.image.empty() && (frame_.image.width != intrinsics_.width_px || frame_.image.height != intrinsics_.height_px))
      throw RosError(topics_.info + ": fields 'width', 'height': " + std::to_string(intrinsics_.width_px) + " x " +
                     std::to_string(intrinsics_.height_px) + " but the images on " + topics_.image + " are " + std::to_string(frame_.image.width) +
                     " x " + std::to_string(frame_.image.height));
    return intrinsics_;
  }

 private:
  void on_image(const ImageMessage::ConstPtr& msg) {
    const double received_s = clock_.now();
    double delay_s = 0;
    if (!msg->header.stamp.isZero()) {
      delay_s = (::ros::Time::now() - msg->header.stamp).toSec();
      if (!(delay_s >= 0 && delay_s < 1.0)) delay_s = 0;  // another machine's clock: take the receipt time
    }
    try {
      to_rgb_image(*msg, topics_.image, staging_);
    } catch (const RosError& e) {
      std::lock_guard lock(mutex_);
      error_ = e.what();
      return;
    }
    {
      std::lock_guard lock(mutex_);
      std::swap(frame_.image, staging_);
      frame_.stamp_s = received_s - delay_s;
      error_.clear();
    }
    changed_.notify_all();
  }
  void on_info(const CameraInfoMessage::ConstPtr& msg) {
    try {
      const env::CameraIntrinsics k = to_intrinsics(*msg, topics_.info);
      std::lock_guard lock(mutex_);
      intrinsics_ = k;
      has_info_ = true;
    } catch (const RosError& e) {
      std::lock_guard lock(mutex_);
      error_ = e.what();
    }
    changed_.notify_all();
  }

  CameraTopics topics_;
  const SteadySeconds& clock_;
  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  env::CameraFrame frame_;
  env::RgbImage staging_;  // converted on the callback thread, then swapped in
  env::CameraIntrinsics intrinsics_;
  bool has_info_ = false;
  std::string error_;
  ::ros::Subscriber image_sub_, info_sub_;
};

}  // namespace hudor::ros
