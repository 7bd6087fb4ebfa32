#pragma once
// The simulated human hand of the demonstrations: four mocap-led fingertips (index, middle,
// ring, thumb) with human pad sizes and skin colour, each with a visual-only distal phalanx, and a
// scripted fingertip trajectory (keyframes, smoothly interpolated). It is not the robot: the
// morphology gap between these fingers and the Allegro's is part of what the learner faces.
//
// The hand's hand-tracking model: a headset frame (H_OW, headset to world), per-finger bias and
// white noise on the fingertip estimates, sampled at the headset's rate.

#include <mujoco/mujoco.h>

#include <array>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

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

/// The headset's hand tracking: fingertip estimates in the headset frame at rate_hz, with a
/// depth bias along the headset's optical axis, a constant per-finger bias and white noise (all in
/// the headset frame), and the headset-to-world calibration a user would get (the true H_OW
/// perturbed by calibration_sigma_m and calibration_sigma_rad; it knows nothing of the depth bias).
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
  /// against its forward -z), shared by all fingers and constant over a demonstration. Putting the
  /// error along the viewing axis is our modelling assumption: headset cameras resolve depth worst
  /// (a few-centimetre stereo baseline, or a prior on the hand's size). The size: Abdlkarim et al.
  /// (Behav. Res. Methods 56:1052, 2023, doi 10.3758/s13428-022-02051-8) measured a mean
  /// fingertip position error of 1.1 cm for the Meta Quest 2 against fixed targets; 15 mm is
  /// somewhat above it for the occlusions of manipulation (an assumption, not a measurement).
  /// With the default headset pose it lifts the estimate about 11 mm and moves it about 10 mm
  /// towards the person (+x).
  double depth_bias_m = 0.015;
  /// Spread of depth_bias_m between demonstrations (m); 0 keeps it fixed at depth_bias_m.
  double depth_bias_sigma_m = 0.0;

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

/// One demonstration's draws of the headset errors.
struct HeadsetErrors {
  Eigen::Matrix<double, 3, k_human_fingers> bias_m = Eigen::Matrix<double, 3, k_human_fingers>::Zero();
  Eigen::Isometry3d H_OW_estimated = Eigen::Isometry3d::Identity();
  double depth_bias_m = 0.0;  // towards the headset along its optical axis (HeadsetModel::depth_bias_m)

  /// The depth bias as a vector in the headset frame (m): along +z, the optical axis towards the headset.
  [[nodiscard]] Eigen::Vector3d depth_bias_headset_m() const { return Eigen::Vector3d(0.0, 0.0, depth_bias_m); }
  /// What the headset adds to finger f's true position in its frame, before the noise (m).
  [[nodiscard]] Eigen::Vector3d fingertip_offset_headset_m(int f) const { return bias_m.col(f) + depth_bias_headset_m(); }

  [[nodiscard]] static HeadsetErrors draw(const HeadsetModel& model, std::mt19937_64& rng) {
    std::normal_distribution<double> normal(0.0, 1.0);
    HeadsetErrors e;
    for (int f = 0; f < k_human_fingers; ++f)
      for (int a = 0; a < 3; ++a) e.bias_m(a, f) = model.bias_sigma_m * normal(rng);
    Eigen::Vector3d axis(normal(rng), normal(rng), normal(rng));
    const double angle = model.calibration_sigma_rad * normal(rng);
    e.H_OW_estimated = model.H_OW;
    e.H_OW_estimated.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix() * model.H_OW.linear();
    e.H_OW_estimated.translation() += model.calibration_sigma_m * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    // Drawn last: spreading it changes none of the draws above.
    e.depth_bias_m = model.depth_bias_m + (model.depth_bias_sigma_m > 0.0 ? model.depth_bias_sigma_m * normal(rng) : 0.0);
    return e;
  }
};

}  // namespace hudor::sim
