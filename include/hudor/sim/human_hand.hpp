#pragma once
// The simulated human hand of the demonstrations: four mocap-led fingertips (index, middle,
// ring, thumb) with human pad sizes and skin colour, each with a visual-only distal phalanx, and a
// scripted fingertip trajectory (keyframes, smoothly interpolated). It is not the robot: the
// morphology gap between these fingers and the Allegro's is part of what the learner faces.
//
// The hand's hand-tracking model: a headset frame (H_OW, headset to world) and the errors of its
// fingertip estimates, sampled at the headset's rate: a depth bias drawn per demonstration, a
// per-finger bias, an error correlated in time that grows while a fingertip is occluded or in
// contact, and white noise (HeadsetModel).

#include <mujoco/mujoco.h>

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "hudor/core/random.hpp"
#include "hudor/kinematics/hand.hpp"
#include "hudor/sim/error.hpp"
#include "hudor/sim/scene.hpp"

namespace hudor::sim {

inline constexpr int k_human_fingers = k_human_fingertips;  // kinematics/hand.hpp
inline constexpr std::array<const char*, k_human_fingers> k_human_finger_names{"index", "middle", "ring", "thumb"};

/// Sizes (adult hand, fingertip pad as a sphere) and colour.
struct HumanHandSpec {
  std::array<double, k_human_fingers> pad_radius_m{0.0085, 0.009, 0.0082, 0.0105};
  std::array<double, k_human_fingers> phalanx_length_m{0.024, 0.026, 0.024, 0.03};
  Eigen::Vector4d skin_rgba{0.87, 0.67, 0.55, 1.0};
  double friction = 1.2;  // skin on paper or cardboard
  /// Where the fingertips wait when the hand is not in use (out of view, above the scene).
  Eigen::Vector3d parked_m{0.0, 0.0, 3.0};
};

/// The body of fingertip f (dynamic: it has a real velocity, so its friction drags objects) and the
/// mocap body that leads it through a stiff weld.
[[nodiscard]] inline std::string human_fingertip_body(int f) { return std::string("human_") + k_human_finger_names[static_cast<std::size_t>(f)]; }
[[nodiscard]] inline std::string human_target_body(int f) { return human_fingertip_body(f) + "_target"; }

/// MJCF for the hand (worldbody part): per fingertip a mocap target and a free body welded to it,
/// carrying the collision pad (sphere) and a visual-only capsule along its local +z (the phalanx).
[[nodiscard]] inline std::string human_hand_xml(const HumanHandSpec& hand) {
  using internal::fmt;
  std::string xml;
  for (int f = 0; f < k_human_fingers; ++f) {
    const double r = hand.pad_radius_m[static_cast<std::size_t>(f)];
    const double l = hand.phalanx_length_m[static_cast<std::size_t>(f)];
    const std::string pos = fmt(hand.parked_m + Eigen::Vector3d(0.05 * f, 0, 0));
    xml += "    <body name=\"" + human_target_body(f) + "\" mocap=\"true\" pos=\"" + pos + "\"/>\n";
    xml += "    <body name=\"" + human_fingertip_body(f) + "\" pos=\"" + pos + "\"><freejoint/>\n"
           "      <geom type=\"sphere\" size=\"" + fmt(r) + "\" rgba=\"" + fmt(hand.skin_rgba) + "\" friction=\"" + fmt(hand.friction) +
           " 0.01 0.0001\" mass=\"0.02\" contype=\"2\" conaffinity=\"1\" condim=\"4\"/>\n"
           "      <geom type=\"capsule\" fromto=\"0 0 0 0 0 " + fmt(l) + "\" size=\"" + fmt(0.95 * r) + "\" rgba=\"" + fmt(hand.skin_rgba) +
           "\" contype=\"0\" conaffinity=\"0\" mass=\"0.005\"/>\n"
           "    </body>\n";
  }
  return xml;
}

/// MJCF for the hand (equality part): the welds from the mocap targets to the fingertips.
[[nodiscard]] inline std::string human_hand_equality_xml() {
  std::string xml;
  for (int f = 0; f < k_human_fingers; ++f)
    xml += "    <weld body1=\"" + human_target_body(f) + "\" body2=\"" + human_fingertip_body(f) + "\" solref=\"0.004 1\"/>\n";
  return xml;
}

/// Fingertip positions (world, m) at given times; positions between keyframes follow a
/// smoothstep (zero velocity at each keyframe), as a person's deliberate moves do.
struct FingertipKeyframes {
  std::vector<double> time_s;
  std::vector<Eigen::Matrix<double, 3, k_human_fingers>> position_m;

  void add(double t, const Eigen::Matrix<double, 3, k_human_fingers>& p) {
    if (!time_s.empty() && !(t > time_s.back())) throw SimError("FingertipKeyframes: time " + internal::fmt(t) + " does not increase");
    time_s.push_back(t);
    position_m.push_back(p);
  }
  [[nodiscard]] double duration_s() const { return time_s.empty() ? 0.0 : time_s.back(); }
  [[nodiscard]] Eigen::Matrix<double, 3, k_human_fingers> at(double t) const {
    if (t <= time_s.front()) return position_m.front();
    if (t >= time_s.back()) return position_m.back();
    std::size_t k = 1;
    while (time_s[k] < t) ++k;
    const double u = (t - time_s[k - 1]) / (time_s[k] - time_s[k - 1]);
    const double s = u * u * (3.0 - 2.0 * u);
    return (1.0 - s) * position_m[k - 1] + s * position_m[k];
  }
};

/// Moves the hand's mocap targets to p (world, m); the phalanges point along `finger_up` (world).
inline void set_human_fingertips(const mjModel* m, mjData* d, const Eigen::Matrix<double, 3, k_human_fingers>& p,
                                 const Eigen::Vector3d& finger_up = Eigen::Vector3d(0.3, 0.0, 1.0)) {
  const Eigen::Quaterniond q = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), finger_up.normalized());
  for (int f = 0; f < k_human_fingers; ++f) {
    const int body = mj_name2id(m, mjOBJ_BODY, human_target_body(f).c_str());
    if (body < 0 || m->body_mocapid[body] < 0) throw SimError("the scene has no human hand (mocap body " + human_target_body(f) + ")");
    const int id = m->body_mocapid[body];
    for (int a = 0; a < 3; ++a) d->mocap_pos[3 * id + a] = p(a, f);
    d->mocap_quat[4 * id + 0] = q.w();
    d->mocap_quat[4 * id + 1] = q.x();
    d->mocap_quat[4 * id + 2] = q.y();
    d->mocap_quat[4 * id + 3] = q.z();
  }
}

/// The headset's hand tracking: fingertip estimates in the headset frame at rate_hz, with these
/// errors (all in the headset frame; docs/sim_tasks_gap.md gives the published figures they are
/// sized from and what is our assumption):
///  - a depth bias along the headset's optical axis, shared by the fingers, constant within a
///    demonstration and drawn anew for each (depth_bias_m, depth_bias_sigma_m);
///  - a constant per-finger bias (bias_sigma_m);
///  - a time-correlated error per finger and axis, a first-order autoregressive process (the
///    sampled Ornstein-Uhlenbeck process) with time constant drift_time_constant_s whose standard
///    deviation is drift_sigma_m while the fingertip is in view and free, and grows to
///    sqrt(drift^2 + occluded^2) while the headset's view of it is blocked (by the object, the
///    other fingers or anything in the scene) and by contact_sigma_m likewise while it touches
///    something: egocentric hand tracking errs most during manipulation;
///  - white noise per sample (noise_sigma_m);
/// and the headset-to-world calibration a user would get (the true H_OW perturbed by
/// calibration_sigma_m and calibration_sigma_rad; it knows nothing of the depth bias).
/// constant() is the model before issue 25 (a fixed 15 mm depth bias and white noise).
struct HeadsetModel {
  Eigen::Isometry3d H_OW = default_headset_pose();  // true headset -> world
  double rate_hz = 60.0;
  /// Per finger, constant over a demonstration: the error of one finger relative to the others.
  /// Smaller than the hand's depth error (below): a hand-tracking model fits the whole articulated
  /// hand, so its fingers err together. 1.5 mm is our assumption (no measured figure for the spread
  /// between the fingers of one hand was found); with 4 mm, the replay's outcome at a demonstration
  /// seed depended on whether one finger's draw happened to reach the object (docs/sim_tasks_gap.md).
  double bias_sigma_m = 0.0015;
  double noise_sigma_m = 0.0015;      // per sample and axis
  /// The error of the H_OW the user estimates from the table marker averaged over many frames
  /// (the reference averages 50): 1.5 mm and 2 mrad, our assumption.
  double calibration_sigma_m = 0.0015;
  double calibration_sigma_rad = 0.002;
  /// The systematic depth error of egocentric, camera-based hand tracking (m, positive: the
  /// estimate sits nearer the headset than the true fingertip, along the headset's +z, i.e.
  /// against its forward -z), shared by all fingers and constant over a demonstration: its mean
  /// over demonstrations. Putting the error along the viewing axis is our modelling assumption:
  /// headset cameras resolve depth worst (a few-centimetre stereo baseline, or a prior on the
  /// hand's size). The size: Abdlkarim et al. (Behav. Res. Methods 56:1052, 2023, doi
  /// 10.3758/s13428-022-02051-8) measured a mean fingertip position error of 1.1 cm for the Meta
  /// Quest 2 against fixed targets with the hand in view; 12 mm here, the other terms adding the
  /// rest. With the default headset pose 12 mm lifts the estimate about 8.9 mm and moves it about
  /// 8.0 mm towards the person (+x).
  double depth_bias_m = 0.012;
  /// Spread of the depth bias between demonstrations (m; 0 keeps it at depth_bias_m): the error a
  /// fixed-target study averages differs between sessions, users and head poses; 3 mm is our
  /// assumption (95 % of demonstrations within 6-18 mm).
  double depth_bias_sigma_m = 0.003;
  /// The time-correlated error (per finger and axis, m, s): its standard deviation while the
  /// fingertip is in view and touches nothing, and its time constant. 1.5 mm and 1 s are our
  /// assumptions: hand-tracking estimates are filtered over frames (Abdlkarim et al. measured 45 ms
  /// of delay) and fitted to a hand model, so their errors persist for many frames, not one.
  double drift_sigma_m = 0.0015;
  double drift_time_constant_s = 1.0;
  /// What the time-correlated error's standard deviation gains (root-sum-square, per axis, m) while
  /// the headset's view of the fingertip is blocked, and while it is in contact with anything but
  /// the other fingers. 4 and 3 mm are our assumptions, sized so that a manipulation's mean
  /// fingertip error (14-16 mm in the demonstrations, docs/sim_tasks_gap.md) stays within the
  /// near-range median errors measured for the Quest in motion (below 1.75 cm within 75 cm:
  /// Reimer et al., Front. Virtual Real. 4:1169313, 2023); egocentric hand pose estimation errs most
  /// in heavy occlusion and close contact with objects (Fan et al., HANDS23, ECCV 2024).
  double occluded_sigma_m = 0.004;
  double contact_sigma_m = 0.003;

  /// The standard deviation (m, per axis) of the time-correlated error of a fingertip in this state.
  [[nodiscard]] double drift_sigma(bool occluded, bool in_contact) const {
    const double o = occluded ? occluded_sigma_m : 0.0, c = in_contact ? contact_sigma_m : 0.0;
    return std::sqrt(drift_sigma_m * drift_sigma_m + o * o + c * c);
  }

  /// The model of the results before issue 25: a fixed 15 mm depth bias, no time-correlated error.
  [[nodiscard]] static HeadsetModel constant() {
    HeadsetModel m;
    m.depth_bias_m = 0.015;
    m.depth_bias_sigma_m = 0.0;
    m.drift_sigma_m = m.occluded_sigma_m = m.contact_sigma_m = 0.0;
    return m;
  }

  /// Above the table on the far side from the robot, looking down at the task area.
  static Eigen::Isometry3d default_headset_pose() {
    Eigen::Isometry3d h = Eigen::Isometry3d::Identity();
    const Eigen::Vector3d eye(0.45, 0.05, 0.5);
    const Eigen::Vector3d forward = (Eigen::Vector3d(0.0, 0.0, 0.0) - eye).normalized();
    // Headset axes (Quest convention): x right, y up, -z forward.
    const Eigen::Vector3d x = forward.cross(Eigen::Vector3d::UnitZ()).normalized();
    const Eigen::Vector3d y = x.cross(forward);
    h.linear().col(0) = x;
    h.linear().col(1) = y;
    h.linear().col(2) = -forward;
    h.translation() = eye;
    return h;
  }
};

/// One demonstration's draws of the headset's constant errors.
struct HeadsetErrors {
  Eigen::Matrix<double, 3, k_human_fingers> bias_m = Eigen::Matrix<double, 3, k_human_fingers>::Zero();
  Eigen::Isometry3d H_OW_estimated = Eigen::Isometry3d::Identity();
  double depth_bias_m = 0.0;  // towards the headset along its optical axis (HeadsetModel::depth_bias_m)

  /// The depth bias as a vector in the headset frame (m): along +z, the optical axis towards the headset.
  [[nodiscard]] Eigen::Vector3d depth_bias_headset_m() const { return Eigen::Vector3d(0.0, 0.0, depth_bias_m); }
  /// What the headset's constant errors add to finger f's true position in its frame (m).
  [[nodiscard]] Eigen::Vector3d fingertip_offset_headset_m(int f) const { return bias_m.col(f) + depth_bias_headset_m(); }

  /// Draws them from rng, always the same count of draws whatever the model's sizes (so a model
  /// with one error switched off draws the same other errors from the same seed).
  [[nodiscard]] static HeadsetErrors draw(const HeadsetModel& model, SplitMix64& rng) {
    HeadsetErrors e;
    for (int f = 0; f < k_human_fingers; ++f)
      for (int a = 0; a < 3; ++a) e.bias_m(a, f) = model.bias_sigma_m * standard_normal(rng);
    Eigen::Vector3d axis;
    for (int a = 0; a < 3; ++a) axis[a] = standard_normal(rng);
    const double angle = model.calibration_sigma_rad * standard_normal(rng);
    e.H_OW_estimated = model.H_OW;
    e.H_OW_estimated.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix() * model.H_OW.linear();
    Eigen::Vector3d shift;
    for (int a = 0; a < 3; ++a) shift[a] = standard_normal(rng);
    e.H_OW_estimated.translation() += model.calibration_sigma_m * shift;
    e.depth_bias_m = normal(rng, model.depth_bias_m, model.depth_bias_sigma_m);
    return e;
  }
};

/// The time-correlated part of the fingertip estimates' error (HeadsetModel): per finger and axis
/// of the headset frame, e_{k+1} = rho e_k + sqrt(1 - rho^2) sigma_k n_k with rho = exp(-dt / tau)
/// and sigma_k the fingertip's state's standard deviation (HeadsetModel::drift_sigma), so that the
/// error relaxes towards that state's spread within about tau. It starts from the free state's
/// stationary distribution.
class FingertipDrift {
 public:
  using Errors = Eigen::Matrix<double, 3, k_human_fingers>;

  FingertipDrift(const HeadsetModel& model, SplitMix64& rng)
      : model_(model), rho_(model.drift_time_constant_s > 0.0 ? std::exp(-1.0 / (model.rate_hz * model.drift_time_constant_s)) : 0.0) {
    for (int f = 0; f < k_human_fingers; ++f)
      for (int a = 0; a < 3; ++a) e_(a, f) = model.drift_sigma_m * standard_normal(rng);
  }

  /// The error of the current sample (m, headset frame).
  [[nodiscard]] const Errors& value() const { return e_; }
  /// Advances one headset sample, each finger's spread set by its state during the sample.
  const Errors& step(const std::array<bool, k_human_fingers>& occluded, const std::array<bool, k_human_fingers>& in_contact, SplitMix64& rng) {
    const double gain = std::sqrt(1.0 - rho_ * rho_);
    for (int f = 0; f < k_human_fingers; ++f) {
      const auto i = static_cast<std::size_t>(f);
      const double sigma = model_.drift_sigma(occluded[i], in_contact[i]);
      for (int a = 0; a < 3; ++a) e_(a, f) = rho_ * e_(a, f) + gain * sigma * standard_normal(rng);
    }
    return e_;
  }
  /// The per-sample correlation of the process.
  [[nodiscard]] double rho() const { return rho_; }

 private:
  HeadsetModel model_;
  double rho_;
  Errors e_ = Errors::Zero();
};

/// Per human fingertip, whether the straight line from `eye` (world, m; the headset) to its centre
/// passes through any visible geom before the pad (its own body's geoms excepted): the headset's
/// view of it is blocked, by the object, another finger or the robot.
[[nodiscard]] inline std::array<bool, k_human_fingers> human_fingertips_occluded(const mjModel* m, const mjData* d, const Eigen::Vector3d& eye,
                                                                                 const HumanHandSpec& hand) {
  std::array<bool, k_human_fingers> out{};
  for (int f = 0; f < k_human_fingers; ++f) {
    const int body = mj_name2id(m, mjOBJ_BODY, human_fingertip_body(f).c_str());
    if (body < 0) throw SimError("the scene has no human hand (body " + human_fingertip_body(f) + ")");
    const Eigen::Vector3d p(d->xpos[3 * body], d->xpos[3 * body + 1], d->xpos[3 * body + 2]);
    const Eigen::Vector3d ray = p - eye;
    const double length = ray.norm();
    mjtNum from[3] = {eye.x(), eye.y(), eye.z()};
    mjtNum direction[3] = {ray.x() / length, ray.y() / length, ray.z() / length};
    int geom = -1;
    const mjtNum hit = mj_ray(m, d, from, direction, nullptr, 1, body, &geom);
    out[static_cast<std::size_t>(f)] = hit >= 0.0 && hit < length - hand.pad_radius_m[static_cast<std::size_t>(f)];
  }
  return out;
}

/// Per human fingertip, whether its pad touches anything but the hand's own bodies (an object, the
/// table).
[[nodiscard]] inline std::array<bool, k_human_fingers> human_fingertips_in_contact(const mjModel* m, const mjData* d) {
  std::array<int, k_human_fingers> bodies{};
  for (int f = 0; f < k_human_fingers; ++f) bodies[static_cast<std::size_t>(f)] = mj_name2id(m, mjOBJ_BODY, human_fingertip_body(f).c_str());
  const auto finger_of = [&](int geom) {
    for (int f = 0; f < k_human_fingers; ++f)
      if (m->geom_bodyid[geom] == bodies[static_cast<std::size_t>(f)]) return f;
    return -1;
  };
  std::array<bool, k_human_fingers> out{};
  for (int c = 0; c < d->ncon; ++c) {
    const int f1 = finger_of(d->contact[c].geom1), f2 = finger_of(d->contact[c].geom2);
    if (f1 >= 0 && f2 < 0) out[static_cast<std::size_t>(f1)] = true;
    if (f2 >= 0 && f1 < 0) out[static_cast<std::size_t>(f2)] = true;
  }
  return out;
}

}  // namespace hudor::sim
