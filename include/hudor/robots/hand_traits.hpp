#pragma once
// The project's robots' hands (kinematics/hand.hpp): written by hand beside the generated models,
// from robots/README.md and ../shared/robots/robot_facts.md.

#include <array>

#include "hudor/kinematics/hand.hpp"
#include "hudor/robots/allegro_hand_right.hpp"
#include "hudor/robots/jaco_allegro.hpp"
#include "hudor/robots/kinova_j2n6s300.hpp"
#include "hudor/robots/kinova_j2n6s300_gripper.hpp"

namespace hudor {

namespace robots::internal {
/// The Allegro v4 on its own or on the JACO: its palm; the thumb's rotator box (link 13) sits inside
/// the palm box (they overlap at 71 % of random configurations and at mid-range, by 7.8 mm: the
/// real palm has a recess there); its joints capped near the real hand's stall torque (about
/// 0.7 N m per joint, Wonik's v4 specification), not the URDF's 15 N m, which would let a position
/// target pressed into an object push with hundreds of newtons; its tips are the human's fingers
/// in order (index, middle, ring, thumb).
struct AllegroHand {
  static constexpr std::string_view palm_link = "allegro_palm";
  static constexpr std::array<LinkPair, 1> excluded_link_pairs{{{"allegro_palm", "allegro_link_13"}}};
  static constexpr std::array<EffortCap, 1> effort_caps{{{"allegro_joint_", 0.7}}};
  static constexpr std::array<int, 4> human_fingers{0, 1, 2, 3};
};
}  // namespace robots::internal

template <>
struct HandTraits<robots::JacoAllegro> : robots::internal::AllegroHand {};
template <>
struct HandTraits<robots::AllegroHandRight> : robots::internal::AllegroHand {};

/// The JACO2 arm alone: no hand; its tip (the tool frame) follows no finger.
template <>
struct HandTraits<robots::KinovaJ2n6s300> : NoHand<robots::KinovaJ2n6s300::num_tips> {};

/// The JACO2's own three-finger gripper (KG-3): link 6 carries the fingers, nothing touches by
/// design, the URDF's 2 N m finger efforts are the vendor's. Finger 1, on the +y side, faces
/// fingers 2 and 3: it follows the human's thumb, fingers 2 and 3 the index and the middle finger.
template <>
struct HandTraits<robots::KinovaJ2n6s300Gripper> {
  static constexpr std::string_view palm_link = "j2n6s300_link_6";
  static constexpr std::array<LinkPair, 0> excluded_link_pairs{};
  static constexpr std::array<EffortCap, 0> effort_caps{};
  static constexpr std::array<int, 3> human_fingers{3, 0, 1};
};

}  // namespace hudor
