#pragma once
// The four HuDOR tasks as MuJoCo scenes: the objects (each a distinct colour for the colour mask),
// where they start (uniform over the task's initial area), the simulator's success measure, and a
// scripted human demonstration (fingertip keyframes relative to the object's actual pose).
// The learning parameters (exploration, reward, episode, thresholds, areas) come from the task
// description file, tasks/<name>.json (task_description.hpp).
//
// World frame: table top at z = 0, robot base at x = -0.45 facing +x; the person demonstrating
// sits on the +x side, so their right is +y (the camera's right).

#include <memory>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "hudor/env/environment.hpp"
#include "hudor/sim/human_hand.hpp"
#include "hudor/sim/scene.hpp"
#include "hudor/sim/task_description.hpp"

namespace hudor::sim {

/// What the success measures look at, once per camera frame.
struct TaskState {
  double time_s = 0.0;
  Eigen::Isometry3d object_pose = Eigen::Isometry3d::Identity();  // the description's object_body, world
  double joint_rad = 0.0;  // the task's articulation (the music box lid), 0 if none
};
using TaskTrace = std::vector<TaskState>;

struct SuccessResult {
  bool success = false;
  double measure = 0.0;  // in the description's success_unit
};

class SimTask {
 public:
  explicit SimTask(TaskDescription description) : description_(std::move(description)) {}
  virtual ~SimTask() = default;
  SimTask(const SimTask&) = delete;
  SimTask& operator=(const SimTask&) = delete;

  [[nodiscard]] const TaskDescription& description() const { return description_; }
  /// Assets and bodies of the task (objects and the human hand).
  [[nodiscard]] virtual SceneContent scene_content(const HumanHandSpec& hand) const = 0;
  /// The free body that reset places, and its resting pose with its centre over xy (world, m).
  [[nodiscard]] virtual std::string placed_body() const { return description_.object_body; }
  [[nodiscard]] virtual Eigen::Isometry3d rest_pose(const Eigen::Vector2d& xy_m) const = 0;
  /// The placed body's initial pose drawn uniformly over the initial area.
  [[nodiscard]] std::vector<env::ObjectPose> sample_initial_objects(std::mt19937_64& rng) const {
    std::uniform_real_distribution<double> unit(-0.5, 0.5);
    const Eigen::Vector2d xy = description_.area_centre_m + description_.area_size_m.cwiseProduct(Eigen::Vector2d(unit(rng), unit(rng)));
    return {{placed_body(), rest_pose(xy)}};
  }
  /// The state the success measure needs.
  [[nodiscard]] virtual TaskState observe(const MujocoScene& scene) const {
    TaskState s;
    s.time_s = scene.time_s();
    s.object_pose = scene.body_pose(description_.object_body);
    return s;
  }
  [[nodiscard]] virtual SuccessResult success(const TaskTrace& trace) const = 0;
  /// The person's fingertip keyframes (world), planned from the scene's current state.
  [[nodiscard]] virtual FingertipKeyframes human_script(const MujocoScene& scene) const = 0;

 protected:
  [[nodiscard]] SuccessResult threshold(double measure) const { return {measure >= description_.success_threshold, measure}; }
  /// The lowest lift of the object's centre above its first height over the last window_s (cm):
  /// lifted and held.
  [[nodiscard]] SuccessResult lifted_and_held(const TaskTrace& trace, double window_s) const {
    const double rest_z = trace.front().object_pose.translation().z();
    return threshold(100.0 * min_over_last(trace, window_s, [&](const TaskState& s) { return s.object_pose.translation().z() - rest_z; }));
  }
  [[nodiscard]] static Eigen::Isometry3d resting_at(const Eigen::Vector2d& xy, double z) {
    return Eigen::Isometry3d(Eigen::Translation3d(xy.x(), xy.y(), z));
  }
  // The lowest value of f over the trace's last window_s seconds.
  template <class F>
  [[nodiscard]] static double min_over_last(const TaskTrace& trace, double window_s, F f) {
    double lowest = std::numeric_limits<double>::infinity();
    for (const TaskState& s : trace)
      if (s.time_s >= trace.back().time_s - window_s - 1e-9) lowest = std::min(lowest, f(s));
    return lowest;
  }

 private:
  TaskDescription description_;
};

/// Paper sliding: a thin patterned sheet, pressed with three fingers and dragged to the right.
/// Measure: the sheet's displacement along +y (cm).
class PaperSlidingTask : public SimTask {
 public:
  using SimTask::SimTask;
  static constexpr double half_x = 0.10, half_y = 0.075, half_z = 0.001, mass = 0.03;

  [[nodiscard]] SceneContent scene_content(const HumanHandSpec& hand) const override {
    using internal::fmt;
    const Eigen::Vector3d rgb = description().object_rgb;
    const Eigen::Vector3d light = (rgb + Eigen::Vector3d::Constant(0.6)).cwiseMin(1.0) * 0.9;  // a paler shade of the same hue
    SceneContent c;
    c.asset_xml = "    <texture name=\"paper_pattern\" type=\"2d\" builtin=\"checker\" rgb1=\"" + fmt(rgb) + "\" rgb2=\"" + fmt(light) +
                  "\" width=\"64\" height=\"64\"/>\n"
                  "    <material name=\"paper\" texture=\"paper_pattern\" texrepeat=\"6 4\" specular=\"0\" shininess=\"0\"/>\n";
    c.worldbody_xml = "    <body name=\"paper\" pos=\"0 0 " + fmt(half_z) + "\"><freejoint/><geom name=\"paper\" type=\"box\" size=\"" +
                      fmt(half_x) + " " + fmt(half_y) + " " + fmt(half_z) + "\" material=\"paper\" mass=\"" + fmt(mass) +
                      "\" contype=\"1\" conaffinity=\"3\" condim=\"3\"/></body>\n" + human_hand_xml(hand);
    // Paper on a table slides easily: its own friction with the table, not the table's default.
    c.contact_xml = "    <exclude body1=\"world\" body2=\"paper\"/>\n"
                    "    <pair geom1=\"paper\" geom2=\"table\" condim=\"3\" friction=\"0.3 0.3 0.005 0.0001 0.0001\"/>\n";
    c.equality_xml = human_hand_equality_xml();
    c.free_bodies = {"paper"};
    return c;
  }
  [[nodiscard]] Eigen::Isometry3d rest_pose(const Eigen::Vector2d& xy) const override {
    return resting_at(xy, half_z);
  }
  [[nodiscard]] SuccessResult success(const TaskTrace& trace) const override {
    return threshold(100.0 * (trace.back().object_pose.translation().y() - trace.front().object_pose.translation().y()));
  }
  [[nodiscard]] FingertipKeyframes human_script(const MujocoScene& scene) const override {
    const Eigen::Vector3d c = scene.body_pose("paper").translation();
    const double top = c.z() + half_z;
    const double slide = 0.13;
    // Pads pressed 2 mm into the sheet; index, middle, ring side by side, the thumb kept up.
    Eigen::Matrix<double, 3, k_human_fingers> contact;
    contact.col(0) = Eigen::Vector3d(c.x() - 0.01, c.y() - 0.01, top + 0.0085 - 0.002);
    contact.col(1) = Eigen::Vector3d(c.x() - 0.015, c.y() + 0.01, top + 0.009 - 0.002);
    contact.col(2) = Eigen::Vector3d(c.x() - 0.005, c.y() + 0.03, top + 0.0082 - 0.002);
    contact.col(3) = Eigen::Vector3d(c.x() + 0.04, c.y() - 0.04, top + 0.03);
    Eigen::Matrix<double, 3, k_human_fingers> up = contact;
    up.row(2).array() += 0.06;
    Eigen::Matrix<double, 3, k_human_fingers> moved = contact;
    moved.row(1).array() += slide;
    Eigen::Matrix<double, 3, k_human_fingers> moved_up = moved;
    moved_up.row(2).array() += 0.06;
    FingertipKeyframes k;
    k.add(0.0, up);
    k.add(0.3, up);
    k.add(1.0, contact);
    k.add(1.3, contact);
    k.add(3.8, moved);
    k.add(4.1, moved);
    k.add(4.7, moved_up);
    k.add(description().demo_duration_s, moved_up);
    return k;
  }
};

/// Bread picking: a light, soft-ish bun, pinched between the thumb and two fingers, lifted and
/// held. Measure: the lowest lift of its centre over the last 0.5 s (cm).
class BreadPickingTask : public SimTask {
 public:
  using SimTask::SimTask;
  static constexpr double half_x = 0.045, half_y = 0.035, half_z = 0.028, mass = 0.04;

  [[nodiscard]] SceneContent scene_content(const HumanHandSpec& hand) const override {
    using internal::fmt;
    SceneContent c;
    c.asset_xml = "    <material name=\"bread\" rgba=\"" + fmt(description().object_rgb) + " 1\" specular=\"0\" shininess=\"0\"/>\n";
    // Soft contact (a longer time constant, wider impedance) for the bun's give.
    c.worldbody_xml = "    <body name=\"bread\" pos=\"0 0 " + fmt(half_z) + "\"><freejoint/><geom name=\"bread\" type=\"ellipsoid\" size=\"" +
                      fmt(half_x) + " " + fmt(half_y) + " " + fmt(half_z) + "\" material=\"bread\" mass=\"" + fmt(mass) +
                      "\" friction=\"1.0 0.01 0.0001\" solref=\"0.01 1\" solimp=\"0.8 0.95 0.004\" condim=\"4\" contype=\"1\" conaffinity=\"3\"/></body>\n" +
                      human_hand_xml(hand);
    c.equality_xml = human_hand_equality_xml();
    c.free_bodies = {"bread"};
    return c;
  }
  [[nodiscard]] Eigen::Isometry3d rest_pose(const Eigen::Vector2d& xy) const override {
    return resting_at(xy, half_z);
  }
  [[nodiscard]] SuccessResult success(const TaskTrace& trace) const override { return lifted_and_held(trace, 0.5); }
  [[nodiscard]] FingertipKeyframes human_script(const MujocoScene& scene) const override {
    const Eigen::Vector3d c = scene.body_pose("bread").translation();
    const double squeeze = 0.005;
    // Thumb on the person's left (-y), index and middle on the right (+y), at mid height.
    Eigen::Matrix<double, 3, k_human_fingers> grip;
    grip.col(0) = Eigen::Vector3d(c.x() - 0.015, c.y() + half_y + 0.0085 - squeeze, c.z());
    grip.col(1) = Eigen::Vector3d(c.x() + 0.012, c.y() + half_y + 0.009 - squeeze, c.z());
    grip.col(2) = Eigen::Vector3d(c.x() + 0.035, c.y() + 0.05, c.z() + 0.04);
    grip.col(3) = Eigen::Vector3d(c.x(), c.y() - half_y - 0.0105 + squeeze, c.z());
    Eigen::Matrix<double, 3, k_human_fingers> open = grip;
    open(1, 0) += 0.03;
    open(1, 1) += 0.03;
    open(1, 3) -= 0.03;
    Eigen::Matrix<double, 3, k_human_fingers> above = open;
    above.row(2).array() += 0.08;
    Eigen::Matrix<double, 3, k_human_fingers> lifted = grip;
    lifted.row(2).array() += 0.10;
    FingertipKeyframes k;
    k.add(0.0, above);
    k.add(0.3, above);
    k.add(1.0, open);
    k.add(1.6, grip);
    k.add(1.9, grip);
    k.add(3.2, lifted);
    k.add(description().demo_duration_s, lifted);
    return k;
  }
};

/// Card sliding: a thin card on a white platform, slid with the thumb until it overhangs the
/// platform's edge, then pinched from below by the index and middle fingers against the thumb and
/// lifted. Measure: the lowest lift of its centre over the last 0.5 s (cm).
class CardSlidingTask : public SimTask {
 public:
  using SimTask::SimTask;
  static constexpr double half_x = 0.0425, half_y = 0.027, half_z = 0.001, mass = 0.01;
  static constexpr double platform_half_x = 0.13, platform_half_y = 0.11, platform_height = 0.04;

  [[nodiscard]] SceneContent scene_content(const HumanHandSpec& hand) const override {
    using internal::fmt;
    const Eigen::Vector2d centre = description().area_centre_m;
    SceneContent c;
    c.asset_xml = "    <material name=\"card\" rgba=\"" + fmt(description().object_rgb) + " 1\" specular=\"0\" shininess=\"0\"/>\n"
                  "    <material name=\"platform\" rgba=\"0.93 0.93 0.91 1\" specular=\"0\"/>\n";
    c.worldbody_xml = "    <geom name=\"platform\" type=\"box\" size=\"" + fmt(platform_half_x) + " " + fmt(platform_half_y) + " " +
                      fmt(platform_height / 2) + "\" pos=\"" + fmt(centre.x()) + " " + fmt(centre.y()) + " " + fmt(platform_height / 2) +
                      "\" material=\"platform\" contype=\"1\" conaffinity=\"3\"/>\n"
                      "    <body name=\"card\" pos=\"0 0 " + fmt(platform_height + half_z) + "\"><freejoint/><geom name=\"card\" type=\"box\" size=\"" +
                      fmt(half_x) + " " + fmt(half_y) + " " + fmt(half_z) + "\" material=\"card\" mass=\"" + fmt(mass) +
                      "\" friction=\"0.8 0.01 0.0001\" condim=\"4\" contype=\"1\" conaffinity=\"3\"/></body>\n" + human_hand_xml(hand);
    c.contact_xml = "    <exclude body1=\"world\" body2=\"card\"/>\n"
                    "    <pair geom1=\"card\" geom2=\"platform\" condim=\"3\" friction=\"0.3 0.3 0.005 0.0001 0.0001\"/>\n";
    c.equality_xml = human_hand_equality_xml();
    c.free_bodies = {"card"};
    return c;
  }
  [[nodiscard]] Eigen::Isometry3d rest_pose(const Eigen::Vector2d& xy) const override {
    return resting_at(xy, platform_height + half_z);
  }
  [[nodiscard]] SuccessResult success(const TaskTrace& trace) const override { return lifted_and_held(trace, 0.5); }
  [[nodiscard]] FingertipKeyframes human_script(const MujocoScene& scene) const override {
    const Eigen::Vector3d c = scene.body_pose("card").translation();
    const double top = c.z() + half_z;
    const double bottom = c.z() - half_z;
    const double edge_x = description().area_centre_m.x() + platform_half_x;  // the platform's edge on the person's side
    const double overhang = 0.035;
    const double slide = std::max(0.0, edge_x + overhang - (c.x() + half_x));
    const double grip_x = c.x() + slide + half_x - 0.5 * overhang;  // the middle of the overhanging strip
    const double r_index = 0.0085;
    const double r_thumb = 0.0105;
    Eigen::Matrix<double, 3, k_human_fingers> start;
    start.col(0) = Eigen::Vector3d(edge_x + 0.05, c.y() - 0.012, platform_height - 0.025);
    start.col(1) = Eigen::Vector3d(edge_x + 0.05, c.y() + 0.012, platform_height - 0.025);
    start.col(2) = Eigen::Vector3d(edge_x + 0.06, c.y() + 0.035, platform_height - 0.02);
    start.col(3) = Eigen::Vector3d(c.x(), c.y(), top + 0.05);
    Eigen::Matrix<double, 3, k_human_fingers> press = start;
    press.col(3) = Eigen::Vector3d(c.x(), c.y(), top + r_thumb - 0.002);
    Eigen::Matrix<double, 3, k_human_fingers> slid = press;
    slid(0, 3) += slide;
    Eigen::Matrix<double, 3, k_human_fingers> under = slid;  // index and middle below the overhang, thumb still on
    under.col(0) = Eigen::Vector3d(grip_x, c.y() - 0.012, bottom - r_index - 0.004);
    under.col(1) = Eigen::Vector3d(grip_x, c.y() + 0.012, bottom - 0.009 - 0.004);
    Eigen::Matrix<double, 3, k_human_fingers> pinch = under;
    pinch(2, 0) = bottom - r_index + 0.002;
    pinch(2, 1) = bottom - 0.009 + 0.002;
    pinch.col(3) = Eigen::Vector3d(grip_x, c.y(), top + r_thumb - 0.002);
    Eigen::Matrix<double, 3, k_human_fingers> lifted = pinch;
    lifted.row(2).array() += 0.07;
    lifted.row(0).array() += 0.03;  // and away from the platform
    FingertipKeyframes k;
    k.add(0.0, start);
    k.add(0.3, start);
    k.add(0.9, press);
    k.add(1.1, press);
    k.add(2.6, slid);
    k.add(3.2, under);
    k.add(3.6, pinch);
    k.add(3.8, pinch);
    k.add(5.0, lifted);
    k.add(description().demo_duration_s, lifted);
    return k;
  }
};

/// Music box opening: a box whose hinged lid is held shut (and, once open, held) by joint
/// friction; the index finger lifts the lid's front lip and swings it open. Measure: the smallest
/// lid angle over the last 5 frames at the control rate (deg).
class MusicBoxOpeningTask : public SimTask {
 public:
  using SimTask::SimTask;
  static constexpr double half_x = 0.05, half_y = 0.04, half_z = 0.025, mass = 0.5;
  static constexpr double lid_length = 0.11, lid_half_thickness = 0.006;

  [[nodiscard]] SceneContent scene_content(const HumanHandSpec& hand) const override {
    using internal::fmt;
    SceneContent c;
    c.asset_xml = "    <material name=\"music_box\" rgba=\"0.1 0.55 0.25 1\" specular=\"0\"/>\n"
                  "    <material name=\"music_box_lid\" rgba=\"" + fmt(description().object_rgb) + " 1\" specular=\"0\" shininess=\"0\"/>\n";
    // The hinge on the back (robot-side) top edge; positive angles lift the front lip, which
    // overhangs the box by 1 cm so a finger gets under it.
    c.worldbody_xml =
        "    <body name=\"music_box\" pos=\"0 0 " + fmt(half_z) + "\"><freejoint/>\n"
        "      <geom name=\"music_box\" type=\"box\" size=\"" + fmt(half_x) + " " + fmt(half_y) + " " + fmt(half_z) +
        "\" material=\"music_box\" mass=\"" + fmt(mass) + "\" friction=\"1.0 0.01 0.0001\" contype=\"1\" conaffinity=\"3\"/>\n"
        "      <body name=\"music_box_lid\" pos=\"" + fmt(-half_x) + " 0 " + fmt(half_z) + "\">\n"
        "        <joint name=\"music_box_hinge\" type=\"hinge\" axis=\"0 -1 0\" range=\"0 2.0\" frictionloss=\"0.05\" damping=\"0.01\"/>\n"
        "        <geom name=\"music_box_lid\" type=\"box\" size=\"" + fmt(lid_length / 2) + " " + fmt(half_y + 0.001) + " " + fmt(lid_half_thickness) +
        "\" pos=\"" + fmt(lid_length / 2) + " 0 " + fmt(lid_half_thickness) + "\" material=\"music_box_lid\" mass=\"0.06\" contype=\"1\" conaffinity=\"3\"/>\n"
        "      </body>\n"
        "    </body>\n" + human_hand_xml(hand);
    c.equality_xml = human_hand_equality_xml();
    c.free_bodies = {"music_box"};
    return c;
  }
  [[nodiscard]] std::string placed_body() const override { return "music_box"; }
  [[nodiscard]] Eigen::Isometry3d rest_pose(const Eigen::Vector2d& xy) const override {
    return resting_at(xy, half_z);
  }
  [[nodiscard]] TaskState observe(const MujocoScene& scene) const override {
    TaskState s = SimTask::observe(scene);
    const int joint = scene.named_id(mjOBJ_JOINT, "music_box_hinge");
    s.joint_rad = scene.data()->qpos[scene.model()->jnt_qposadr[joint]];
    return s;
  }
  [[nodiscard]] SuccessResult success(const TaskTrace& trace) const override {
    const double window_s = (5 - 1) / description().control_rate_hz;  // 5 frames at the control rate
    return threshold(min_over_last(trace, window_s, [](const TaskState& s) { return s.joint_rad; }) * 180.0 / M_PI);
  }
  [[nodiscard]] FingertipKeyframes human_script(const MujocoScene& scene) const override {
    const Eigen::Isometry3d box = scene.body_pose("music_box");
    const Eigen::Vector3d hinge = box * Eigen::Vector3d(-half_x, 0.0, half_z);
    const Eigen::Vector3d forward = box.linear() * Eigen::Vector3d::UnitX();
    const double r = 0.0085;
    // The index pad under the lid at distance s from the hinge, pressing 2 mm into it, lid at angle a.
    auto under_lid = [&](double a, double s, double press) {
      const Eigen::Vector3d along = std::cos(a) * forward + std::sin(a) * Eigen::Vector3d::UnitZ();
      const Eigen::Vector3d normal = -std::sin(a) * forward + std::cos(a) * Eigen::Vector3d::UnitZ();
      return Eigen::Vector3d(hinge + s * along - (r - press) * normal);
    };
    Eigen::Matrix<double, 3, k_human_fingers> rest;
    const Eigen::Vector3d front = hinge + (2 * half_x + 0.05) * forward;
    rest.col(0) = under_lid(0.0, lid_length - 0.004, -0.002) + 0.04 * forward;
    rest.col(1) = front + Eigen::Vector3d(0.0, 0.02, 0.06);
    rest.col(2) = front + Eigen::Vector3d(0.01, 0.04, 0.06);
    rest.col(3) = front + Eigen::Vector3d(0.0, -0.04, 0.04);
    FingertipKeyframes k;
    k.add(0.0, rest);
    k.add(0.3, rest);
    Eigen::Matrix<double, 3, k_human_fingers> p = rest;
    p.col(0) = under_lid(0.0, lid_length - 0.004, -0.001);
    k.add(1.0, p);
    const double open_rad = 80.0 * M_PI / 180.0;
    for (int i = 1; i <= 5; ++i) {
      p.col(0) = under_lid(open_rad * i / 5.0, lid_length - 0.006, 0.002);
      k.add(1.0 + 0.5 * i, p);
    }
    p.col(0) = under_lid(open_rad, lid_length + 0.03, -0.01);  // slide out from under the lip
    k.add(3.8, p);
    p.col(0) += 0.05 * forward;
    k.add(4.2, p);
    k.add(description().demo_duration_s, p);
    return k;
  }
};

/// The task named in the description (throws SimError for an unknown task).
[[nodiscard]] inline std::unique_ptr<SimTask> make_task(const TaskDescription& description) {
  if (description.task == "paper_sliding") return std::make_unique<PaperSlidingTask>(description);
  if (description.task == "bread_picking") return std::make_unique<BreadPickingTask>(description);
  if (description.task == "card_sliding") return std::make_unique<CardSlidingTask>(description);
  if (description.task == "music_box_opening") return std::make_unique<MusicBoxOpeningTask>(description);
  throw SimError("make_task: unknown task '" + description.task + "'");
}

}  // namespace hudor::sim
