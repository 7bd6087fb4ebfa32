// The project's robots' hands (robots/hand_traits.hpp) and what is derived from them: the human's
// fingertips mapped onto each robot's tips, the tip-name check, and the collision options.

#include <catch2/catch.hpp>

#include "hudor/collision/self_collision.hpp"
#include "hudor/retarget/ik_demonstration.hpp"
#include "hudor/robots/hand_traits.hpp"

using hudor::robots::JacoAllegro;
using hudor::robots::KinovaJ2n6s300Gripper;
namespace rt = hudor::retarget;
namespace hc = hudor::collision;

namespace {

// The human's four fingertips, stacked: fingertip f at (f, 10 f, 100 f) + 1.
Eigen::Matrix<double, 12, 1> human_tips() {
  Eigen::Matrix<double, 12, 1> h;
  for (int f = 0; f < 4; ++f) h.segment<3>(3 * f) = Eigen::Vector3d(f, 10.0 * f, 100.0 * f) + Eigen::Vector3d::Ones();
  return h;
}

// The JACO + Allegro with its index and middle fingers swapped in the finger map: its tip
// "index_tip" would follow the human's middle finger.
struct SwappedAllegro : JacoAllegro {};

}  // namespace

template <>
struct hudor::HandTraits<SwappedAllegro> : hudor::HandTraits<JacoAllegro> {
  static constexpr std::array<int, 4> human_fingers{1, 0, 2, 3};
};

static_assert(hudor::follows_human_fingers<JacoAllegro>() && hudor::follows_human_fingers<KinovaJ2n6s300Gripper>());
static_assert(!hudor::follows_human_fingers<hudor::robots::KinovaJ2n6s300>());  // the arm alone: no fingers

TEST_CASE("the JACO + Allegro's tips are the human's four fingertips in order") {
  const auto tips = rt::robot_tips_from_human<JacoAllegro>(human_tips());
  CHECK(tips == human_tips().reshaped(3, 4));
  CHECK_NOTHROW(rt::check_fingertip_order<JacoAllegro>());  // index_tip .. thumb_tip follow index .. thumb
}

TEST_CASE("a tip named after one finger that follows another is refused, naming the tip and the finger") {
  CHECK_THROWS_WITH(rt::check_fingertip_order<SwappedAllegro>(),
                    Catch::Contains("tip 0 is 'index_tip'") && Catch::Contains("follows the human's middle fingertip"));
}

TEST_CASE("the gripper's finger 1 follows the thumb, fingers 2 and 3 the index and the middle finger") {
  const Eigen::Matrix<double, 12, 1> h = human_tips();
  const auto tips = rt::robot_tips_from_human<KinovaJ2n6s300Gripper>(h);
  CHECK(tips.col(0) == h.segment<3>(9));
  CHECK(tips.col(1) == h.segment<3>(0));
  CHECK(tips.col(2) == h.segment<3>(3));
  CHECK_NOTHROW(rt::check_fingertip_order<KinovaJ2n6s300Gripper>());  // its tips are named by number
}

TEST_CASE("the collision options take each model's palm and excluded pairs from its hand") {
  const hc::SelfCollisionOptions allegro = hc::SelfCollisionOptions::for_robot<JacoAllegro>();
  CHECK(allegro.palm_link == "allegro_palm");
  REQUIRE(allegro.excluded_link_pairs.size() == 1);
  CHECK(allegro.excluded_link_pairs.front() == std::pair<std::string, std::string>("allegro_palm", "allegro_link_13"));
  const hc::SelfCollisionOptions gripper = hc::SelfCollisionOptions::for_robot<KinovaJ2n6s300Gripper>();
  CHECK(gripper.palm_link == "j2n6s300_link_6");
  CHECK(gripper.excluded_link_pairs.empty());
  const hc::SelfCollisionOptions arm = hc::SelfCollisionOptions::for_robot<hudor::robots::KinovaJ2n6s300>();
  CHECK(arm.palm_link.empty());
  // Each palm is a link of its model (the model's constructor would throw otherwise).
  CHECK_NOTHROW(hc::SelfCollisionModel<JacoAllegro>());
  CHECK_NOTHROW(hc::SelfCollisionModel<KinovaJ2n6s300Gripper>());
}
