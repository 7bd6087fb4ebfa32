// The ROS bridge against a real ROS master on loopback and fake drivers in another process
// (fake_robot_node.cpp): name mapping, units, the watchdog on a silenced topic, refused commands
// never reaching the drivers, reset, the camera.

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "hudor/env/safety.hpp"
#include "hudor/robots/jaco_allegro.hpp"
#include "hudor/robots/hand_traits.hpp"
#include "hudor/ros/ros_environment.hpp"
#include "ros_test_support.hpp"

namespace {

using namespace hudor::test::bridge;

// Sends q for n periods through the safety layer; returns the last report.
env::SafetyReport<Robot> hold(env::SafetyLayer<hr::RosEnvironment<Robot>>& robot, const Configuration& q, int n) {
  env::SafetyReport<Robot> report;
  for (int k = 0; k < n; ++k) report = robot.send_joint_targets(q);
  return report;
}

}  // namespace

TEST_CASE("ros: joint states are mapped to the model's joints by name, not by position", "[ros]") {
  Rig rig;
  hr::RosEnvironment<Robot> bridge(options());
  const Configuration q = bridge.observe().q;
  // The fake hand publishes its thumb first; the arm adds three finger joints the model lacks.
  for (int k = 0; k < 6; ++k) CHECK(q[k] == Approx(arm_start()[static_cast<std::size_t>(k)]).margin(1e-9));
  for (int k = 0; k < 16; ++k) {
    INFO("allegro_joint_" << k);
    CHECK(q[6 + k] == Approx(hand_start()[static_cast<std::size_t>(k)]).margin(1e-9));
  }
}

TEST_CASE("ros: a joint name map refuses an unknown or repeated name and reports a message's missing joint", "[ros]") {
  CHECK_THROWS_WITH((hr::JointNameMap<Robot>({{"a"}, {"no_such_joint"}}, "feed")), Catch::Contains("no_such_joint"));
  CHECK_THROWS_WITH((hr::JointNameMap<Robot>({{"a", "a"}, {"allegro_joint_0", "allegro_joint_1"}}, "feed")), Catch::Contains("twice"));
  CHECK_THROWS_WITH((hr::JointNameMap<Robot>({{"a", "b"}, {"allegro_joint_0"}}, "feed")), Catch::Contains("2 driver joint names"));
  hr::JointNameMap<Robot> map(hr::allegro_v4_joints(), "hand");
  CHECK(map.locate(std::vector<std::string>{"joint_0.0", "joint_1.0"}) == "joint_2.0");
  const std::vector<std::string> names = hr::allegro_v4_joints().driver;
  const std::vector<std::string> reversed(names.rbegin(), names.rend());
  CHECK(map.locate(reversed).empty());
  CHECK(map.message_index(0) == 15);
  CHECK(map.model_index(0) == 6);
  // The arm and hand feeds together drive every joint of the model once; the arm alone does not.
  hr::JointNameMap<Robot> arm(hr::kinova_j2n6s300_joints(), "arm");
  CHECK_NOTHROW(hr::check_joint_cover<Robot>({&arm, &map}, {"arm", "hand"}));
  CHECK_THROWS_WITH(hr::check_joint_cover<Robot>({&arm}, {"arm"}), Catch::Contains("allegro_joint_0"));
}

TEST_CASE("ros: the arm is streamed in degrees per second at 100 Hz and reaches a target given in rad", "[ros]") {
  Rig rig;
  hr::RosEnvironment<Robot> bridge(options());
  env::SafetyLayer robot(bridge, limits());
  Configuration target = robot.observe().q;
  const double step_rad = 0.02;
  target[1] += step_rad;  // j2n6s300_joint_2
  rig.spy.clear();
  const double t0 = hudor::test::CommandSpy::now();
  REQUIRE(robot.send_joint_targets(target).forwarded());
  const double t1 = hudor::test::CommandSpy::now();
  hold(robot, target, 4);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const auto velocities = rig.spy.velocities();
  // During the first period the stream asks for about step / period, in deg/s (0.02 rad in 0.1 s: 11.5 deg/s).
  double peak = 0;
  int in_first_period = 0;
  for (const auto& v : velocities) {
    if (v.received_s < t0 || v.received_s > t1) continue;
    ++in_first_period;
    peak = std::max(peak, static_cast<double>(std::abs(v.deg_s[1])));
    CHECK(v.deg_s[0] == Approx(0).margin(1e-3));
    CHECK(v.deg_s[6] == 0.0f);
  }
  // A stream in rad/s would be 57 times slower; late ticks on a loaded machine ask a little more
  // than step / period, never more than the limit the bridge streams at.
  const double expected_deg_s = step_rad / k_period_s * 180.0 / M_PI;
  const double limit_deg_s = Robot::velocity_limits[1] * options().velocity_scale * 180.0 / M_PI;
  CHECK(peak >= 0.75 * expected_deg_s);
  CHECK(peak <= std::min(2.0 * expected_deg_s, limit_deg_s) + 1e-3);
  CHECK(in_first_period >= 3);   // about 10 ticks of 10 ms
  CHECK(in_first_period <= 14);
  CHECK(robot.observe().q[1] == Approx(target[1]).margin(2e-3));
}

TEST_CASE("ros: the hand is commanded in the driver's joint names and order, in rad, and follows", "[ros]") {
  Rig rig;
  hr::RosEnvironment<Robot> bridge(options());
  env::SafetyLayer robot(bridge, limits());
  Configuration target = robot.observe().q;
  target[6 + 13] += 0.05;  // allegro_joint_13, a thumb joint
  rig.spy.clear();
  REQUIRE(hold(robot, target, 3).forwarded());
  const auto commands = rig.spy.hand_commands();
  REQUIRE(commands.size() >= 3);
  const hr::JointStateMessage& last = commands.back();
  REQUIRE(last.name.size() == 16);
  for (int k = 0; k < 16; ++k) CHECK(hr::to_std_string(last.name[static_cast<std::size_t>(k)]) == hr::allegro_v4_joints().driver[static_cast<std::size_t>(k)]);
  for (int k = 0; k < 16; ++k) CHECK(last.position[static_cast<std::size_t>(k)] == Approx(target[6 + k]).margin(1e-12));
  CHECK(robot.observe().q[6 + 13] == Approx(target[6 + 13]).margin(2e-3));
}

TEST_CASE("ros: a silenced joint-state topic holds the robot, and the watchdog names the topic", "[ros]") {
  Rig rig;
  hr::RosEnvironment<Robot> bridge(options());
  env::SafetyLayer robot(bridge, limits());
  const Configuration start = robot.observe().q;
  Configuration target = start;
  target[0] += 0.02;
  target[6] += 0.05;
  rig.spy.control("quiet arm");
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  rig.spy.clear();
  const auto report = robot.send_joint_targets(target);
  CHECK(report.refused());
  CHECK(report.has(env::SafetyCheck::stale_observation));
  CHECK_THAT(report.describe(), Catch::Contains("/j2n6s300_driver/out/joint_state went quiet"));
  CHECK(bridge.arm_stopped_by_timeout());
  // The hand was sent its hold target, never the refused one; the arm stream sends zero velocity.
  const auto commands = rig.spy.hand_commands();
  REQUIRE_FALSE(commands.empty());
  for (const auto& c : commands) CHECK(c.position[0] == Approx(start[6]).margin(1e-12));
  for (const auto& v : rig.spy.velocities())
    for (float x : v.deg_s) CHECK(x == 0.0f);
  // The hand going quiet is named as well once the arm is back.
  rig.spy.control("resume");
  rig.spy.control("quiet hand");
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  CHECK_THAT(robot.send_joint_targets(target).describe(), Catch::Contains("/allegroHand_0/joint_states went quiet"));
}

TEST_CASE("ros: a refused command never reaches the drivers", "[ros]") {
  Rig rig;
  hr::RosEnvironment<Robot> bridge(options());
  env::SafetyLayer robot(bridge, limits());
  const Configuration start = robot.observe().q;
  REQUIRE(hold(robot, start, 2).forwarded());
  rig.spy.clear();
  Configuration beyond_limit = start;
  beyond_limit[6 + 1] = Robot::upper_limits[7] + 0.3;  // allegro_joint_1 past its upper limit
  Configuration too_fast = start;
  too_fast[2] += 0.5;  // j2n6s300_joint_3: 0.5 rad in 0.1 s, the limit allows 0.031
  for (const Configuration& q : {beyond_limit, too_fast}) {
    const auto report = robot.send_joint_targets(q);
    INFO(report.describe());
    CHECK(report.refused());
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const auto commands = rig.spy.hand_commands();
  REQUIRE(commands.size() == 2);
  for (const auto& c : commands) CHECK(c.position[1] == Approx(start[7]).margin(1e-12));
  for (const auto& v : rig.spy.velocities()) CHECK(std::abs(v.deg_s[2]) < 0.5f);
  CHECK(robot.observe().q[2] == Approx(start[2]).margin(1e-3));
  CHECK(robot.num_refused() == 2);
}

TEST_CASE("ros: reset drives the robot home, asks for the objects and waits for a fresh frame", "[ros]") {
  Rig rig;
  auto o = options();
  int asked = 0;
  double asked_at = 0;
  std::vector<env::ObjectPose> placed;
  o.place_objects = [&](const std::vector<env::ObjectPose>& objects) {
    ++asked;
    placed = objects;
    asked_at = hudor::test::CommandSpy::now();
  };
  hr::RosEnvironment<Robot> bridge(o);
  env::SafetyLayer robot(bridge, limits());
  Configuration q_home = robot.observe().q;
  q_home[1] += 0.15;   // j2n6s300_joint_2
  q_home[4] -= 0.2;    // j2n6s300_joint_5
  q_home[6 + 2] += 0.3;
  env::ObjectPose card{"card", Eigen::Isometry3d(Eigen::Translation3d(0.1, 0.2, 0.0))};
  const auto obs = robot.reset({q_home, {card}});
  CHECK((obs.q - q_home).cwiseAbs().maxCoeff() <= o.reset_tolerance_rad);
  CHECK(asked == 1);
  REQUIRE(placed.size() == 1);
  CHECK(placed[0].name == "card");
  const double frame_age_s = robot.time_s() - robot.camera_frame().stamp_s;
  const double since_asked_s = hudor::test::CommandSpy::now() - asked_at;
  CHECK(frame_age_s <= since_asked_s);  // the frame was taken after the objects were placed
  // A home outside the limits never starts a motion.
  Configuration bad = q_home;
  bad[1] = Robot::lower_limits[1] - 0.1;
  CHECK_THROWS_AS(robot.reset({bad, {}}), env::SafetyError);
}

TEST_CASE("ros: a driver that is not running is named when the bridge starts", "[ros]") {
  hudor::test::RosMaster master;
  auto o = options();
  o.connect_timeout_s = 1.0;
  CHECK_THROWS_WITH(hr::RosEnvironment<Robot>(o), Catch::Contains("/j2n6s300_driver/out/joint_state") && Catch::Contains("no usable joint state"));
}

TEST_CASE("ros: bad bridge options are refused naming the field", "[ros]") {
  auto o = options();
  o.velocity_scale = 1.5;
  CHECK_THROWS_WITH(hr::RosEnvironment<Robot>(o), Catch::Contains("velocity_scale"));
  o = options();
  o.hand.joints.model.back() = "allegro_joint_0";
  CHECK_THROWS_WITH(hr::RosEnvironment<Robot>(o), Catch::Contains("listed twice"));
}

TEST_CASE("ros: the velocity law reaches the target at the period's end within the joint limits", "[ros]") {
  Eigen::Vector2d v;
  hr::velocity_toward(Eigen::Vector2d(1.0, -1.0), Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(100.0, 2.0), 0.5, 0.1, v);
  CHECK(v[0] == Approx(2.0));   // 1 rad in the 0.5 s left
  CHECK(v[1] == Approx(-2.0));  // -2 rad/s wanted, the limit is 2
  hr::velocity_toward(Eigen::Vector2d(1.0, 0.0), Eigen::Vector2d(0.9, 0.0), Eigen::Vector2d(100.0, 2.0), -0.3, 0.1, v);
  CHECK(v[0] == Approx(1.0));  // past the deadline: the hold time constant
  CHECK(hr::k_degrees_per_radian * M_PI == Approx(180.0));
}
