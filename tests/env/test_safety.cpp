#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <type_traits>
#include <vector>

#include "fake_robot.hpp"
#include "hudor/env/replay.hpp"
#include "hudor/env/safety.hpp"

using hudor::Configuration;
using hudor::env::LimitPolicy;
using hudor::env::SafetyCheck;
using hudor::env::SafetyLayer;
using hudor::env::SafetyLimits;
using hudor::test::IdealArmEnvironment;
using hudor::test::TwoLinkArm;
using Q = Configuration<TwoLinkArm>;
using Report = hudor::env::SafetyReport<TwoLinkArm>;

static_assert(hudor::env::Environment<IdealArmEnvironment>);
static_assert(hudor::env::Environment<SafetyLayer<IdealArmEnvironment>>);
static_assert(hudor::env::Environment<hudor::env::ReplayEnvironment<TwoLinkArm>>);
static_assert(hudor::env::Environment<hudor::env::SessionRecorder<IdealArmEnvironment>>);

namespace {

constexpr double dt = IdealArmEnvironment::period_s;

struct Fixture {
  IdealArmEnvironment env;
  SafetyLimits<TwoLinkArm> limits = SafetyLimits<TwoLinkArm>::from_model(dt);
  Fixture() { env.reset({Q(0.5, 0.2), {}}); }
};

}  // namespace

TEST_CASE("limits from the model are the model's position and velocity limits", "[env][safety]") {
  const auto limits = SafetyLimits<TwoLinkArm>::from_model(dt, 0.5);
  CHECK(limits.lower[0] == -2.0);
  CHECK(limits.upper[0] == 2.0);
  CHECK(std::isinf(limits.lower[1]));
  CHECK(std::isinf(limits.upper[1]));
  CHECK(limits.max_velocity[0] == Approx(0.5));
  CHECK(limits.max_velocity[1] == Approx(1.0));
  CHECK(limits.control_period_s == dt);
}

TEST_CASE("a command within every limit is forwarded unchanged", "[env][safety]") {
  Fixture f;
  SafetyLayer safe(f.env, f.limits);
  const Q target(0.5 + 0.9 * dt, 0.2 - 1.9 * dt);
  const Report& report = safe.send_joint_targets(target);
  CHECK(report.outcome == Report::Outcome::forwarded);
  CHECK(report.num_violations == 0);
  CHECK(f.env.last_target == target);
  CHECK(safe.num_forwarded() == 1);
}

TEST_CASE("a NaN command is refused and the robot is held", "[env][safety]") {
  Fixture f;
  SafetyLayer safe(f.env, f.limits);
  const Q good(0.5 + 0.5 * dt, 0.2);
  safe.send_joint_targets(good);
  const Report& report = safe.send_joint_targets(Q(0.5, std::numeric_limits<double>::quiet_NaN()));
  CHECK(report.refused());
  CHECK(report.has(SafetyCheck::non_finite));
  CHECK(report.violations[0].index == 1);
  CHECK(f.env.last_target == good);  // held at the last forwarded target
  CHECK(f.env.observe().q == good);
  CHECK(safe.num_refused() == 1);
}

TEST_CASE("an infinite command is refused even under the clamp policy", "[env][safety]") {
  Fixture f;
  f.limits.policy = LimitPolicy::clamp;
  SafetyLayer safe(f.env, f.limits);
  const Report& report = safe.send_joint_targets(Q(std::numeric_limits<double>::infinity(), 0.2));
  CHECK(report.refused());
  CHECK(report.has(SafetyCheck::non_finite));
  CHECK(f.env.last_target == Q(0.5, 0.2));
}

TEST_CASE("a command beyond a position limit is refused", "[env][safety]") {
  IdealArmEnvironment env;
  env.reset({Q(1.995, 0.0), {}});
  SafetyLayer safe(env, SafetyLimits<TwoLinkArm>::from_model(dt));
  const Report& report = safe.send_joint_targets(Q(2.001, 0.0));  // a step well within the velocity limit
  CHECK(report.refused());
  REQUIRE(report.num_violations == 1);
  CHECK(report.violations[0].check == SafetyCheck::position_limit);
  CHECK(report.violations[0].index == 0);
  CHECK(report.violations[0].value == 2.001);
  CHECK(report.violations[0].limit == 2.0);
  CHECK(env.last_target == Q(1.995, 0.0));
}

TEST_CASE("a step faster than the velocity limit is refused and one just below it is not", "[env][safety]") {
  Fixture f;
  SafetyLayer safe(f.env, f.limits);
  const double max_step0 = TwoLinkArm::velocity_limits[0] * dt;
  const Report& fast = safe.send_joint_targets(Q(0.5 + 1.01 * max_step0, 0.2));
  CHECK(fast.refused());
  REQUIRE(fast.num_violations == 1);
  CHECK(fast.violations[0].check == SafetyCheck::velocity_limit);
  CHECK(fast.violations[0].limit == Approx(max_step0));
  CHECK(f.env.last_target == Q(0.5, 0.2));
  const Report& ok = safe.send_joint_targets(Q(0.5 + 0.99 * max_step0, 0.2));
  CHECK(ok.outcome == Report::Outcome::forwarded);
}

TEST_CASE("the velocity limit of a continuous joint is checked too", "[env][safety]") {
  Fixture f;
  SafetyLayer safe(f.env, f.limits);
  CHECK(safe.send_joint_targets(Q(0.5, 0.2 + 2.0 * M_PI)).refused());  // one turn is not "no motion"
}

TEST_CASE("clamping happens only under the clamp policy and is reported", "[env][safety]") {
  Fixture f;
  f.limits.policy = LimitPolicy::clamp;
  SafetyLayer safe(f.env, f.limits);
  const double max_step0 = TwoLinkArm::velocity_limits[0] * dt;
  const Report& report = safe.send_joint_targets(Q(0.5 + 5.0 * max_step0, 0.2));
  CHECK(report.outcome == Report::Outcome::clamped);
  CHECK(report.has(SafetyCheck::velocity_limit));
  CHECK(report.sent_target[0] == Approx(0.5 + max_step0));
  CHECK(f.env.last_target == report.sent_target);
  CHECK(safe.num_clamped() == 1);
}

TEST_CASE("a position clamp is reported with the bound it clamped to", "[env][safety]") {
  IdealArmEnvironment env;
  env.reset({Q(-1.999, 0.0), {}});
  auto limits = SafetyLimits<TwoLinkArm>::from_model(dt);
  limits.policy = LimitPolicy::clamp;
  SafetyLayer safe(env, limits);
  const Report& report = safe.send_joint_targets(Q(-2.005, 0.0));
  CHECK(report.outcome == Report::Outcome::clamped);
  REQUIRE(report.num_violations == 1);
  CHECK(report.violations[0].check == SafetyCheck::position_limit);
  CHECK(report.violations[0].limit == -2.0);
  CHECK(env.last_target[0] == -2.0);
}

TEST_CASE("a fingertip target outside the workspace box is refused", "[env][safety]") {
  IdealArmEnvironment env;
  env.reset({Q(0.0, 0.0), {}});  // tip at (0.8, 0, 0)
  auto limits = SafetyLimits<TwoLinkArm>::from_model(dt);
  limits.workspace_min_m = Eigen::Vector3d(-1.0, -0.002, -0.1);
  limits.workspace_max_m = Eigen::Vector3d(1.0, 1.0, 0.1);
  limits.policy = LimitPolicy::clamp;  // the workspace is never clamped
  SafetyLayer safe(env, limits);
  const Q inside(0.002, 0.0);
  CHECK(safe.send_joint_targets(inside).outcome == Report::Outcome::forwarded);
  const Q outside(-0.005, 0.0);  // tip y = -0.8 sin(0.005) = -0.004 m
  const Report& report = safe.send_joint_targets(outside);
  CHECK(report.refused());
  REQUIRE(report.num_violations == 1);
  CHECK(report.violations[0].check == SafetyCheck::workspace);
  CHECK(report.violations[0].axis == 1);
  CHECK(report.violations[0].value == Approx(TwoLinkArm::tip_positions(outside)(1)));
  CHECK(env.last_target == inside);
}

TEST_CASE("a stale observation stops commands and holds the robot", "[env][safety]") {
  Fixture f;
  f.limits.max_observation_age_s = 2.5 * dt;
  SafetyLayer safe(f.env, f.limits);
  f.env.freeze_observations = true;  // the joint-state feed stops at t = 0
  const Q target(0.5 + 0.5 * dt, 0.2);
  CHECK(safe.send_joint_targets(target).outcome == Report::Outcome::forwarded);  // age 0
  CHECK(safe.send_joint_targets(target).outcome == Report::Outcome::forwarded);  // age dt
  CHECK(safe.send_joint_targets(target).outcome == Report::Outcome::forwarded);  // age 2 dt
  const Report& stale = safe.send_joint_targets(Q(0.5 + dt, 0.2));              // age 3 dt
  CHECK(stale.refused());
  REQUIRE(stale.num_violations == 1);
  CHECK(stale.violations[0].check == SafetyCheck::stale_observation);
  CHECK(stale.violations[0].value == Approx(3 * dt));
  CHECK(f.env.last_target == target);
}

namespace {
// An environment that can say which of its feeds went quiet (as the ROS bridge does).
struct NamedFeedEnvironment : IdealArmEnvironment {
  [[nodiscard]] std::string_view stale_feed(double) const { return freeze_observations ? "/arm/joint_states" : ""; }
};
}  // namespace

TEST_CASE("a stale observation's report names the feed that went quiet when the environment knows it", "[env][safety]") {
  Fixture f;
  f.limits.max_observation_age_s = 0.5 * dt;
  NamedFeedEnvironment named;
  named.reset({Q(0.5, 0.2), {}});
  SafetyLayer safe(named, f.limits);
  named.freeze_observations = true;
  static_cast<void>(safe.send_joint_targets(Q(0.5, 0.2)));
  const Report& stale = safe.send_joint_targets(Q(0.5, 0.2));
  REQUIRE(stale.refused());
  CHECK(stale.stale_feed == "/arm/joint_states");
  CHECK_THAT(stale.describe(), Catch::Contains("stale_observation (/arm/joint_states went quiet)"));
  // Without such a member the report has no feed to name.
  SafetyLayer plain(f.env, f.limits);
  f.env.freeze_observations = true;
  static_cast<void>(plain.send_joint_targets(Q(0.5, 0.2)));
  CHECK(plain.send_joint_targets(Q(0.5, 0.2)).stale_feed.empty());
}

TEST_CASE("invalid safety limits are rejected with the field named", "[env][safety]") {
  IdealArmEnvironment env;
  auto limits = SafetyLimits<TwoLinkArm>::from_model(0.0);
  CHECK_THROWS_WITH(SafetyLayer(env, limits), Catch::Contains("control_period_s"));
  limits = SafetyLimits<TwoLinkArm>::from_model(dt);
  limits.max_velocity[1] = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(SafetyLayer(env, limits), Catch::Contains("max_velocity of joint elbow"));
  limits = SafetyLimits<TwoLinkArm>::from_model(dt);
  limits.workspace_min_m.z() = 1.0;
  limits.workspace_max_m.z() = 0.0;
  CHECK_THROWS_AS(SafetyLayer(env, limits), hudor::env::SafetyError);
}

TEST_CASE("a reset to a configuration outside the limits is refused", "[env][safety]") {
  IdealArmEnvironment env;
  SafetyLayer safe(env, SafetyLimits<TwoLinkArm>::from_model(dt));
  CHECK_THROWS_WITH(safe.reset({Q(2.5, 0.0), {}}), Catch::Contains("shoulder"));
  CHECK_THROWS_AS(safe.reset({Q(0.0, std::numeric_limits<double>::quiet_NaN()), {}}), hudor::env::SafetyError);
  CHECK(safe.reset({Q(1.0, 0.0), {}}).q == Q(1.0, 0.0));
  CHECK(safe.hold_target() == Q(1.0, 0.0));
}

TEST_CASE("the report describes every violation by joint name", "[env][safety]") {
  Fixture f;
  SafetyLayer safe(f.env, f.limits);
  const std::string text = safe.send_joint_targets(Q(3.0, 0.2)).describe();
  CHECK_THAT(text, Catch::StartsWith("refused"));
  CHECK_THAT(text, Catch::Contains("position_limit joint shoulder value 3 limit 2"));
  CHECK_THAT(text, Catch::Contains("velocity_limit joint shoulder"));
}

namespace {

// The ideal arm, with every command it receives kept: what a real driver would be asked to do.
class RecordingArm : public IdealArmEnvironment {
 public:
  void send_joint_targets(const Configuration<Robot>& q_target) {
    received.push_back(q_target);
    IdealArmEnvironment::send_joint_targets(q_target);
  }
  std::vector<Q> received;
};
static_assert(hudor::env::Environment<RecordingArm>);

// Whether a wrapper hands out its environment for commands or resets.
template <class Layer>
concept CommandsThroughInner = requires(Layer& layer, const Q& q, const hudor::env::ResetState<TwoLinkArm>& s) {
  layer.inner().send_joint_targets(q);
  layer.inner().reset(s);
};

}  // namespace

TEST_CASE("the raw environment is reachable only read-only through the safety layer", "[env][safety]") {
  // Issue 14: inner() handed out the writable environment, a way around every check.
  static_assert(std::is_same_v<decltype(std::declval<SafetyLayer<IdealArmEnvironment>&>().inner()), const IdealArmEnvironment&>);
  static_assert(!CommandsThroughInner<SafetyLayer<IdealArmEnvironment>>);
  static_assert(CommandsThroughInner<hudor::env::SessionRecorder<IdealArmEnvironment>> == false);  // no inner() at all
  SUCCEED("checked at compile time");
}

TEST_CASE("a simulator or a recording resets instantly, any other environment is moved home by the layer", "[env][safety]") {
  static_assert(hudor::env::ResetsInstantly<hudor::env::ReplayEnvironment<TwoLinkArm>>);
  static_assert(!hudor::env::ResetsInstantly<IdealArmEnvironment>);
  static_assert(!hudor::env::ResetsInstantly<hudor::env::SessionRecorder<IdealArmEnvironment>>);
  SUCCEED("checked at compile time");
}

TEST_CASE("reset moves a robot home within its velocity limits, every step through the checks", "[env][safety]") {
  RecordingArm arm;
  arm.reset({Q(-1.5, 1.0), {}});
  const auto limits = SafetyLimits<TwoLinkArm>::from_model(dt);
  SafetyLayer safe(arm, limits);
  // Issue 14: the layer checked q_home, then left the motion to it to the driver.
  const auto obs = safe.reset({Q(1.5, -2.0), {}});
  CHECK(obs.q == Q(1.5, -2.0));
  const Q max_step = hudor::env::k_reset_velocity_fraction * limits.max_velocity * dt;
  const long expected = static_cast<long>(std::ceil(std::max(3.0 / max_step[0], 3.0 / max_step[1])));
  REQUIRE(static_cast<long>(arm.received.size()) == expected);
  CHECK(safe.num_forwarded() == expected);
  Q previous(-1.5, 1.0);
  for (const Q& q : arm.received) {
    CHECK((q - previous).cwiseAbs().cwiseQuotient(limits.max_velocity * dt).maxCoeff() <= hudor::env::k_reset_velocity_fraction + 1e-9);
    previous = q;
  }
  CHECK(arm.received.back() == Q(1.5, -2.0));
}

TEST_CASE("a reset whose motion home leaves the workspace is refused at that step, the robot held short of it", "[env][safety]") {
  RecordingArm arm;
  arm.reset({Q(-1.0, 0.0), {}});  // tip at (0.43, -0.67)
  auto limits = SafetyLimits<TwoLinkArm>::from_model(dt);
  limits.workspace_max_m.x() = 0.6;  // home (1.0, 0.0) is inside, the straight line through (0.8, 0) is not
  SafetyLayer safe(arm, limits);
  CHECK_THROWS_WITH(safe.reset({Q(1.0, 0.0), {}}), Catch::Contains("step") && Catch::Contains("workspace"));
  CHECK(safe.num_refused() == 1);
  CHECK(safe.hold_target()[0] < 0.0);  // held where the line left the box
}

TEST_CASE("a reset to a home outside the workspace box, or with a stale joint-state feed, is refused before the robot moves", "[env][safety]") {
  RecordingArm arm;
  arm.reset({Q(0.2, 0.0), {}});
  auto limits = SafetyLimits<TwoLinkArm>::from_model(dt);
  limits.workspace_max_m.y() = 0.5;
  limits.max_observation_age_s = 0.05;
  SafetyLayer safe(arm, limits);
  CHECK_THROWS_WITH(safe.reset({Q(1.5, 0.0), {}}), Catch::Contains("q_home") && Catch::Contains("workspace"));  // tip y = 0.8
  CHECK(arm.received.empty());
  for (int k = 0; k < 10; ++k) static_cast<void>(safe.send_joint_targets(Q(0.2, 0.0)));
  arm.freeze_observations = true;  // observations stamped 0 from now on, 0.1 s old
  arm.received.clear();
  CHECK_THROWS_WITH(safe.reset({Q(0.3, 0.0), {}}), Catch::Contains("stale_observation"));
  CHECK(arm.received.front() == Q(0.2, 0.0));  // the hold target, never the motion
}
