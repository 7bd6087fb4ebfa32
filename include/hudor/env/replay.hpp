#pragma once
// Recording and replaying a session (joint states, camera frames, commands) through the
// Environment interface: SessionRecorder wraps any Environment and records what passes through it;
// ReplayEnvironment plays a RecordedSession back on the same clock, for tests and for debugging a
// real run offline. session_io.hpp saves and loads sessions.

#include <algorithm>
#include <sstream>
#include <utility>
#include <vector>

#include "hudor/env/environment.hpp"

namespace hudor::env {

/// A joint position command (rad) and the time it was sent.
template <RobotModel Robot>
struct TimedJointTargets {
  double stamp_s = 0.0;
  Configuration<Robot> q_target;
};

/// One recorded session: every sequence in increasing stamp order.
template <RobotModel Robot>
struct RecordedSession {
  CameraInfo camera;
  Eigen::Isometry3d H_RW = Eigen::Isometry3d::Identity();
  double control_period_s = 0.0;
  std::vector<RobotObservation<Robot>> joint_states;
  std::vector<CameraFrame> frames;
  std::vector<TimedJointTargets<Robot>> commands;

  /// Throws EnvError naming the first inconsistency (empty streams, stamps out of order).
  void validate() const {
    auto fail = [](const std::string& what) { throw EnvError("RecordedSession: " + what); };
    if (!(control_period_s > 0.0)) fail("control_period_s = " + std::to_string(control_period_s) + " is not positive");
    if (joint_states.empty()) fail("no joint states");
    if (frames.empty()) fail("no camera frames");
    for (std::size_t i = 1; i < joint_states.size(); ++i)
      if (!(joint_states[i].stamp_s > joint_states[i - 1].stamp_s))
        fail("joint_states[" + std::to_string(i) + "].stamp_s = " + std::to_string(joint_states[i].stamp_s) +
             " does not increase");
    for (std::size_t i = 1; i < frames.size(); ++i)
      if (!(frames[i].stamp_s > frames[i - 1].stamp_s))
        fail("frames[" + std::to_string(i) + "].stamp_s = " + std::to_string(frames[i].stamp_s) + " does not increase");
  }
};

/// Wraps an Environment (by reference), models Environment, and records every joint state and
/// frame it hands out and every command it forwards. reset() starts a new recording.
template <Environment Env>
class SessionRecorder {
 public:
  using Robot = typename Env::Robot;
  static constexpr bool resets_instantly = ResetsInstantly<Env>;

  explicit SessionRecorder(Env& env) : env_(env) { start(); }

  RobotObservation<Robot> reset(const ResetState<Robot>& state) {
    RobotObservation<Robot> obs = env_.reset(state);
    start();
    record(obs);
    return obs;
  }
  RobotObservation<Robot> observe() {
    RobotObservation<Robot> obs = env_.observe();
    record(obs);
    return obs;
  }
  void send_joint_targets(const Configuration<Robot>& q_target) {
    session_.commands.push_back({env_.time_s(), q_target});
    env_.send_joint_targets(q_target);
  }
  const CameraFrame& camera_frame() {
    const CameraFrame& frame = env_.camera_frame();
    if (session_.frames.empty() || frame.stamp_s > session_.frames.back().stamp_s) session_.frames.push_back(frame);
    return frame;
  }
  [[nodiscard]] CameraInfo camera() const { return env_.camera(); }
  [[nodiscard]] Eigen::Isometry3d robot_base_pose() const { return env_.robot_base_pose(); }
  [[nodiscard]] double control_period_s() const { return env_.control_period_s(); }
  [[nodiscard]] double time_s() const { return env_.time_s(); }

  [[nodiscard]] const RecordedSession<Robot>& session() const { return session_; }
  /// Hands the recording over and starts a new one.
  [[nodiscard]] RecordedSession<Robot> take_session() {
    RecordedSession<Robot> out = std::move(session_);
    start();
    return out;
  }

 private:
  void start() {
    session_ = {};
    session_.camera = env_.camera();
    session_.H_RW = env_.robot_base_pose();
    session_.control_period_s = env_.control_period_s();
  }
  void record(const RobotObservation<Robot>& obs) {
    if (session_.joint_states.empty() || obs.stamp_s > session_.joint_states.back().stamp_s)
      session_.joint_states.push_back(obs);
  }

  Env& env_;
  RecordedSession<Robot> session_;
};

/// Plays a RecordedSession back: the clock starts at the first joint state and advances one
/// control period per send_joint_targets(); observe() and camera_frame() return the latest recorded
/// state and frame stamped at or before the clock. Commands are not executed, only kept
/// (sent_commands()) to compare with the recorded ones. Past the end the last state is returned
/// with its old stamp, so a SafetyLayer's watchdog sees it age.
template <RobotModel RobotT>
class ReplayEnvironment {
 public:
  using Robot = RobotT;
  static constexpr bool resets_instantly = true;  // a recording rewinds, it does not move
  /// Stamps within this of the clock count as reached (absorbs clock summation rounding).
  static constexpr double stamp_tolerance_s = 1e-9;

  explicit ReplayEnvironment(RecordedSession<Robot> session) : session_(std::move(session)) {
    session_.validate();
    rewind();
  }

  /// Rewinds to the session's start; the requested state is not checked (a recording cannot move).
  RobotObservation<Robot> reset(const ResetState<Robot>& /*state*/) {
    rewind();
    return observe();
  }
  [[nodiscard]] RobotObservation<Robot> observe() const {
    return session_.joint_states[latest_index(session_.joint_states, time_s_)];
  }
  void send_joint_targets(const Configuration<Robot>& q_target) {
    sent_.push_back({time_s_, q_target});
    ++steps_;
    time_s_ = start_s_ + static_cast<double>(steps_) * session_.control_period_s;
  }
  [[nodiscard]] const CameraFrame& camera_frame() const { return session_.frames[latest_index(session_.frames, time_s_)]; }
  [[nodiscard]] CameraInfo camera() const { return session_.camera; }
  [[nodiscard]] Eigen::Isometry3d robot_base_pose() const { return session_.H_RW; }
  [[nodiscard]] double control_period_s() const { return session_.control_period_s; }
  [[nodiscard]] double time_s() const { return time_s_; }

  /// True once the clock has passed the last recorded joint state.
  [[nodiscard]] bool finished() const { return time_s_ > session_.joint_states.back().stamp_s + stamp_tolerance_s; }
  [[nodiscard]] const std::vector<TimedJointTargets<Robot>>& sent_commands() const { return sent_; }
  [[nodiscard]] const RecordedSession<Robot>& session() const { return session_; }

 private:
  void rewind() {
    start_s_ = session_.joint_states.front().stamp_s;
    time_s_ = start_s_;
    steps_ = 0;
    sent_.clear();
  }
  // The last element stamped at or before t (the first one if none is).
  template <class T>
  static std::size_t latest_index(const std::vector<T>& items, double t) {
    const auto it = std::upper_bound(items.begin(), items.end(), t + stamp_tolerance_s,
                                     [](double value, const T& item) { return value < item.stamp_s; });
    return it == items.begin() ? 0 : static_cast<std::size_t>(it - items.begin()) - 1;
  }

  RecordedSession<Robot> session_;
  std::vector<TimedJointTargets<Robot>> sent_;
  double start_s_ = 0.0;
  double time_s_ = 0.0;
  long steps_ = 0;
};

}  // namespace hudor::env
