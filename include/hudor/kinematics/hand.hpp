#pragma once
// What the library needs to know about a robot's hand beyond its kinematics, as a trait a user
// specialises for a model (include/hudor/robots/hand_traits.hpp does so for the project's robots):
//   palm_link            the hand's palm: links below it are fingers, for the collision checks
//                        (collision::SelfCollisionOptions::palm_link); empty: no hand
//   excluded_link_pairs  link pairs never checked for self collision (parts that touch by design)
//   effort_caps          joints (by name prefix) whose effort the simulator caps below the model's
//   human_fingers        for each robot tip, the human fingertip it follows (0 index, 1 middle,
//                        2 ring, 3 thumb): a demonstration's fingertips become the robot's tip
//                        targets through it, and a task's exploration mask (written over the
//                        human's fingers) becomes the robot's
// The primary template is declared only: a model without a specialisation does not compile where
// its hand is needed (the collision options, the simulator's actuators, retargeting, the task
// session), rather than silently getting a default. NoHand is the specialisation of an arm alone;
// check_hand_traits checks the finger map at compile time.

#include <array>
#include <string_view>

#include "hudor/kinematics/robot_model.hpp"

namespace hudor {

/// The human hand's fingertips, as the headset records them and the demonstration format orders them.
inline constexpr int k_human_fingertips = 4;
inline constexpr std::array<std::string_view, k_human_fingertips> k_human_fingertip_names{"index", "middle", "ring", "thumb"};

/// Two links (by name).
struct LinkPair {
  std::string_view a, b;
};

/// Joints whose name starts with joint_prefix get at most effort_limit (N m or N).
struct EffortCap {
  std::string_view joint_prefix;
  double effort_limit = 0.0;
};

/// A model's hand (see the file comment); specialise it for each model.
template <RobotModel Robot>
struct HandTraits;

/// The HandTraits of a robot without a hand (an arm alone): no palm, no tips that follow fingers.
template <int Tips = 0>
struct NoHand {
  static constexpr std::string_view palm_link{};
  static constexpr std::array<LinkPair, 0> excluded_link_pairs{};
  static constexpr std::array<EffortCap, 0> effort_caps{};
  static constexpr std::array<int, Tips> human_fingers = [] {
    std::array<int, Tips> out{};
    out.fill(-1);
    return out;
  }();
};

/// Whether every robot tip follows a human fingertip (an index in [0, k_human_fingertips)).
template <RobotModel Robot>
constexpr bool follows_human_fingers() {
  for (const int f : HandTraits<Robot>::human_fingers)
    if (f < 0 || f >= k_human_fingertips) return false;
  return true;
}

/// The compile-time check of what the learning loop needs from a model's HandTraits.
template <RobotModel Robot>
constexpr void check_hand_traits() {
  static_assert(follows_human_fingers<Robot>(),
                "HandTraits<Robot>::human_fingers: a model without four tips must say which human fingertip "
                "(0 index, 1 middle, 2 ring, 3 thumb) each of its tips follows (specialise hudor::HandTraits)");
}

}  // namespace hudor
