#pragma once
// Test doubles for the env tests: a planar two-link arm that models RobotModel (joint 0 revolute,
// joint 1 continuous), and an ideal environment whose joints reach each target within one
// control period, with a camera that films q at its own rate.

#include <array>
#include <cmath>
#include <limits>
#include <string_view>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "hudor/env/environment.hpp"

namespace hudor::test {

struct TwoLinkArm {
  static constexpr int dof = 2;
  static constexpr int num_tips = 1;
  static constexpr int num_links = 3;
  static constexpr double l1 = 0.5;
  static constexpr double l2 = 0.3;
  static constexpr std::array<std::string_view, 2> joint_names{"shoulder", "elbow"};
  static constexpr std::array<std::string_view, 1> tip_names{"tip"};
  static constexpr std::array<std::string_view, 3> link_names{"base", "upper", "fore"};
  static constexpr std::array<JointType, 2> joint_types{JointType::revolute, JointType::continuous};
  static constexpr std::array<double, 2> lower_limits{-2.0, -std::numeric_limits<double>::infinity()};
  static constexpr std::array<double, 2> upper_limits{2.0, std::numeric_limits<double>::infinity()};
  static constexpr std::array<double, 2> velocity_limits{1.0, 2.0};
  static constexpr std::array<double, 2> effort_limits{10.0, 5.0};
  static constexpr std::array<int, 2> joint_parents{-1, 0};
  static constexpr std::array<int, 3> link_parents{-1, 0, 1};
  static constexpr std::array<int, 1> tip_links{2};

  using Iso = Eigen::Transform<double, 3, Eigen::Isometry>;

  template <class Derived>
  static Eigen::Matrix<double, 3, 1> tip_positions(const Eigen::MatrixBase<Derived>& q) {
    return {l1 * std::cos(q[0]) + l2 * std::cos(q[0] + q[1]), l1 * std::sin(q[0]) + l2 * std::sin(q[0] + q[1]), 0.0};
  }
  template <class Derived>
  static Eigen::Matrix<double, 3, 2> tip_jacobian(const Eigen::MatrixBase<Derived>& q) {
    Eigen::Matrix<double, 3, 2> j = Eigen::Matrix<double, 3, 2>::Zero();
    j(0, 0) = -l1 * std::sin(q[0]) - l2 * std::sin(q[0] + q[1]);
    j(1, 0) = l1 * std::cos(q[0]) + l2 * std::cos(q[0] + q[1]);
    j(0, 1) = -l2 * std::sin(q[0] + q[1]);
    j(1, 1) = l2 * std::cos(q[0] + q[1]);
    return j;
  }
  template <class Derived>
  static void tip_positions_and_jacobian(const Eigen::MatrixBase<Derived>& q, Eigen::Matrix<double, 3, 1>& p,
                                         Eigen::Matrix<double, 3, 2>& j) {
    p = tip_positions(q);
    j = tip_jacobian(q);
  }
  template <class Derived>
  static Iso tip_pose(const Eigen::MatrixBase<Derived>& q, int /*tip*/) {
    Iso t = Iso::Identity();
    t.linear() = Eigen::AngleAxisd(q[0] + q[1], Eigen::Vector3d::UnitZ()).toRotationMatrix();
    t.translation() = tip_positions(q);
    return t;
  }
  template <class Derived>
  static Eigen::Matrix<double, 6, 2> tip_frame_jacobian(const Eigen::MatrixBase<Derived>& q, int /*tip*/) {
    Eigen::Matrix<double, 6, 2> j = Eigen::Matrix<double, 6, 2>::Zero();
    j.topRows<3>() = tip_jacobian(q);
    j(5, 0) = 1.0;
    j(5, 1) = 1.0;
    return j;
  }
  template <class Derived>
  static void link_poses(const Eigen::MatrixBase<Derived>& q, std::array<Iso, 3>& poses) {
    poses[0] = Iso::Identity();
    poses[1] = Iso(Eigen::AngleAxisd(q[0], Eigen::Vector3d::UnitZ()));
    poses[2] = poses[1] * Eigen::Translation3d(l1, 0.0, 0.0) * Eigen::AngleAxisd(q[1], Eigen::Vector3d::UnitZ());
  }
};
static_assert(RobotModel<TwoLinkArm>);

// Joints reach each target within one control period; frames every frame_every steps encode q.
class IdealArmEnvironment {
 public:
  using Robot = TwoLinkArm;
  static constexpr double period_s = 0.01;
  static constexpr int frame_every = 2;

  IdealArmEnvironment() { render(); }

  env::RobotObservation<Robot> reset(const env::ResetState<Robot>& state) {
    q_ = state.q_home;
    steps_ = 0;
    render();
    return observe();
  }
  [[nodiscard]] env::RobotObservation<Robot> observe() const {
    return env::make_observation<Robot>(freeze_observations ? 0.0 : time_s(), q_);
  }
  void send_joint_targets(const Configuration<Robot>& q_target) {
    last_target = q_target;
    q_ = q_target;
    ++steps_;
    if (steps_ % frame_every == 0) render();
  }
  [[nodiscard]] const env::CameraFrame& camera_frame() const { return frame_; }
  [[nodiscard]] env::CameraInfo camera() const {
    env::CameraInfo info;
    info.intrinsics = {8, 6, 10.0, 10.0, 4.0, 3.0, {}};
    info.H_CW.translation() = Eigen::Vector3d(0.1, 0.2, 1.0);
    return info;
  }
  [[nodiscard]] Eigen::Isometry3d robot_base_pose() const {
    Eigen::Isometry3d h = Eigen::Isometry3d::Identity();
    h.translation() = Eigen::Vector3d(0.0, -0.5, 0.7);
    return h;
  }
  [[nodiscard]] double control_period_s() const { return period_s; }
  [[nodiscard]] double time_s() const { return static_cast<double>(steps_) * period_s; }

  bool freeze_observations = false;  // simulates a joint-state feed that stopped
  Configuration<Robot> last_target = Configuration<Robot>::Zero();

 private:
  void render() {
    frame_.stamp_s = time_s();
    frame_.image = env::RgbImage(8, 6);
    for (int y = 0; y < 6; ++y)
      for (int x = 0; x < 8; ++x) {
        std::uint8_t* p = frame_.image.pixel(x, y);
        p[0] = static_cast<std::uint8_t>(std::lround(127.0 + 60.0 * std::sin(q_[0])));
        p[1] = static_cast<std::uint8_t>(std::lround(127.0 + 60.0 * std::sin(q_[1])));
        p[2] = static_cast<std::uint8_t>(x * 30 + y);
      }
  }

  Configuration<Robot> q_ = Configuration<Robot>::Zero();
  long steps_ = 0;
  env::CameraFrame frame_;
};

}  // namespace hudor::test
