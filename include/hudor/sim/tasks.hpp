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
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "hudor/collision/table.hpp"
#include "hudor/core/random.hpp"
#include "hudor/env/environment.hpp"
#include "hudor/env/task_judge.hpp"
#include "hudor/sim/human_hand.hpp"
#include "hudor/sim/scene.hpp"
#include "hudor/sim/task_description.hpp"

namespace hudor::sim {

// What the success measures look at (env/task_judge.hpp: the same types a robot's judge uses).
using env::Stage;
using env::SuccessResult;
using env::TaskState;
using env::TaskTrace;

/// The number of contacts between a hand geom (collision class 2: the robot's links and the
/// simulated human's pads) and the geoms of body `body`.
[[nodiscard]] inline int hand_contacts(const MujocoScene& scene, int body) {
  const mjModel* m = scene.model();
  const mjData* d = scene.data();
  int n = 0;
  for (int i = 0; i < d->ncon; ++i) {
    const int g1 = d->contact[i].geom1, g2 = d->contact[i].geom2;
    const bool on1 = m->geom_bodyid[g1] == body, on2 = m->geom_bodyid[g2] == body;
    n += (on1 && m->geom_contype[g2] == 2) || (on2 && m->geom_contype[g1] == 2);
  }
  return n;
}

namespace internal {

/// A material of the object's colour speckled with a darker shade of the same hue (30 % of the
/// texels): texture a point tracker can hold, all of it inside the colour mask.
[[nodiscard]] inline std::string speckled_material(const std::string& name, const Eigen::Vector3d& rgb) {
  const Eigen::Vector3d dark = 0.6 * rgb;
  return "    <texture name=\"" + name + "_speckle\" type=\"cube\" builtin=\"flat\" mark=\"random\" random=\"0.3\" rgb1=\"" + fmt(rgb) +
         "\" rgb2=\"" + fmt(rgb) + "\" markrgb=\"" + fmt(dark) + "\" width=\"24\" height=\"24\"/>\n"
         "    <material name=\"" + name + "\" texture=\"" + name + "_speckle\" specular=\"0\" shininess=\"0\"/>\n";
}

}  // namespace internal

class SimTask {
 public:
  explicit SimTask(TaskDescription description) : description_(std::move(description)) {}
  virtual ~SimTask() = default;
  SimTask(const SimTask&) = delete;
  SimTask& operator=(const SimTask&) = delete;

  [[nodiscard]] const TaskDescription& description() const { return description_; }
  /// Assets and bodies of the task's objects: the scene the robot works in.
  [[nodiscard]] virtual SceneContent scene_content() const = 0;
  /// The scene of a demonstration: the task's objects and the simulated human hand.
  [[nodiscard]] SceneContent demonstration_scene_content(const HumanHandSpec& hand) const {
    SceneContent c = scene_content();
    c.worldbody_xml += human_hand_xml(hand);
    c.equality_xml += human_hand_equality_xml();
    return c;
  }
  /// The solid the hand's links keep off with the scene's free bodies at `objects` (world frame;
  /// retargeting and every rollout step, see replay_ik): the table top by default.
  [[nodiscard]] virtual collision::Table support_surface(const std::vector<env::ObjectPose>& objects) const {
    static_cast<void>(objects);
    return collision::Table::halfspace(Eigen::Vector3d::UnitZ(), 0.0);
  }
  /// The free body whose start is drawn, and its resting pose with its centre over xy (world, m).
  [[nodiscard]] virtual std::string placed_body() const { return description_.object_body; }
  [[nodiscard]] virtual Eigen::Isometry3d rest_pose(const Eigen::Vector2d& xy_m) const = 0;
  /// Every free body at rest with the placed body's centre over xy (the card's box carries the card).
  [[nodiscard]] virtual std::vector<env::ObjectPose> objects_at(const Eigen::Vector2d& xy_m) const { return {{placed_body(), rest_pose(xy_m)}}; }
  /// The objects with the placed body drawn uniformly over the initial area, scaled by area_scale
  /// about its centre (x, then y, from rng: the same start on every platform).
  [[nodiscard]] std::vector<env::ObjectPose> sample_initial_objects(SplitMix64& rng, double area_scale = 1.0) const {
    const double u = rng.uniform(-0.5, 0.5);
    const double v = rng.uniform(-0.5, 0.5);
    const Eigen::Vector2d xy = description_.area_centre_m + area_scale * description_.area_size_m.cwiseProduct(Eigen::Vector2d(u, v));
    return objects_at(xy);
  }
  /// The state the success measure needs.
  [[nodiscard]] virtual TaskState observe(const MujocoScene& scene) const {
    TaskState s;
    s.time_s = scene.time_s();
    const int body = scene.body_id(description_.object_body);
    s.object_pose = scene.body_pose(body);
    s.placed_pose = scene.body_pose(placed_body());
    s.hand_contacts = hand_contacts(scene, body);
    return s;
  }
  [[nodiscard]] virtual SuccessResult success(const TaskTrace& trace) const = 0;
  /// The person's fingertip keyframes (world), planned from the scene's current state.
  [[nodiscard]] virtual FingertipKeyframes human_script(const MujocoScene& scene) const = 0;

 protected:
  /// The result of a measure against the description's threshold, with the stages before the
  /// success (`earlier`, in order); the success is the last stage, named `last`.
  [[nodiscard]] SuccessResult threshold(double measure, std::vector<Stage> earlier, const std::string& last) const {
    SuccessResult r{measure >= description_.success_threshold, measure, std::move(earlier)};
    r.stages.push_back({last, r.success});
    // A stage counts only when every stage before it was reached.
    for (std::size_t i = 1; i < r.stages.size(); ++i) r.stages[i].reached = r.stages[i].reached && r.stages[i - 1].reached;
    return r;
  }
  /// The object was touched by a hand in some recorded state.
  [[nodiscard]] static Stage touched(const TaskTrace& trace, const std::string& name = "reached") {
    bool any = false;
    for (const TaskState& s : trace) any = any || s.hand_contacts > 0;
    return {name, any};
  }
  /// The object's centre rose at least height_m above its first height at some recorded state.
  [[nodiscard]] static Stage rose(const TaskTrace& trace, double height_m, const std::string& name) {
    const double rest_z = trace.front().object_pose.translation().z();
    bool any = false;
    for (const TaskState& s : trace) any = any || s.object_pose.translation().z() - rest_z >= height_m;
    return {name, any};
  }
  /// The lowest lift of the object's centre above its first height over the last window_s (cm):
  /// lifted and held.
  [[nodiscard]] static double lift_held_cm(const TaskTrace& trace, double window_s) {
    const double rest_z = trace.front().object_pose.translation().z();
    return 100.0 * min_over_last(trace, window_s, [&](const TaskState& s) { return s.object_pose.translation().z() - rest_z; });
  }
  /// The object's half extents: the description's new object's (object.size_m) or the scene's own.
  [[nodiscard]] Eigen::Vector3d object_half(const Eigen::Vector3d& own) const {
    return description_.object_size_m ? Eigen::Vector3d(*description_.object_size_m / 2) : own;
  }
  /// The object's geom attributes of mass and friction: the new object's, or the scene's own (a
  /// new friction takes priority over the other geoms' in every contact).
  [[nodiscard]] std::string object_material(double own_mass, const std::string& own_friction) const {
    using internal::fmt;
    const std::string mass = "mass=\"" + fmt(description_.object_mass_kg.value_or(own_mass)) + "\"";
    if (!description_.object_friction) return mass + " friction=\"" + own_friction + "\"";
    return mass + " friction=\"" + fmt(*description_.object_friction) + " 0.01 0.0001\" priority=\"1\"";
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
/// Measure: the sheet's displacement along +y (cm). Stages: reached (a hand touched the sheet),
/// slid (the measure).
class PaperSlidingTask : public SimTask {
 public:
  using SimTask::SimTask;
  static constexpr double half_x = 0.10, half_y = 0.075, half_z = 0.001, mass = 0.03;

  [[nodiscard]] SceneContent scene_content() const override {
    using internal::fmt;
    const Eigen::Vector3d rgb = description().object_rgb;
    const Eigen::Vector3d light = (rgb + Eigen::Vector3d::Constant(0.6)).cwiseMin(1.0) * 0.9;  // a paler shade of the same hue
    SceneContent c;
    c.asset_xml = "    <texture name=\"paper_pattern\" type=\"2d\" builtin=\"checker\" rgb1=\"" + fmt(rgb) + "\" rgb2=\"" + fmt(light) +
                  "\" width=\"64\" height=\"64\"/>\n"
                  "    <material name=\"paper\" texture=\"paper_pattern\" texrepeat=\"6 4\" specular=\"0\" shininess=\"0\"/>\n";
    c.worldbody_xml = "    <body name=\"paper\" pos=\"0 0 " + fmt(half_z) + "\"><freejoint/><geom name=\"paper\" type=\"box\" size=\"" +
                      fmt(half_x) + " " + fmt(half_y) + " " + fmt(half_z) + "\" material=\"paper\" mass=\"" + fmt(mass) +
                      "\" contype=\"1\" conaffinity=\"3\" condim=\"3\"/></body>\n";
    // Paper on a table slides easily: its own friction with the table (and the floor), not the table's default.
    c.contact_xml = "    <exclude body1=\"world\" body2=\"paper\"/>\n"
                    "    <pair geom1=\"paper\" geom2=\"table\" condim=\"3\" friction=\"0.3 0.3 0.005 0.0001 0.0001\"/>\n"
                    "    <pair geom1=\"paper\" geom2=\"floor\" condim=\"3\"/>\n";
    c.free_bodies = {"paper"};
    return c;
  }
  [[nodiscard]] Eigen::Isometry3d rest_pose(const Eigen::Vector2d& xy) const override {
    return resting_at(xy, half_z);
  }
  [[nodiscard]] SuccessResult success(const TaskTrace& trace) const override {
    return threshold(100.0 * (trace.back().object_pose.translation().y() - trace.front().object_pose.translation().y()), {touched(trace)},
                     "slid");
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
/// held. Measure: the lowest lift of its centre over the last 0.5 s (cm). Stages: reached (a
/// hand touched it), picked (its centre rose 2 cm), held (the measure).
class BreadPickingTask : public SimTask {
 public:
  using SimTask::SimTask;
  static constexpr double half_x = 0.045, half_y = 0.035, half_z = 0.028, mass = 0.04;

  /// The object's half extents (a new object's, TaskDescription::object_size_m, or the bun's).
  [[nodiscard]] Eigen::Vector3d half() const { return object_half({half_x, half_y, half_z}); }

  [[nodiscard]] SceneContent scene_content() const override {
    using internal::fmt;
    const Eigen::Vector3d h = half();
    const std::string shape = description().object_shape.value_or("ellipsoid");
    const std::string size = shape == "cylinder" ? fmt(h.x()) + " " + fmt(h.z()) : fmt(h.x()) + " " + fmt(h.y()) + " " + fmt(h.z());
    SceneContent c;
    c.asset_xml = internal::speckled_material("bread", description().object_rgb);
    // Soft contact (a longer time constant, wider impedance) for the bun's give.
    c.worldbody_xml = "    <body name=\"bread\" pos=\"0 0 " + fmt(h.z()) + "\"><freejoint/><geom name=\"bread\" type=\"" + shape + "\" size=\"" + size +
                      "\" material=\"bread\" " + object_material(mass, "1.0 0.01 0.0001") +
                      " solref=\"0.01 1\" solimp=\"0.8 0.95 0.004\" condim=\"4\" contype=\"1\" conaffinity=\"3\"/></body>\n";
    c.free_bodies = {"bread"};
    return c;
  }
  [[nodiscard]] Eigen::Isometry3d rest_pose(const Eigen::Vector2d& xy) const override {
    return resting_at(xy, half().z());
  }
  [[nodiscard]] SuccessResult success(const TaskTrace& trace) const override {
    return threshold(lift_held_cm(trace, 0.5), {touched(trace), rose(trace, 0.02, "picked")}, "held");
  }
  [[nodiscard]] FingertipKeyframes human_script(const MujocoScene& scene) const override {
    const Eigen::Vector3d c = scene.body_pose("bread").translation();
    const double half_y = half().y();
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
    k.add(4.0, lifted);  // held
    k.add(description().demo_duration_s, lifted);
    return k;
  }
};

/// Card sliding (as the paper's card on a box): a thin card lies on a white box; the thumb presses
/// it and slides it towards the robot until it overhangs the box's edge, the index and middle
/// fingers come up under the overhang, and the pinch lifts the card away. The box starts anywhere
/// in the task's area with the card on it. Measure: the lowest lift of the card's centre over the
/// last 0.5 s (cm). Stages: reached (a hand touched the card), slid (its centre moved 3 cm),
/// lifted (the measure).
class CardSlidingTask : public SimTask {
 public:
  using SimTask::SimTask;
  static constexpr double half_x = 0.0425, half_y = 0.027, half_z = 0.001, mass = 0.01;
  static constexpr double box_half_x = 0.06, box_half_y = 0.05, box_height = 0.07, box_mass = 0.6;
  static constexpr double overhang = 0.035;  // of the slid card beyond the box's robot-side edge

  /// The card's half extents (a new object's, TaskDescription::object_size_m, or the card's).
  [[nodiscard]] Eigen::Vector3d half() const { return object_half({half_x, half_y, half_z}); }

  [[nodiscard]] SceneContent scene_content() const override {
    using internal::fmt;
    SceneContent c;
    c.asset_xml = internal::speckled_material("card", description().object_rgb) +
                  "    <material name=\"card_box\" rgba=\"0.93 0.93 0.91 1\" specular=\"0\"/>\n";
    const Eigen::Vector3d h = half();
    c.worldbody_xml = "    <body name=\"card_box\" pos=\"0 0 " + fmt(box_height / 2) + "\"><freejoint/><geom name=\"card_box\" type=\"box\" size=\"" +
                      fmt(box_half_x) + " " + fmt(box_half_y) + " " + fmt(box_height / 2) + "\" material=\"card_box\" mass=\"" + fmt(box_mass) +
                      "\" friction=\"1.0 0.01 0.0001\" contype=\"1\" conaffinity=\"3\"/></body>\n"
                      "    <body name=\"card\" pos=\"0 0 " + fmt(box_height + h.z()) + "\"><freejoint/><geom name=\"card\" type=\"box\" size=\"" +
                      fmt(h.x()) + " " + fmt(h.y()) + " " + fmt(h.z()) + "\" material=\"card\" " + object_material(mass, "0.8 0.01 0.0001") +
                      " condim=\"4\" contype=\"1\" conaffinity=\"3\"/></body>\n";
    // The card slides on the box (its own friction) and lands on the table or the floor if dropped.
    c.contact_xml = "    <exclude body1=\"world\" body2=\"card\"/>\n"
                    "    <exclude body1=\"card_box\" body2=\"card\"/>\n"
                    "    <pair geom1=\"card\" geom2=\"card_box\" condim=\"3\" friction=\"0.3 0.3 0.005 0.0001 0.0001\"/>\n"
                    "    <pair geom1=\"card\" geom2=\"table\" condim=\"3\"/>\n"
                    "    <pair geom1=\"card\" geom2=\"floor\" condim=\"3\"/>\n";
    c.free_bodies = {"card_box", "card"};
    return c;
  }
  [[nodiscard]] std::string placed_body() const override { return "card_box"; }
  [[nodiscard]] Eigen::Isometry3d rest_pose(const Eigen::Vector2d& xy) const override { return resting_at(xy, box_height / 2); }
  [[nodiscard]] std::vector<env::ObjectPose> objects_at(const Eigen::Vector2d& xy) const override {
    return {{"card_box", rest_pose(xy)}, {"card", resting_at(xy, box_height + half().z())}};
  }
  /// The box: the hand works around it, above the table.
  [[nodiscard]] collision::Table support_surface(const std::vector<env::ObjectPose>& objects) const override {
    for (const env::ObjectPose& o : objects)
      if (o.name == "card_box") return collision::Table::box(o.H_OW, Eigen::Vector3d(2 * box_half_x, 2 * box_half_y, box_height));
    throw SimError("card_sliding: no pose for the card's box among the objects");
  }
  [[nodiscard]] SuccessResult success(const TaskTrace& trace) const override {
    const Eigen::Vector2d start = trace.front().object_pose.translation().head<2>();
    bool slid = false;
    for (const TaskState& s : trace) slid = slid || (s.object_pose.translation().head<2>() - start).norm() >= 0.03;
    return threshold(lift_held_cm(trace, 0.5), {touched(trace), {"slid", slid}}, "lifted");
  }
  [[nodiscard]] FingertipKeyframes human_script(const MujocoScene& scene) const override {
    const Eigen::Vector3d c = scene.body_pose("card").translation();
    const double half_x = half().x(), half_z = half().z();
    const double top = c.z() + half_z;
    const double bottom = c.z() - half_z;
    const double edge_x = scene.body_pose("card_box").translation().x() - box_half_x;  // the box's edge on the robot's side
    const double end_x = edge_x - overhang;                                      // the slid card's robot-side end
    const double slide = std::max(0.0, (c.x() - half_x) - end_x);
    const double r_index = 0.0085, r_middle = 0.009, r_thumb = 0.0105;
    const double thumb_x = c.x() + 0.02;
    const double pinch_x = edge_x - 0.5 * overhang;  // the middle of the overhang
    // As the real robot does it: the hand's fingers hang down on the robot's side of the thumb;
    // index, middle and ring side by side along y, the ring a little higher.
    const auto fingers_at = [&](Eigen::Matrix<double, 3, k_human_fingers>& p, double x, double z) {
      p.col(0) = Eigen::Vector3d(x, c.y() - 0.012, z);
      p.col(1) = Eigen::Vector3d(x, c.y() + 0.012, z);
      p.col(2) = Eigen::Vector3d(x - 0.005, c.y() + 0.036, z + 0.01);
    };
    Eigen::Matrix<double, 3, k_human_fingers> start;
    start.col(3) = Eigen::Vector3d(thumb_x, c.y(), top + 0.05);
    fingers_at(start, thumb_x - 0.035, top + 0.045);
    Eigen::Matrix<double, 3, k_human_fingers> press = start;  // the thumb on the card
    press.col(3).z() = top + r_thumb - 0.002;
    fingers_at(press, thumb_x - 0.035, top + 0.06);  // well clear of the card: only the thumb touches it
    Eigen::Matrix<double, 3, k_human_fingers> slid = press;  // slid until it overhangs the edge
    slid.row(0).array() -= slide;
    Eigen::Matrix<double, 3, k_human_fingers> past = slid;  // the fingers beyond the card's end, then below it
    fingers_at(past, end_x - 0.02, top + 0.02);
    past.col(3).z() = top + r_thumb;
    Eigen::Matrix<double, 3, k_human_fingers> below = past;
    fingers_at(below, end_x - 0.02, bottom - r_middle - 0.005);
    Eigen::Matrix<double, 3, k_human_fingers> under = below;  // under the overhang, the thumb above them
    fingers_at(under, pinch_x, bottom - r_middle - 0.005);
    under.col(3) = Eigen::Vector3d(pinch_x + 0.004, c.y(), top + r_thumb + 0.003);
    Eigen::Matrix<double, 3, k_human_fingers> pinch = under;  // pressed together through the card
    pinch.col(0).z() = bottom - r_index + 0.002;
    pinch.col(1).z() = bottom - r_middle + 0.002;
    pinch.col(3).z() = top + r_thumb - 0.002;
    Eigen::Matrix<double, 3, k_human_fingers> lifted = pinch;
    lifted.row(2).array() += 0.07;
    lifted.row(0).array() -= 0.03;  // and away from the box
    FingertipKeyframes k;
    k.add(0.0, start);
    k.add(0.3, start);
    k.add(0.9, press);
    k.add(1.1, press);
    k.add(2.6, slid);
    k.add(2.9, past);
    k.add(3.3, below);
    k.add(3.7, under);
    k.add(4.0, pinch);
    k.add(4.2, pinch);
    k.add(5.4, lifted);
    k.add(5.9, lifted);  // held
    k.add(description().demo_duration_s, lifted);
    return k;
  }
};

/// Music box opening: a light box whose hinged lid is held shut (and, once open, held) by joint
/// friction; the thumb steadies the box on a ledge beside the lid while the index finger lifts the
/// lid's lip and swings it open. Measure: the smallest lid angle over the last 5 frames at the
/// control rate (deg). Stages: lid reached (a hand touched the lid), opened (the lid at 45 deg or
/// more at some state), stabilised (the measure: held open).
class MusicBoxOpeningTask : public SimTask {
 public:
  using SimTask::SimTask;
  // The box's frame: the hinge along its -x top edge, the lid's lip over its +x side; ledges on its
  // +-y sides for the thumb.
  static constexpr double half_x = 0.045, half_y = 0.055, half_z = 0.025, mass = 0.2;
  static constexpr double lip = 0.02, lid_half_y = 0.038, lid_half_thickness = 0.006;
  static constexpr double lid_length = 2 * half_x + lip;
  inline static const Eigen::Vector3d box_rgb{0.1, 0.55, 0.25};  ///< green, the lid's support (object.support_mask_hsv)

  [[nodiscard]] SceneContent scene_content() const override {
    using internal::fmt;
    SceneContent c;
    // Both speckled, as a real box is textured: a point tracker follows the box too (the task's
    // object.support_mask_hsv), not only the lid.
    c.asset_xml = internal::speckled_material("music_box", box_rgb) + internal::speckled_material("music_box_lid", description().object_rgb);
    c.worldbody_xml =
        "    <body name=\"music_box\" pos=\"0 0 " + fmt(half_z) + "\"><freejoint/>\n"
        "      <geom name=\"music_box\" type=\"box\" size=\"" + fmt(half_x) + " " + fmt(half_y) + " " + fmt(half_z) +
        "\" material=\"music_box\" mass=\"" + fmt(mass) + "\" friction=\"1.0 0.01 0.0001\" contype=\"1\" conaffinity=\"3\"/>\n"
        "      <body name=\"music_box_lid\" pos=\"" + fmt(-half_x) + " 0 " + fmt(half_z) + "\">\n"
        "        <joint name=\"music_box_hinge\" type=\"hinge\" axis=\"0 -1 0\" range=\"0 2.0\" frictionloss=\"0.05\" damping=\"0.01\"/>\n"
        "        <geom name=\"music_box_lid\" type=\"box\" size=\"" + fmt(lid_length / 2) + " " + fmt(lid_half_y) + " " + fmt(lid_half_thickness) +
        "\" pos=\"" + fmt(lid_length / 2) + " 0 " + fmt(lid_half_thickness) + "\" material=\"music_box_lid\" mass=\"0.05\" contype=\"1\" conaffinity=\"3\"/>\n"
        "      </body>\n"
        "    </body>\n";
    c.free_bodies = {"music_box"};
    return c;
  }
  [[nodiscard]] std::string placed_body() const override { return "music_box"; }
  /// The box's yaw in the world: the hinge along its +y side (the person's right), the lip along
  /// -y, so the index lifts the lid from the side and the camera sees it open in the image plane.
  /// (With the lip towards the person the hand hid the lid from the camera; towards the robot, the
  /// lid's top turned away from the camera as it opened, and the replayed hand could not open it.)
  static constexpr double yaw_rad = -M_PI / 2;
  [[nodiscard]] Eigen::Isometry3d rest_pose(const Eigen::Vector2d& xy) const override {
    Eigen::Isometry3d h = resting_at(xy, half_z);
    h.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    return h;
  }
  [[nodiscard]] TaskState observe(const MujocoScene& scene) const override {
    TaskState s = SimTask::observe(scene);
    const int joint = scene.named_id(mjOBJ_JOINT, "music_box_hinge");
    s.joint_rad = scene.data()->qpos[scene.model()->jnt_qposadr[joint]];
    return s;
  }
  [[nodiscard]] SuccessResult success(const TaskTrace& trace) const override {
    const double window_s = (5 - 1) / description().control_rate_hz;  // 5 frames at the control rate
    bool opened = false;
    for (const TaskState& s : trace) opened = opened || s.joint_rad * 180.0 / M_PI >= description().success_threshold;
    return threshold(min_over_last(trace, window_s, [](const TaskState& s) { return s.joint_rad; }) * 180.0 / M_PI,
                     {touched(trace, "lid reached"), {"opened", opened}}, "stabilised");
  }
  [[nodiscard]] FingertipKeyframes human_script(const MujocoScene& scene) const override {
    const Eigen::Isometry3d box = scene.body_pose("music_box");
    const Eigen::Vector3d hinge = box * Eigen::Vector3d(-half_x, 0.0, half_z);
    const Eigen::Vector3d forward = box.linear() * Eigen::Vector3d::UnitX();  // hinge to lip
    const Eigen::Vector3d side = box.linear() * Eigen::Vector3d::UnitY();
    const double r_index = 0.0085, r_thumb = 0.0105;
    // The index pad under the lid at distance s from the hinge and lateral offset y, pressing
    // `press` into it (negative: clear of it), lid at angle a.
    auto under_lid = [&](double a, double s, double y, double press) {
      const Eigen::Vector3d along = std::cos(a) * forward + std::sin(a) * Eigen::Vector3d::UnitZ();
      const Eigen::Vector3d normal = -std::sin(a) * forward + std::cos(a) * Eigen::Vector3d::UnitZ();
      return Eigen::Vector3d(hinge + s * along + y * side - (r_index - press) * normal);
    };
    // The index a little towards the thumb's ledge (the box's +y side), the middle and ring beside it
    // on the other side, the Allegro's finger spacing apart.
    const double index_y = 0.012;
    const Eigen::Vector3d thumb_on = box * Eigen::Vector3d(0.5 * half_x, half_y - 0.008, half_z + r_thumb - 0.002);
    const Eigen::Vector3d thumb_above = thumb_on + Eigen::Vector3d(0.0, 0.0, 0.03);
    Eigen::Matrix<double, 3, k_human_fingers> rest;
    rest.col(0) = under_lid(0.0, lid_length - 0.006, index_y, -0.003) + 0.03 * forward;
    // Middle and ring curled beside the index, below the lip and clear of the box.
    const auto others = [&](Eigen::Matrix<double, 3, k_human_fingers>& p, const Eigen::Vector3d& index) {
      p.col(1) = index - 0.04 * side + 0.015 * forward - Eigen::Vector3d(0, 0, 0.012);
      p.col(2) = index - 0.08 * side + 0.02 * forward - Eigen::Vector3d(0, 0, 0.008);
    };
    others(rest, rest.col(0));
    rest.col(3) = thumb_above;
    FingertipKeyframes k;
    k.add(0.0, rest);
    k.add(0.3, rest);
    Eigen::Matrix<double, 3, k_human_fingers> p = rest;
    p.col(3) = thumb_on;
    k.add(0.7, p);
    p.col(0) = under_lid(0.0, lid_length - 0.006, index_y, -0.001);
    others(p, p.col(0));
    k.add(1.1, p);
    const double open_rad = 80.0 * M_PI / 180.0;
    for (int i = 1; i <= 5; ++i) {
      p.col(0) = under_lid(open_rad * i / 5.0, lid_length - 0.008, index_y, 0.002);
      others(p, under_lid(0.0, lid_length - 0.006, index_y, -0.001));
      k.add(1.1 + 0.5 * i, p);
    }
    p.col(0) = under_lid(open_rad, lid_length + 0.02, index_y, -0.012);  // slide out past the lip
    k.add(3.9, p);
    p.col(0) += 0.03 * forward + Eigen::Vector3d(0, 0, -0.01);
    p.col(3) = thumb_above;
    k.add(4.3, p);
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
