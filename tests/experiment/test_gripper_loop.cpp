// The HuDOR loop on a second robot, compiled for its model: the JACO2 with its own three-finger
// gripper (robots/kinova_j2n6s300_gripper.urdf, 9 joints, 3 tips) on paper sliding. The simulated
// human's demonstration is retargeted through the gripper's finger map (HandTraits: finger 1 the
// thumb, fingers 2 and 3 the index and the middle finger), replayed, trained on for a few episodes
// with the HuDOR reward, and evaluated: the residual has 9 axes, the observation 23 values, and
// the task's exploration mask (x and z of every human finger) becomes x and z of every gripper tip.

#include <catch2/catch.hpp>

#include <filesystem>
#include <memory>
#include <sstream>

#include "hudor/experiment/evaluation.hpp"
#include "hudor/sim/human_demo.hpp"
#include "hudor/experiment/sim_session.hpp"
#include "hudor/experiment/training.hpp"
#include "hudor/robots/hand_traits.hpp"
#include "hudor/robots/kinova_j2n6s300_gripper.hpp"
#include "hudor_test_support.hpp"

namespace {

using Gripper = hudor::robots::KinovaJ2n6s300Gripper;
namespace fs = std::filesystem;
namespace ex = hudor::experiment;
namespace sim = hudor::sim;
namespace pl = hudor::pipeline;
namespace rt = hudor::retarget;

static_assert(pl::ResidualPolicyFor<Gripper>::axes == 9);
static_assert(pl::ResidualPolicyFor<Gripper>::obs_dim == 23);

struct GripperRun {
  fs::path dir;
  ex::TaskSessionOptions options;
  std::unique_ptr<ex::SimTaskSession<Gripper>> session;
};

// One paper-sliding demonstration (seed 0) filmed with the gripper parked, and its session.
GripperRun& gripper_run() {
  static GripperRun run = [] {
    GripperRun r;
    r.dir = hudor::test::process_scratch_dir("gripper_loop");
    const fs::path source = hudor::test::source_dir();
    const fs::path urdf = source / "robots" / "kinova_j2n6s300_gripper.urdf";
    const auto description = hudor::sim::load_task_description(source / "tasks" / "paper_sliding.json");
    const auto demo = sim::make_human_demonstration<Gripper>(description, urdf, r.dir / "demo", 0);
    CHECK(demo.result.success);  // the human slides the paper
    r.options.demo_dir = r.dir / "demo";
    r.options.tasks_dir = source / "tasks";
    r.options.robot_urdf = urdf;
    r.options.scene_dir = r.dir / "session";
    r.session = std::make_unique<ex::SimTaskSession<Gripper>>(ex::make_sim_session<Gripper>(r.options));
    return r;
  }();
  return run;
}

}  // namespace

TEST_CASE("the gripper's replay targets are the human's thumb, index and middle fingertips, its mask the task's on them") {
  ex::SimTaskSession<Gripper>& s = *gripper_run().session;
  const rt::Demonstration& demo = s.demonstration();
  const rt::AlignedDemonstration aligned = ex::replay_targets<Gripper>(demo, demo.calibration, s.description().control_rate_hz).aligned;
  REQUIRE(static_cast<int>(s.replay_targets().size()) == aligned.size());
  for (int k = 0; k < aligned.size(); ++k) {
    const Eigen::Matrix<double, 12, 1> human = aligned.fingertip_m.col(k);
    const auto& target = s.replay_targets()[static_cast<std::size_t>(k)];
    CHECK(target.col(0) == human.segment<3>(9));  // finger 1: the thumb
    CHECK(target.col(1) == human.segment<3>(0));  // finger 2: the index
    CHECK(target.col(2) == human.segment<3>(3));  // finger 3: the middle finger
  }
  // paper_sliding.json explores x and z of every human finger: x and z of every gripper tip.
  Eigen::Matrix<double, 9, 1> expected;
  expected << 1, 0, 1, 1, 0, 1, 1, 0, 1;
  CHECK(s.exploration_mask() == expected);
}

TEST_CASE("the gripper replays, trains and is evaluated through the HuDOR loop") {
  GripperRun& run = gripper_run();
  ex::SimTaskSession<Gripper>& s = *run.session;

  // The open-loop replay: every step commanded through the safety layer, none refused.
  const auto replay = s.run(s.demo_objects(), nullptr, pl::ResidualMode::replay, false, "gripper replay");
  CHECK(replay.rollout.steps() == s.steps() - 1);
  CHECK(replay.rollout.refusals.empty());
  CHECK(replay.rollout.residual_m.rows() == 9);
  CHECK(replay.rollout.residual_m.isZero());
  CHECK(std::isfinite(replay.result.measure));
  CHECK(replay.rollout.tracks.num_points() > 20);  // the paper is found and tracked with the gripper in the scene
  // The arm carries the fingertips to the targets: the measured tips stay near the commanded ones
  // (the gripper's fixed finger spread cannot match the human's fingertips exactly).
  const double worst_tip_error_m = (replay.rollout.measured_tips_m - replay.rollout.commanded_tips_m).colwise().norm().maxCoeff();
  INFO("worst tip error " << worst_tip_error_m << " m; the replay slid the paper " << replay.result.measure << " cm");
  CHECK(worst_tip_error_m < 0.03);  // measured 0.015 m

  // A short HuDOR training run: 4 episodes, 2 of them exploring.
  ex::TrainingRequest request;
  request.out = run.dir / "runs" / "hudor";
  request.episodes = 4;
  request.quiet = true;
  request.config.explore_episodes = 2;
  request.config.grid_size = run.options.grid_size;
  ex::identify(request.config, s);
  std::ostringstream progress;
  const ex::TrainingOutcome outcome = ex::train(s, request, progress);
  INFO(progress.str());
  CHECK(outcome.episodes_done == 4);
  CHECK(outcome.stopped_by_signal == 0);
  CHECK(fs::exists(request.out / ex::RunFiles::best_checkpoint));

  // Evaluation of the replay and the trained policy on 2 starts, the kept checkpoint loaded.
  ex::EvaluationRequest eval;
  eval.methods = {"replay", "hudor"};
  eval.runs = run.dir / "runs";
  eval.configs = 2;
  const auto trainers = ex::load_methods(s, eval, request.config.demo_hash);
  REQUIRE(trainers.size() == 2);
  REQUIRE(trainers[1] != nullptr);
  CHECK(trainers[1]->episodes_done() >= 1);
  std::ostringstream eval_progress;
  const auto results = ex::evaluate(s, eval, trainers, false, eval_progress);
  REQUIRE(results);
  REQUIRE(results->size() == 2);
  for (const ex::MethodResult& r : *results) {
    INFO(r.method);
    CHECK(r.measures.size() == 2);
    for (const long refused : r.refused) CHECK(refused == 0);
  }
  // The trained policy's residual acts on the mask's axes only, within the task's limit.
  const auto episode = s.run(s.demo_objects(), &trainers[1]->policy(), pl::ResidualMode::eval, false, "gripper eval");
  const auto& residual = episode.rollout.residual_m;
  REQUIRE(residual.rows() == 9);
  for (int tip = 0; tip < 3; ++tip) CHECK(residual.row(3 * tip + 1).isZero());  // y is not explored
  CHECK(residual.cwiseAbs().maxCoeff() <= s.description().residual_limit_m + 1e-9);
}
