#pragma once
// The calibration capture on the robot (hudor-calibrate --live): the arm, through the safety layer
// at a reduced speed, to poses about the one the operator left it in (where the camera sees the
// hand marker beside the table marker), a camera frame and the arm's joint angles at each once the
// arm is still, and the headset's views of the table marker all along; the arm back where it was at
// the end. What it captures is a vision::CalibrationCapture (the capture folder's content), which
// vision::calibrate_from_capture turns into the calibration.
//
//   the camera            Image + CameraInfo (RosEnvironmentOptions::camera)
//   the arm and the hand  joint states, the arm's velocity stream (RosEnvironmentOptions::arm, hand)
//   the headset           the table marker in the headset frame (geometry_msgs/PoseStamped,
//                         LiveCaptureOptions::headset_marker_topic): H_WO, the capture's headset views
//
// With start_arm, the arm is first moved to that pose (and back where it was at the end). A pose is
// drawn as the start plus a uniform offset in [-spread_rad, spread_rad] on each moved
// joint (seeded: the same seed moves the arm the same way), and drawn again when it leaves the joint
// limits. A frame where either marker is not seen is not kept (said on the progress line) and
// another pose is drawn, at most max_attempts in all. The motion passes env::SafetyLayer: the
// model's joint limits, velocity_fraction of its velocity limits, and the watchdog on the joint
// states; the hand is held where it was.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>
#include <ros/ros.h>

#include "hudor/core/cleanup.hpp"
#include "hudor/core/random.hpp"
#include "hudor/env/safety.hpp"
#include "hudor/kinematics/configuration.hpp"
#include "hudor/ros/error.hpp"
#include "hudor/ros/joint_map.hpp"
#include "hudor/ros/messages.hpp"
#include "hudor/ros/node.hpp"
#include "hudor/ros/ros_environment.hpp"
#include "hudor/vision/aruco.hpp"
#include "hudor/vision/calibration_capture.hpp"

namespace hudor::ros {

struct LiveCaptureOptions {
  RosEnvironmentOptions environment = default_environment();  ///< the topics, the node name, the stream's speed
  std::string headset_marker_topic = "/hudor/headset/table_marker";  ///< geometry_msgs/PoseStamped: H_WO
  int poses = 12;                            ///< frames to keep
  int max_attempts = 36;                     ///< poses tried in all before giving up
  /// The arm's pose to calibrate about (rad, the arm feed's order): the arm is moved there first and
  /// back to where it was at the end. Empty: about where it is.
  std::vector<double> start_arm;
  std::vector<int> moved_joints = {0, 3, 4, 5};  ///< positions in the arm feed (joints 1, 4, 5 and 6 of the JACO2)
  double spread_rad = 0.2;                   ///< each moved joint within this of the start
  double velocity_fraction = 0.2;            ///< the motions at this fraction of the model's velocity limits
  double settle_s = 0.6;                     ///< the arm held at the pose this long before its frame
  double still_rad = 0.002;                  ///< ... and moving less than this over the last control period
  double settle_timeout_s = 10.0;            ///< a pose where the arm is not still by then is an error
  int min_headset_views = 20;                ///< fewer views of the table marker from the headset are an error
  double max_observation_age_s = 0.5;        ///< the watchdog: older joint states stop the motion
  std::uint64_t seed = 0;
  vision::CalibrationChainOptions chain;     ///< the markers' ids and the detector (a frame is kept when both are seen)

  [[nodiscard]] static RosEnvironmentOptions default_environment() {
    RosEnvironmentOptions o;
    o.node_name = "hudor_calibrate";
    o.control_period_s = 0.1;
    o.velocity_scale = 0.3;  // the stream's own cap, above velocity_fraction: the motion is not slowed twice
    return o;
  }
};

/// One line of progress: the attempt, the poses kept so far, and what happened.
struct LiveCaptureProgress {
  int attempt = 0;
  int kept = 0;
  std::string what;
};

/// H (a geometry_msgs/Pose) as an isometry; throws RosError naming the topic for a non-finite value
/// or a quaternion that is not of unit length.
template <class PoseMessage>
[[nodiscard]] Eigen::Isometry3d pose_from_message(const PoseMessage& p, const std::string& topic) {
  const Eigen::Vector3d t(p.position.x, p.position.y, p.position.z);
  const Eigen::Quaterniond q(p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z);
  if (!t.allFinite() || !q.coeffs().allFinite())
    throw RosError(topic + ": field 'pose': a non-finite value");
  if (!(std::abs(q.norm() - 1.0) < 1e-3))
    throw RosError(topic + ": field 'pose.orientation': not a unit quaternion (norm " + std::to_string(q.norm()) + ")");
  return Eigen::Translation3d(t) * q.normalized();
}

/// Captures the calibration frames on the robot (see the file comment). progress is called once per
/// pose tried. Stops (RosError) on a stop signal (core/cleanup.hpp) after holding the arm.
template <RobotModel Robot>
[[nodiscard]] vision::CalibrationCapture capture_calibration_live(const LiveCaptureOptions& options,
                                                                  const std::function<void(const LiveCaptureProgress&)>& progress) {
  if (options.poses < 3) throw RosError("LiveCaptureOptions: field 'poses' = " + std::to_string(options.poses) + ": at least 3 arm poses are needed");
  if (options.max_attempts < options.poses)
    throw RosError("LiveCaptureOptions: field 'max_attempts' = " + std::to_string(options.max_attempts) + " is below 'poses'");
  for (const auto& [field, value] : {std::pair{"spread_rad", options.spread_rad}, std::pair{"settle_s", options.settle_s},
                                     std::pair{"still_rad", options.still_rad}, std::pair{"settle_timeout_s", options.settle_timeout_s},
                                     std::pair{"max_observation_age_s", options.max_observation_age_s}})
    if (!(value > 0) || !std::isfinite(value)) throw RosError(std::string("LiveCaptureOptions: field '") + field + "' = " + std::to_string(value) + " is not positive");
  const std::vector<std::string>& arm_joints = options.environment.arm.joints.model;
  const JointNameMap<Robot> arm_map(options.environment.arm.joints, "arm feed (" + options.environment.arm.state_topic + ")");
  std::vector<int> moved;  // model indices
  for (const int k : options.moved_joints) {
    if (k < 0 || k >= arm_map.size())
      throw RosError("LiveCaptureOptions: field 'moved_joints': " + std::to_string(k) + " is not a position in the arm feed (" +
                     std::to_string(arm_map.size()) + " joints)");
    moved.push_back(arm_map.model_index(k));
  }

  // The headset's views of the table marker, from before the first motion on.
  std::mutex mutex;
  retarget::PoseStream views;
  std::string view_error;
  Node node(options.environment.node_name, options.environment.connect_timeout_s);
  const ::ros::Subscriber views_sub =
      subscribe<PoseStampedMessage>(node.handle(), options.headset_marker_topic, 100, [&](const PoseStampedMessage::ConstPtr& m) {
        std::lock_guard lock(mutex);
        if (!view_error.empty()) return;
        const double t = m->header.stamp.toSec();
        if (!(t > 0) || (!views.time_s.empty() && !(t > views.time_s.back()))) return;  // unstamped or out of order: not a view
        try {
          views.pose.push_back(pose_from_message(m->pose, options.headset_marker_topic));
          views.time_s.push_back(t);
        } catch (const RosError& e) {
          view_error = e.what();
        }
      });
  RosEnvironment<Robot> env(options.environment);  // connects, and waits for the joint states and a frame

  env::SafetyLimits<Robot> limits = env::SafetyLimits<Robot>::from_model(options.environment.control_period_s);
  limits.max_observation_age_s = options.max_observation_age_s;
  env::SafetyLayer<RosEnvironment<Robot>> safety(env, limits);
  const Configuration<Robot> initial = env.observe().q;
  Configuration<Robot> start = initial.cwiseMax(limits.lower).cwiseMin(limits.upper);  // the hand held where it was, within its limits
  if (!options.start_arm.empty()) {
    if (static_cast<int>(options.start_arm.size()) != arm_map.size())
      throw RosError("LiveCaptureOptions: field 'start_arm': " + std::to_string(options.start_arm.size()) + " angles for the arm's " +
                     std::to_string(arm_map.size()) + " joints");
    for (int k = 0; k < arm_map.size(); ++k) start[arm_map.model_index(k)] = options.start_arm[static_cast<std::size_t>(k)];
    env::SafetyReport<Robot> report;
    env::check_command(limits, start, start, report);  // the limits alone, before any motion
    if (report.refused()) throw RosError("LiveCaptureOptions: field 'start_arm' is " + report.describe());
    safety.move_to(start, options.velocity_fraction, "hudor-calibrate --live", "the motion to the start pose");
  }
  const vision::MarkerDetector detector(options.chain.detector);

  vision::CalibrationCapture capture;
  capture.intrinsics = env.camera().intrinsics;
  capture.joint_names = arm_joints;
  SplitMix64 rng(options.seed);
  const auto check_stop = [&] {
    if (stop_requested()) throw RosError("the capture was stopped (a signal) before its " + std::to_string(options.poses) + " poses");
  };
  // Holds the arm at q until it has been held settle_s and moved less than still_rad over the last
  // period, then until a frame exposed after that; returns the frame (BGR) and the arm's angles.
  const auto still_frame = [&](const Configuration<Robot>& q, cv::Mat& bgr, Eigen::VectorXd& arm_q) {
    const double begin_s = env.time_s();
    Configuration<Robot> before = env.observe().q;
    for (;;) {
      check_stop();
      const auto& report = safety.send_joint_targets(q);
      if (report.refused()) throw env::SafetyError("hudor-calibrate --live: holding the pose was " + report.describe());
      const Configuration<Robot> now = env.observe().q;
      double moved_rad = 0;  // the arm's joints: the hand's fingers may shiver, not the marker
      for (int k = 0; k < arm_map.size(); ++k) moved_rad = std::max(moved_rad, std::abs(now[arm_map.model_index(k)] - before[arm_map.model_index(k)]));
      const bool still = moved_rad < options.still_rad;
      before = now;
      if (still && env.time_s() - begin_s >= options.settle_s) break;
      if (env.time_s() - begin_s > options.settle_timeout_s)
        throw RosError(options.environment.arm.state_topic + ": the arm is not still " + std::to_string(options.settle_timeout_s) +
                       " s after reaching the pose (moving more than " + std::to_string(options.still_rad) + " rad a period)");
    }
    const double settled_s = env.time_s();
    for (;;) {
      check_stop();
      const env::CameraFrame& frame = env.camera_frame();
      if (frame.stamp_s > settled_s) {
        const cv::Mat view(frame.image.height, frame.image.width, CV_8UC3, const_cast<std::uint8_t*>(frame.image.data.data()));
        cv::cvtColor(view, bgr, cv::COLOR_RGB2BGR);
        break;
      }
      if (env.time_s() - settled_s > options.environment.connect_timeout_s)
        throw RosError(options.environment.camera.image + ": no frame within " + std::to_string(options.environment.connect_timeout_s) + " s");
      static_cast<void>(safety.send_joint_targets(q));  // one more period at the pose
    }
    const Configuration<Robot> measured = env.observe().q;
    arm_q.resize(arm_map.size());
    for (int k = 0; k < arm_map.size(); ++k) arm_q[k] = measured[arm_map.model_index(k)];
  };

  for (int attempt = 0; static_cast<int>(capture.frames.size()) < options.poses; ++attempt) {
    if (attempt == options.max_attempts)
      throw RosError("hudor-calibrate --live: " + std::to_string(capture.frames.size()) + " of " + std::to_string(options.poses) +
                     " poses kept after " + std::to_string(attempt) +
                     " tries: the markers are not both seen from enough poses (start with the hand marker in view, facing the camera, or lower spread_rad)");
    Configuration<Robot> q = start;
    if (attempt > 0)
      for (int draw = 0;; ++draw) {
        q = start;
        for (const int i : moved) q[i] += rng.uniform(-options.spread_rad, options.spread_rad);
        bool inside = true;
        for (const int i : moved) inside = inside && q[i] >= Robot::lower_limits[static_cast<std::size_t>(i)] && q[i] <= Robot::upper_limits[static_cast<std::size_t>(i)];
        if (inside) break;
        if (draw == 100) throw RosError("hudor-calibrate --live: no pose within the joint limits about the start: move the arm away from its limits");
      }
    check_stop();
    safety.move_to(q, options.velocity_fraction, "hudor-calibrate --live", "the motion to pose " + std::to_string(attempt));
    cv::Mat bgr;
    Eigen::VectorXd arm_q;
    still_frame(q, bgr, arm_q);
    const bool table = detector.detect(bgr, options.chain.table_id).has_value();
    const bool hand = detector.detect(bgr, options.chain.hand_id).has_value();
    LiveCaptureProgress p{attempt, static_cast<int>(capture.frames.size()), ""};
    if (table && hand) {
      capture.frames.push_back(bgr);
      capture.arm_q.push_back(arm_q);
      p.kept = static_cast<int>(capture.frames.size());
      p.what = "kept";
    } else {
      p.what = std::string("not kept: ") + (table ? "" : "the table marker") + (table || hand ? "" : " and ") + (hand ? "" : "the hand marker") + " not seen";
    }
    progress(p);
  }
  safety.move_to(initial, options.velocity_fraction, "hudor-calibrate --live", "the motion back to where the arm was");
  cv::Mat last;
  Eigen::VectorXd ignored;
  still_frame(initial, last, ignored);
  {
    std::lock_guard lock(mutex);
    if (!view_error.empty()) throw RosError(view_error);
    capture.headset_marker = views;
  }
  if (capture.headset_marker.size() < options.min_headset_views)
    throw RosError(options.headset_marker_topic + ": " + std::to_string(capture.headset_marker.size()) + " views of the table marker from the headset, " +
                   std::to_string(options.min_headset_views) + " needed (is the headset streaming the marker's pose?)");
  return capture;
}

}  // namespace hudor::ros
