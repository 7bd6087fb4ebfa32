#pragma once
// MujocoEnvironment<Robot>: a MuJoCo scene (scene.hpp) as an env::Environment. The robot's joints
// are found by the model's joint_names; each send_joint_targets() steps the physics for one
// control period; the camera runs at its own rate (frame_period_s): the state at each frame
// instant is kept and rendered offscreen (OSMesa) only when camera_frame() asks for it.

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "hudor/env/environment.hpp"
#include "hudor/kinematics/configuration.hpp"
#include "hudor/kinematics/hand.hpp"
#include "hudor/sim/offscreen_renderer.hpp"
#include "hudor/sim/scene.hpp"

namespace hudor::sim {

/// How the actuators are sized from the model's effort limits: kp = effort / error_at_effort,
/// armature = effort * armature_per_effort, so every joint has the same bandwidth (about
/// 1 / sqrt(error_at_effort * armature_per_effort) rad/s before link inertia: 100 rad/s by default).
struct ActuatorGains {
  double error_at_effort_rad = 0.05;
  double armature_per_effort_s2 = 0.002;  // kg m^2 per N m
  /// Joints whose name starts with a prefix get at most this effort (N m) instead of the model's.
  /// Unset: the model's hand's caps (HandTraits::effort_caps; the Allegro's joints near the real
  /// hand's stall torque, robots/hand_traits.hpp).
  std::optional<std::vector<std::pair<std::string, double>>> effort_caps;
};

struct MujocoEnvOptions {
  SceneOptions scene;
  ActuatorGains gains;
  double control_period_s = 0.2;       // HuDOR's 5 Hz
  double frame_period_s = 1.0 / 30.0;  // the camera's rate
  bool render_depth = false;           // every frame's depth as well (camera_depth_m; the point-cloud policy)
};

/// One actuator per joint of Robot, sized by gains.
template <RobotModel Robot>
[[nodiscard]] std::vector<ActuatorSpec> actuators_for(const ActuatorGains& gains) {
  std::vector<std::pair<std::string, double>> caps;
  if (gains.effort_caps) caps = *gains.effort_caps;
  else
    for (const EffortCap& c : HandTraits<Robot>::effort_caps) caps.emplace_back(std::string(c.joint_prefix), c.effort_limit);
  std::vector<ActuatorSpec> out;
  for (int i = 0; i < Robot::dof; ++i) {
    double effort = Robot::effort_limits[static_cast<std::size_t>(i)];
    const std::string_view joint = Robot::joint_names[static_cast<std::size_t>(i)];
    for (const auto& [prefix, cap] : caps)
      if (joint.substr(0, prefix.size()) == prefix) effort = std::min(effort, cap);
    out.push_back({std::string(Robot::joint_names[static_cast<std::size_t>(i)]), effort / gains.error_at_effort_rad, effort,
                   effort * gains.armature_per_effort_s2});
  }
  return out;
}

template <RobotModel RobotT>
class MujocoEnvironment {
 public:
  using Robot = RobotT;
  static constexpr bool resets_instantly = true;  // reset() sets the simulator state

  /// Builds the scene (throws SimError if the URDF, a joint or the camera is missing).
  MujocoEnvironment(const MujocoEnvOptions& options, const SceneContent& content)
      : options_(options), scene_(options.scene, content, actuators_for<Robot>(options.gains)) {
    if (!(options.control_period_s >= options.scene.timestep_s))
      throw SimError("MujocoEnvOptions: control_period_s = " + internal::fmt(options.control_period_s) +
                     " is shorter than the physics timestep");
    if (!(options.frame_period_s > 0.0)) throw SimError("MujocoEnvOptions: frame_period_s = " + internal::fmt(options.frame_period_s));
    steps_per_control_ = static_cast<int>(std::lround(options.control_period_s / options.scene.timestep_s));
    for (int t = 0; t < Robot::num_tips; ++t) tip_bodies_.push_back(scene_.body_id(std::string(Robot::tip_names[static_cast<std::size_t>(t)])));
    reset({default_home_configuration(), {}});
  }

  /// The middle of each joint's range, 0 for unlimited joints (for the JACO: the arm upright).
  [[nodiscard]] static Configuration<Robot> default_home_configuration() { return mid_limits<Robot>(); }

  /// Puts the robot at q_home (at rest, targets q_home) and the named free objects at their poses;
  /// the clock restarts at 0 and the first frame is taken.
  env::RobotObservation<Robot> reset(const env::ResetState<Robot>& state) {
    mj_resetData(scene_.model(), scene_.data());
    scene_.set_joint_positions(state.q_home);
    for (const env::ObjectPose& object : state.objects) scene_.set_free_body_pose(object.name, object.H_OW);
    scene_.tune_damping();  // critical damping about the home configuration
    scene_.forward();
    take_snapshot();
    next_frame_s_ = options_.frame_period_s;
    return observe();
  }

  [[nodiscard]] env::RobotObservation<Robot> observe() const {
    return env::make_observation<Robot>(scene_.time_s(), scene_.joint_positions());
  }

  /// Sets the joint position targets (rad) and simulates one control period.
  void send_joint_targets(const Configuration<Robot>& q_target) {
    scene_.set_joint_targets(q_target);
    for (int k = 0; k < steps_per_control_; ++k) physics_step();
  }

  /// Advances the physics by one timestep with the current targets (for callers that drive other
  /// bodies, e.g. mocap, between steps); frames are kept as in send_joint_targets().
  void physics_step() {
    scene_.step();
    if (scene_.time_s() >= next_frame_s_ - 1e-9) {
      take_snapshot();
      next_frame_s_ += options_.frame_period_s;
    }
  }

  /// The latest camera frame (the state at the last frame instant), rendered on first request. A
  /// state already rendered last time (e.g. the same reset twice: the object is located at home,
  /// then the episode starts there) gives the same image, which is not rendered again.
  [[nodiscard]] const env::CameraFrame& camera_frame() {
    const Snapshot& snap = snapshot_;
    if (snap.stamp_s != rendered_stamp_s_) {
      if (!rendered_ || !rendered_->same_state(snap)) {
        render_snapshot(snap, frame_.image);
        if (!rendered_) rendered_.emplace();
        rendered_->copy_state(snap);
      }
      frame_.stamp_s = snap.stamp_s;
      rendered_stamp_s_ = snap.stamp_s;
    }
    return frame_;
  }
  /// After the scene was changed outside the physics (e.g. mocap bodies moved): recomputes the
  /// kinematics and makes the current state the latest frame.
  void refresh_frame() {
    scene_.forward();
    take_snapshot();
  }
  /// Renders the current state (not a frame instant) into image.
  void render_now(env::RgbImage& image) {
    render_snapshot(current_state(), image);
    // The depth buffer now shows this state: the next camera_frame() renders the frame's own.
    rendered_.reset();
    rendered_stamp_s_ = -1.0;
  }
  /// The latest camera frame's depth (width x height, row by row, m along the optical axis, 0: no
  /// surface), rendered with it. Throws SimError unless MujocoEnvOptions::render_depth.
  [[nodiscard]] const std::vector<float>& camera_depth_m() {
    if (!options_.render_depth) throw SimError("MujocoEnvironment::camera_depth_m: MujocoEnvOptions.render_depth is off");
    static_cast<void>(camera_frame());
    return depth_m_;
  }

  /// The depth rendered with the last camera_frame() (as camera_depth_m, without rendering: what a
  /// policy reads after the rollout grabbed the frame). Throws SimError unless render_depth.
  [[nodiscard]] const std::vector<float>& last_depth_m() const {
    if (!options_.render_depth) throw SimError("MujocoEnvironment::last_depth_m: MujocoEnvOptions.render_depth is off");
    return depth_m_;
  }

  [[nodiscard]] env::CameraInfo camera() const { return scene_.camera_info(); }
  [[nodiscard]] Eigen::Isometry3d robot_base_pose() const { return options_.scene.H_RW; }
  [[nodiscard]] double control_period_s() const { return static_cast<double>(steps_per_control_) * options_.scene.timestep_s; }
  [[nodiscard]] double time_s() const { return scene_.time_s(); }

  [[nodiscard]] MujocoScene& scene() { return scene_; }
  [[nodiscard]] const MujocoScene& scene() const { return scene_; }
  [[nodiscard]] const MujocoEnvOptions& options() const { return options_; }
  /// Fingertip positions as MuJoCo computes them (world frame), to check the model's FK against.
  [[nodiscard]] TipPositions<Robot> simulated_tip_positions_world() const {
    TipPositions<Robot> p;
    for (int t = 0; t < Robot::num_tips; ++t) p.col(t) = scene_.body_pose(tip_bodies_[static_cast<std::size_t>(t)]).translation();
    return p;
  }

 private:
  // What a rendered image depends on: the positions of the joints and the mocap bodies.
  struct Snapshot {
    double stamp_s = 0.0;
    std::vector<mjtNum> qpos;
    std::vector<mjtNum> mocap_pos;
    std::vector<mjtNum> mocap_quat;
    [[nodiscard]] bool same_state(const Snapshot& other) const {
      return qpos == other.qpos && mocap_pos == other.mocap_pos && mocap_quat == other.mocap_quat;
    }
    void copy_state(const Snapshot& other) {  // reuses the buffers
      qpos.assign(other.qpos.begin(), other.qpos.end());
      mocap_pos.assign(other.mocap_pos.begin(), other.mocap_pos.end());
      mocap_quat.assign(other.mocap_quat.begin(), other.mocap_quat.end());
    }
  };

  void read_state(Snapshot& snap) const {  // reuses the buffers: a frame instant allocates nothing
    const mjModel* m = scene_.model();
    const mjData* d = scene_.data();
    snap.stamp_s = d->time;
    snap.qpos.assign(d->qpos, d->qpos + m->nq);
    snap.mocap_pos.assign(d->mocap_pos, d->mocap_pos + 3 * m->nmocap);
    snap.mocap_quat.assign(d->mocap_quat, d->mocap_quat + 4 * m->nmocap);
  }
  [[nodiscard]] Snapshot current_state() const {
    Snapshot snap;
    read_state(snap);
    return snap;
  }
  void take_snapshot() {  // only the latest frame is ever served
    read_state(snapshot_);
    rendered_stamp_s_ = -1.0;
  }
  void render_snapshot(const Snapshot& snap, env::RgbImage& image) {
    mjModel* m = scene_.model();
    if (!render_data_) render_data_.reset(mj_makeData(m));
    if (!renderer_) renderer_ = std::make_unique<OffscreenRenderer>(m, options_.scene.camera.width, options_.scene.camera.height);
    std::copy(snap.qpos.begin(), snap.qpos.end(), render_data_->qpos);
    std::copy(snap.mocap_pos.begin(), snap.mocap_pos.end(), render_data_->mocap_pos);
    std::copy(snap.mocap_quat.begin(), snap.mocap_quat.end(), render_data_->mocap_quat);
    mj_kinematics(m, render_data_.get());
    mj_camlight(m, render_data_.get());
    renderer_->render(render_data_.get(), scene_.camera_id(), image, options_.render_depth ? &depth_m_ : nullptr);
  }

  MujocoEnvOptions options_;
  MujocoScene scene_;
  int steps_per_control_ = 1;
  std::vector<int> tip_bodies_;
  Snapshot snapshot_;
  double next_frame_s_ = 0.0;
  double rendered_stamp_s_ = -1.0;
  std::optional<Snapshot> rendered_;  // the state frame_.image shows
  env::CameraFrame frame_;
  std::vector<float> depth_m_;  ///< of the last render, with MujocoEnvOptions::render_depth
  std::unique_ptr<mjData, internal::DataDeleter> render_data_;
  std::unique_ptr<OffscreenRenderer> renderer_;
};

}  // namespace hudor::sim
