#pragma once
// The Environment concept: a robot plus its scene, as the learning loop sees it. A simulator
// (hudor/sim/), the replay backend (replay.hpp) and a real JACO + Allegro driver all model it, so
// the same policy code runs against each (docs/env_interface.md says how a real driver plugs in).
//
// Frames: H_RW maps robot-base coordinates to world coordinates (a_w = H_RW a_r); H_CW maps
// camera coordinates (OpenCV convention: x right, y down, z forward) to world coordinates.
// Joint positions are in rad (m for prismatic joints) in the order of Robot::joint_names;
// fingertip positions are in m in the robot-base frame (the model's root link, as its FK).

#include <concepts>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "hudor/core/camera.hpp"
#include "hudor/core/error.hpp"
#include "hudor/kinematics/robot_model.hpp"

namespace hudor::env {

/// Thrown where input enters an environment: a recorded session file, a driver's reply, a bad option.
class EnvError : public hudor::Error {
 public:
  using hudor::Error::Error;
};

/// An 8-bit RGB image, rows top to bottom, 3 bytes per pixel (R, G, B), no padding.
struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> data;  // width * height * 3 bytes

  RgbImage() = default;
  RgbImage(int w, int h) : width(w), height(h), data(static_cast<std::size_t>(w) * h * 3, 0) {}
  [[nodiscard]] bool empty() const { return data.empty(); }
  [[nodiscard]] std::uint8_t* pixel(int x, int y) { return data.data() + (static_cast<std::size_t>(y) * width + x) * 3; }
  [[nodiscard]] const std::uint8_t* pixel(int x, int y) const {
    return data.data() + (static_cast<std::size_t>(y) * width + x) * 3;
  }
  friend bool operator==(const RgbImage&, const RgbImage&) = default;
};

/// One camera image and the time it was exposed (s, on the environment's clock, see time_s()).
struct CameraFrame {
  double stamp_s = 0.0;
  RgbImage image;
};

using hudor::CameraIntrinsics;  ///< core/camera.hpp; the environment's images are rectified (no distortion)

/// The camera's intrinsics and its pose H_CW (camera coordinates to world coordinates).
struct CameraInfo {
  CameraIntrinsics intrinsics;
  Eigen::Isometry3d H_CW = Eigen::Isometry3d::Identity();
};

/// The robot's measured state at one instant.
template <RobotModel Robot>
struct RobotObservation {
  double stamp_s = 0.0;            // when the joint state was measured (environment clock)
  Configuration<Robot> q;          // measured joint positions (rad)
  TipPositions<Robot> tip_positions;  // FK of q, robot-base frame (m)
};

/// The pose an object should be reset to: its name in the scene and H_OW (object to world).
struct ObjectPose {
  std::string name;
  Eigen::Isometry3d H_OW = Eigen::Isometry3d::Identity();
};

/// What reset() brings the scene to: the robot at q_home and the objects at their poses. A real
/// driver moves the robot and asks the operator to place the objects (see docs/env_interface.md).
template <RobotModel Robot>
struct ResetState {
  Configuration<Robot> q_home;
  std::vector<ObjectPose> objects;
};

/// A robot + scene. Time advances only through reset() and send_joint_targets(): each
/// send_joint_targets(q_target) commands joint position targets (rad) and returns once one
/// control period (control_period_s()) has elapsed, so a simulator steps and a real driver waits.
template <class Env>
concept Environment =
    RobotModel<typename Env::Robot> &&
    requires(Env& env, const Env& cenv, const ResetState<typename Env::Robot>& state,
             const Configuration<typename Env::Robot>& q_target) {
      { env.reset(state) } -> std::same_as<RobotObservation<typename Env::Robot>>;
      { env.observe() } -> std::same_as<RobotObservation<typename Env::Robot>>;
      env.send_joint_targets(q_target);
      { env.camera_frame() } -> std::convertible_to<const CameraFrame&>;  // the latest frame
      { cenv.camera() } -> std::convertible_to<CameraInfo>;
      { cenv.robot_base_pose() } -> std::convertible_to<Eigen::Isometry3d>;  // H_RW
      { cenv.control_period_s() } -> std::convertible_to<double>;
      { cenv.time_s() } -> std::convertible_to<double>;  // the clock stamps are on
    };

/// An environment that puts the robot at q_home without moving it through space (a simulator that
/// sets its state, a recording that rewinds) declares `static constexpr bool resets_instantly = true`.
/// Any other, a real robot's driver above all, is moved home by SafetyLayer::reset command by command.
template <class Env>
concept ResetsInstantly = requires { requires Env::resets_instantly; };

/// The robot's measured state built from q: stamps it and evaluates the model's FK.
template <RobotModel Robot, class Derived>
[[nodiscard]] RobotObservation<Robot> make_observation(double stamp_s, const Eigen::MatrixBase<Derived>& q) {
  RobotObservation<Robot> obs;
  obs.stamp_s = stamp_s;
  obs.q = q;
  obs.tip_positions = Robot::tip_positions(obs.q);
  return obs;
}

}  // namespace hudor::env
