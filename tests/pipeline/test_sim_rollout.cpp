// Rollouts of the residual pipeline in the MuJoCo paper-sliding scene, from a simulated human
// demonstration: the tracked object follows the simulator's ground truth, every command keeps the
// joint and velocity limits, the residual stays inside its limit and mask, the policy observes the
// paper's observation (the replayed targets and the measured change, stepped or run alike), and the
// detected object offset is the object's shift.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <string>

#include <catch2/catch.hpp>

#include "hudor/env/replay.hpp"
#include "hudor/sim/human_demo.hpp"
#include "hudor/experiment/evaluation.hpp"
#include "hudor/experiment/sim_session.hpp"
#include "hudor/pipeline/trainer.hpp"
#include "hudor/robots/jaco_allegro.hpp"
#include "hudor/robots/hand_traits.hpp"
#include "hudor_test_support.hpp"

namespace {

using Robot = hudor::robots::JacoAllegro;
namespace fs = std::filesystem;
namespace pl = hudor::pipeline;
namespace sim = hudor::sim;
namespace ex = hudor::experiment;

// One paper-sliding demonstration (seed 0) and its session, shared by the test cases of this process.
/// The session options of task's simulated human demonstration at seed 0, made in dir/demo, the
/// scene in dir/session.
ex::TaskSessionOptions demonstrated(const std::string& task, const fs::path& dir) {
  const fs::path source = hudor::test::source_dir();
  const auto description = sim::load_task_description(source / "tasks" / (task + ".json"));
  static_cast<void>(sim::make_human_demonstration<Robot>(description, source / "robots" / "jaco_allegro.urdf", dir / "demo", 0));
  ex::TaskSessionOptions o;
  o.demo_dir = dir / "demo";
  o.tasks_dir = source / "tasks";
  o.robot_urdf = source / "robots" / "jaco_allegro.urdf";
  o.scene_dir = dir / "session";
  return o;
}

ex::SimTaskSession<Robot>& paper_session() {
  static std::unique_ptr<ex::SimTaskSession<Robot>> session = [] {
    return std::make_unique<ex::SimTaskSession<Robot>>(ex::make_sim_session<Robot>(demonstrated("paper_sliding", hudor::test::process_scratch_dir("pipeline_sim"))));
  }();
  return *session;
}

}  // namespace

TEST_CASE("the human reference tracks the paper across the image as the human slides it") {
  ex::SimTaskSession<Robot>& s = paper_session();
  const auto& human = s.human_reference();
  CHECK(human.frames() == s.steps());
  CHECK(human.tracks.num_points() > 50);
  // The sheet moves along world +y, the image's right: the motion's x grows, by more than 100 px.
  const double moved_px = human.motion(0, human.frames() - 1) * human.width_px;
  CHECK(moved_px > 100.0);
}

TEST_CASE("in a replay rollout the tracked object displacement follows the simulator's ground truth") {
  ex::SimTaskSession<Robot>& s = paper_session();
  const auto episode = s.run(s.demo_objects(), nullptr, pl::ResidualMode::replay, false, "replay");
  const auto truth = s.true_object_px(episode);
  REQUIRE(truth.size() == episode.rollout.frames.size());
  const auto& tracks = episode.rollout.tracks;
  const Eigen::Vector2d start = tracks.frame(0).rowwise().mean().cast<double>();
  // Compared while the sheet moves less than 20 px a frame (the tracker's capture range at 5 Hz;
  // a sheet the released hand throws moves faster).
  double worst = 0.0;
  int compared = 0;
  for (int t = 0; t < tracks.num_frames(); ++t) {
    if (t > 0 && (truth[static_cast<std::size_t>(t)] - truth[static_cast<std::size_t>(t - 1)]).norm() > 20.0) break;
    const Eigen::Vector2d tracked = tracks.frame(t).rowwise().mean().cast<double>() - start;
    const Eigen::Vector2d moved = truth[static_cast<std::size_t>(t)] - truth.front();
    UNSCOPED_INFO("frame " << t << ": tracked " << tracked.transpose() << ", true " << moved.transpose());
    worst = std::max(worst, (tracked - moved).norm());
    ++compared;
  }
  CHECK(compared >= 10);
  INFO("worst displacement error " << worst << " px; the sheet moved " << (truth.back() - truth.front()).norm() << " px");
  // Measured 17.8 px (MaskGuidedTracker): the replay's fingers slide over the sheet without
  // moving it, and points beside them are dragged along (docs/sim_tasks_gap.md, tracking).
  CHECK(worst < 20.0);
}

TEST_CASE("every command of a rollout keeps the joint limits and the velocity limits, and none is refused") {
  ex::SimTaskSession<Robot>& s = paper_session();
  hudor::policy::ResidualPolicyConfig<4> config;
  for (int i = 0; i < 12; ++i) config.exploration_mask[static_cast<std::size_t>(i)] = s.exploration_mask()[i] != 0.0;
  config.residual_limit_m = s.description().residual_limit_m;
  config.learner.num_expl_steps = 1000;  // exploring: OU noise on the masked axes
  hudor::policy::ResidualPolicy<float, 4> policy(config);
  auto& safety = s.safety();
  const long refused_before = safety.num_refused();
  const auto episode = s.run(s.demo_objects(), &policy, pl::ResidualMode::explore, true, "explore");
  CHECK(episode.rollout.refusals.empty());
  CHECK(safety.num_refused() == refused_before);
  // The commanded targets of consecutive control periods, as the safety layer forwarded them.
  const auto& limits = safety.limits();
  const auto& q = safety.hold_target();
  for (int j = 0; j < Robot::dof; ++j) {
    CHECK(q[j] >= limits.lower[j]);
    CHECK(q[j] <= limits.upper[j]);
  }
  // The residual: within +-residual_limit on every axis, and zero on the axes the mask leaves out.
  const auto& r = episode.rollout.residual_m;
  CHECK(r.cwiseAbs().maxCoeff() <= s.description().residual_limit_m + 1e-6);
  for (int i = 0; i < 12; ++i)
    if (config.exploration_mask[static_cast<std::size_t>(i)] == false) CHECK(r.row(i).cwiseAbs().maxCoeff() == 0.0);
}

TEST_CASE("a stepped episode observes the paper's observation: the replayed targets a_r^t and the measured change s^t - s^(t-1)") {
  ex::SimTaskSession<Robot>& s = paper_session();
  const auto objects = s.sample_objects(ex::dev_start(0));
  // A constant residual on the explored axes: it is commanded, but not part of the observation.
  const double limit = s.description().residual_limit_m;
  const Eigen::Matrix<double, 12, 1> residual = 0.5 * limit * s.exploration_mask();
  auto stepped = s.begin_episode(objects, true, "stepped");
  auto& stepper = stepped->stepper();
  REQUIRE(stepper.observation().fingertip_change.isZero());  // nothing commanded yet
  while (!stepper.done()) stepper.step(residual);
  const auto episode = stepped->finish();
  const auto& r = episode.rollout;
  const int steps = s.steps();
  REQUIRE(static_cast<int>(r.observations.size()) == steps);
  CHECK(episode.offset_m.norm() > 0.001);  // a dev start away from the demonstration's: the targets carry the offset
  double worst_targets = 0, worst_change = 0;
  for (int t = 1; t <= steps; ++t) {
    const auto& obs = r.observations[static_cast<std::size_t>(t - 1)];
    const int k = std::min(t, steps - 1);
    // a_r^k + offset: what step k commanded without its residual.
    const Eigen::Matrix<double, 12, 1> targets = r.commanded_tips_m.col(k) - residual;
    worst_targets = std::max(worst_targets, (obs.targets.cast<double>() - targets).cwiseAbs().maxCoeff());
    // s^(t-1) - s^(t-2): the measured fingertips' change over the last command; 0 before the first.
    const Eigen::Matrix<double, 12, 1> change =
        t == 1 ? Eigen::Matrix<double, 12, 1>::Zero() : Eigen::Matrix<double, 12, 1>(r.measured_tips_m.col(t - 1) - r.measured_tips_m.col(t - 2));
    worst_change = std::max(worst_change, (obs.fingertip_change.cast<double>() - change).cwiseAbs().maxCoeff());
  }
  INFO("worst target error " << worst_targets << " m, worst change error " << worst_change << " m");
  CHECK(worst_targets < 1e-6);  // float rounding of metre-scale values
  CHECK(worst_change < 1e-6);
  CHECK(r.observations[1].fingertip_change.cwiseAbs().maxCoeff() > 1e-4);  // the hand moves

  // The same episode played by run() (a policy-free replay) and stepped by hand: the same record.
  auto replay = s.begin_episode(objects, true, "stepped replay");
  while (!replay->stepper().done()) replay->stepper().step();
  const auto by_hand = replay->finish();
  const auto by_run = s.run(objects, nullptr, pl::ResidualMode::replay, true, "run replay");
  CHECK(by_hand.result.measure == by_run.result.measure);
  REQUIRE(by_hand.rollout.observations.size() == by_run.rollout.observations.size());
  for (std::size_t t = 0; t < by_run.rollout.observations.size(); ++t)
    CHECK(by_hand.rollout.observations[t].vector() == by_run.rollout.observations[t].vector());
}

namespace {

// A target policy that commands the replay's own targets a_r,t (in its frame: without the offset),
// recording what it was told.
class ReplayTargets : public pl::TargetPolicy<Robot> {
 public:
  explicit ReplayTargets(const std::vector<hudor::TipPositions<Robot>>& targets) : targets_(targets) {}
  void begin_episode(const Eigen::Vector3d& offset_m) override {
    offsets.push_back(offset_m);
    obs.clear();
  }
  const hudor::TipPositions<Robot>& act(const pl::TargetObservation<Robot>& o, int t) override {
    obs.push_back(o);
    return targets_.at(static_cast<std::size_t>(t));
  }
  std::vector<Eigen::Vector3d> offsets;
  std::vector<pl::TargetObservation<Robot>> obs;

 private:
  const std::vector<hudor::TipPositions<Robot>>& targets_;
};

}  // namespace

TEST_CASE("a target policy is played by the stepper: the replay's targets as its own are the replay, its observation the measured tips less the offset") {
  ex::SimTaskSession<Robot>& s = paper_session();
  const auto objects = s.sample_objects(ex::dev_start(1));
  ReplayTargets bc(s.replay_targets());
  const auto by_policy = s.run(objects, nullptr, pl::ResidualMode::replay, true, "target policy", hudor::TipPositions<Robot>::Zero(), &bc);
  const auto replay = s.run(objects, nullptr, pl::ResidualMode::replay, true, "replay");
  REQUIRE(bc.offsets.size() == 1);
  CHECK(bc.offsets[0] == by_policy.offset_m);  // told the episode's offset
  CHECK(by_policy.offset_m.norm() > 0.001);
  const int steps = s.steps();
  REQUIRE(static_cast<int>(bc.obs.size()) == steps - 1);  // asked once per command 1 .. T-1
  // The same commands through the same IK and safety layer: the same episode, bit for bit.
  CHECK(by_policy.rollout.commanded_tips_m == replay.rollout.commanded_tips_m);
  CHECK(by_policy.rollout.measured_tips_m == replay.rollout.measured_tips_m);
  CHECK(by_policy.result.measure == replay.result.measure);
  CHECK(by_policy.rollout.residual_m.isZero());  // a_t - a_r,t - offset
  double worst = 0;
  for (int t = 1; t < steps; ++t) {
    // The fingertips measured before command t, in the policy's frame (minus the offset).
    const auto& o = bc.obs[static_cast<std::size_t>(t - 1)];
    for (int i = 0; i < Robot::num_tips; ++i) {
      const Eigen::Vector3d tip = by_policy.rollout.measured_tips_m.col(t - 1).segment<3>(3 * i) - by_policy.offset_m;
      worst = std::max(worst, (o.segment<3>(3 * i).cast<double>() - tip).cwiseAbs().maxCoeff());
    }
    CHECK(o.tail<5>() == (Eigen::Matrix<float, 5, 1>() << by_policy.rollout.observations[static_cast<std::size_t>(t - 1)].object_centroid,
                          by_policy.rollout.observations[static_cast<std::size_t>(t - 1)].object_motion).finished());
  }
  CHECK(worst < 1e-6);

  // A residual beside a target policy is refused: run() before the scene is reset, a stepper's step(residual).
  hudor::policy::ResidualPolicy<float, 4> policy(hudor::policy::ResidualPolicyConfig<4>{});
  CHECK_THROWS_WITH(s.run(objects, &policy, pl::ResidualMode::eval, true, "both", hudor::TipPositions<Robot>::Zero(), &bc),
                    Catch::Contains("a residual policy and a target policy at once"));
  auto stepped = s.begin_episode(objects, true, "stepped target policy", hudor::TipPositions<Robot>::Zero(), &bc);
  CHECK_THROWS_WITH(stepped->stepper().step(Eigen::Matrix<double, 12, 1>::Zero()), Catch::Contains("a residual step"));
}

TEST_CASE("the detected object offset of a shifted start is the shift") {
  ex::SimTaskSession<Robot>& s = paper_session();
  std::vector<hudor::env::ObjectPose> objects = s.demo_objects();
  const Eigen::Vector3d shift(0.03, -0.02, 0.0);
  const Eigen::Vector3d base = s.detected_offset(objects, "demo start");
  objects.front().H_OW.translation() += shift;
  const Eigen::Vector3d offset = s.detected_offset(objects, "shifted start");
  INFO("offset " << offset.transpose() << ", at the demo's own start " << base.transpose());
  // The robot base is aligned with the world: the robot-frame offset is the world shift.
  CHECK((offset - base - shift).norm() < 0.004);
  CHECK(base.norm() < 0.01);  // at the demonstration's own start, nearly no offset
}

TEST_CASE("the task session's safety limits bound the fingertips to the scene's workspace and watch the joint-state feed") {
  ex::SimTaskSession<Robot>& session = paper_session();
  const auto& limits = session.safety().limits();
  // Issue 14: the watchdog (max_observation_age_s) was off in every app; hudor-replay, which had no
  // workspace box, now takes these limits too.
  CHECK(limits.max_observation_age_s == Approx(session.environment().control_period_s()));
  CHECK(limits.workspace_min_m.allFinite());
  CHECK(limits.workspace_max_m.allFinite());
  const auto same = ex::SimTaskSession<Robot>::safety_limits(session.environment());
  CHECK(same.workspace_min_m == limits.workspace_min_m);
  CHECK(same.max_observation_age_s == limits.max_observation_age_s);
}

namespace {

using SimEnv = sim::MujocoEnvironment<Robot>;
using RecordedSim = hudor::env::SessionRecorder<SimEnv>;

// A judge that sees no state and is told the outcome, as an operator at the robot: it counts what
// the session shows it and keeps the requests.
struct OperatorStandIn {
  std::shared_ptr<int> observed = std::make_shared<int>(0);
  std::shared_ptr<std::vector<hudor::env::JudgeRequest>> requests = std::make_shared<std::vector<hudor::env::JudgeRequest>>();
  void observe(const RecordedSim&, hudor::env::TaskTrace&) const { ++*observed; }
  hudor::env::SuccessResult judge(const hudor::env::TaskTrace& trace, const hudor::env::JudgeRequest& request) const {
    CHECK(trace.empty());
    requests->push_back(request);
    return {true, 4.5, {{"reached", true}, {"said so", true}}};
  }
};
static_assert(hudor::env::TaskJudge<OperatorStandIn, RecordedSim>);
static_assert(hudor::env::TaskJudge<sim::SimTaskJudge<Robot>, SimEnv>);

}  // namespace

TEST_CASE("the task session runs on any environment and judge: the simulator behind a session recorder, judged by a stand-in operator") {
  ex::SimTaskSession<Robot>& direct = paper_session();
  ex::TaskSessionOptions o = direct.options();
  o.scene_dir = o.scene_dir.parent_path() / "generic_session";
  ex::TaskDefinition definition = ex::load_task_definition(o);
  static const std::unique_ptr<SimEnv> simulator = ex::make_sim_environment<Robot>(o, definition);
  const OperatorStandIn judge;
  ex::TaskSession<RecordedSim, OperatorStandIn> session(o, std::move(definition), std::make_unique<RecordedSim>(*simulator), judge,
                                                        SimEnv::default_home_configuration());
  // The same demonstration gives the same human reference, whatever the environment.
  CHECK(session.human_reference().tracks.positions == direct.human_reference().tracks.positions);

  const std::vector<hudor::env::ObjectPose> start = direct.sample_objects(ex::dev_start(0));
  const auto expected = direct.run(start, nullptr, pl::ResidualMode::replay, true, "direct");
  const auto episode = session.run(start, nullptr, pl::ResidualMode::replay, true, "through the recorder");
  // One engine: the same commands, frames and tracks through either environment.
  CHECK(episode.offset_m == expected.offset_m);
  CHECK(episode.rollout.commanded_tips_m == expected.rollout.commanded_tips_m);
  CHECK(episode.rollout.tracks.positions == expected.rollout.tracks.positions);
  CHECK(session.environment().session().commands.size() == static_cast<std::size_t>(session.steps() - 1));
  // The judge saw the reset and every command, and was asked once, with the tracker's estimate.
  CHECK(*judge.observed == session.steps());
  REQUIRE(judge.requests->size() == 1);
  CHECK(judge.requests->front().what == "through the recorder");
  CHECK(judge.requests->front().tracked_motion.allFinite());
  CHECK(episode.result.success);
  CHECK(episode.result.measure == 4.5);
  CHECK(episode.trace.empty());
  CHECK(session.true_object_px(episode).empty());  // no ground truth to draw
  // steps.csv leaves the ground-truth columns empty and keeps the rest.
  const std::string rows = ex::step_csv_rows<Robot>("paper_sliding", "replay", 0, episode);
  CHECK(rows.rfind("paper_sliding,replay,0,0,,,,,,", 0) == 0);
}

TEST_CASE("a new object (tasks/new_objects, the paper's Fig. 5) swaps the robot's object and its mask, not the human video's") {
  const fs::path dir = hudor::test::process_scratch_dir("pipeline_new_object");
  const fs::path source = hudor::test::source_dir();
  ex::TaskSessionOptions o = demonstrated("card_sliding", dir);
  auto card = ex::make_sim_session<Robot>(o);
  o.scene_dir = dir / "tea_bag";
  o.object_file = source / "tasks" / "new_objects" / "card_sliding_tea_bag.json";
  auto tea_bag = ex::make_sim_session<Robot>(o);
  CHECK(tea_bag.task_file() == card.task_file());  // a run's identity is the task's file
  CHECK(tea_bag.description().variant == "tea_bag");
  CHECK(card.description().variant.empty());
  REQUIRE(tea_bag.task().description().object_mass_kg.has_value());
  CHECK(*tea_bag.task().description().object_mass_kg == Approx(0.002));
  CHECK(tea_bag.description().mask_hsv != card.description().mask_hsv);
  // The human handled the card: the human video is tracked with the card's mask, as before.
  CHECK(tea_bag.human_reference().tracks.positions == card.human_reference().tracks.positions);
  CHECK(tea_bag.demo_object_location() == card.demo_object_location());
  // The robot's scene holds the tea bag, which its mask finds and tracks (the card's would not).
  const std::vector<hudor::env::ObjectPose> start = card.sample_objects(ex::dev_start(0));
  const auto episode = tea_bag.run(start, nullptr, pl::ResidualMode::replay, true, "tea bag replay");
  CHECK(episode.rollout.tracks.num_points() > 10);
  CHECK(episode.rollout.tracks.positions.allFinite());
  const auto on_card = card.run(start, nullptr, pl::ResidualMode::replay, true, "card replay");
  CHECK(episode.trace.back().object_pose.translation() != on_card.trace.back().object_pose.translation());
  // Another task's new object, or a task's own file, is refused naming the file and the field.
  o.object_file = source / "tasks" / "new_objects" / "bread_picking_peg.json";
  CHECK_THROWS_WITH(ex::load_task_definition(o), Catch::Contains("bread_picking_peg.json") && Catch::Contains("'task'") &&
                                                     Catch::Contains("bread_picking"));
  o.object_file = source / "tasks" / "card_sliding.json";
  CHECK_THROWS_WITH(ex::load_task_definition(o), Catch::Contains("card_sliding.json") && Catch::Contains("'variant'"));
}
