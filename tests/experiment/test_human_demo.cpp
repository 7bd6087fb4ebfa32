// The experiment stage on the simulated tasks: the scripted human's demonstrations (every task
// succeeds, the headset's errors), the session's open-loop replay of them, and the gap diagnostic's
// grid.
#include <catch2/catch.hpp>

#include <fstream>
#include <cmath>
#include <limits>

#include <nlohmann/json.hpp>

#include "hudor/env/safety.hpp"
#include "hudor/experiment/gap_diagnostic.hpp"
#include "hudor/sim/human_demo.hpp"
#include "hudor/experiment/sim_session.hpp"
#include "hudor/retarget/damped_least_squares_ik.hpp"
#include "hudor/retarget/demonstration.hpp"
#include "../sim/task_scene.hpp"

using hudor::test::description;
using hudor::test::JacoAllegro;
using hudor::test::SimEnv;
using hudor::test::TaskScene;
namespace sim = hudor::sim;
namespace ex = hudor::experiment;

TEST_CASE("the scripted human slides the paper to the right by the success threshold", "[sim][tasks][demo]") {
  TaskScene scene("paper_sliding");
  sim::HumanDemoOptions options;
  options.seed = 5;
  options.render = false;
  const auto run = sim::run_human_demonstration(scene.env, *scene.task, options);
  INFO("slid " << run.result.measure << " cm");
  CHECK(run.result.success);
  CHECK(run.result.measure >= scene.task->description().success_threshold);
  CHECK(run.result.measure < 20.0);  // no more than the hand moved
}

namespace {

sim::SuccessResult human_run(const std::string& name, std::uint64_t seed) {
  TaskScene scene(name);
  sim::HumanDemoOptions options;
  options.seed = seed;
  options.render = false;
  const auto run = sim::run_human_demonstration(scene.env, *scene.task, options);
  INFO(name << ": measure " << run.result.measure << " " << scene.task->description().success_unit);
  CHECK(run.result.measure >= scene.task->description().success_threshold);
  return run.result;
}

}  // namespace

TEST_CASE("the scripted human picks up and holds the bread", "[sim][tasks][demo]") {
  CHECK(human_run("bread_picking", 6).success);
}

TEST_CASE("the scripted human slides the card over the platform's edge and lifts it", "[sim][tasks][demo]") {
  CHECK(human_run("card_sliding", 7).success);
}

TEST_CASE("the scripted human opens the music box lid and it stays open", "[sim][tasks][demo]") {
  const auto result = human_run("music_box_opening", 8);
  CHECK(result.success);
  CHECK(result.measure <= 115.0);  // within the hinge's range
}

TEST_CASE("a simulated demonstration loads in the project's format with errors of a real headset", "[sim][tasks][demo]") {
  TaskScene scene("paper_sliding");
  sim::HumanDemoOptions options;
  options.seed = 11;
  const auto run = sim::run_human_demonstration(scene.env, *scene.task, options);
  const auto dir = hudor::test::binary_dir() / "test_scratch" / "sim" / "demo_paper_sliding";
  std::filesystem::remove_all(dir);
  sim::write_human_demonstration(dir, run);
  const hudor::retarget::Demonstration demo = hudor::retarget::load_demonstration(dir);
  CHECK(demo.task == "paper_sliding");
  CHECK(demo.frames.size() == static_cast<int>(run.frames.size()));
  const double headset_period = (demo.fingertips.time_s.back() - demo.fingertips.time_s.front()) / (demo.fingertips.size() - 1);
  CHECK(headset_period == Approx(1.0 / 60.0).margin(0.001));
  const double frame_period = (demo.frames.time_s.back() - demo.frames.time_s.front()) / (demo.frames.size() - 1);
  CHECK(frame_period == Approx(1.0 / 30.0).margin(0.001));
  // Through the saved calibration (world = the table marker) to the robot base, then to the
  // simulator's world: close to the true fingertips, but not equal (bias, noise, calibration).
  const auto robot_frame = hudor::retarget::fingertips_in_robot_frame(demo.fingertips, demo.calibration);
  double sum = 0.0;
  double worst = 0.0;
  for (int k = 0; k < robot_frame.size(); ++k)
    for (int f = 0; f < 4; ++f) {
      const Eigen::Vector3d p_w = scene.env.robot_base_pose() * Eigen::Vector3d(robot_frame.fingertip(k, f));
      const double e = (p_w - run.fingertips_world_true.col(k).segment<3>(3 * f)).norm();
      sum += e;
      worst = std::max(worst, e);
    }
  const double mean = sum / (4.0 * robot_frame.size());
  INFO("mean error " << mean << " m, worst " << worst << " m");
  CHECK(mean > 0.001);
  // The depth bias (drawn about 12 mm, shared by all fingers) dominates; per-finger bias, the
  // time-correlated error, noise and the calibration add a few millimetres.
  CHECK(mean < run.headset_errors.depth_bias_m + 0.01);
  CHECK(worst < 0.05);
}

namespace {

// A paper-sliding demonstration without video, with the given headset model.
sim::HumanDemoRun paper_run(TaskScene& scene, const sim::HeadsetModel& headset, std::uint64_t seed) {
  sim::HumanDemoOptions options;
  options.headset = headset;
  options.seed = seed;
  options.render = false;
  return sim::run_human_demonstration(scene.env, *scene.task, options);
}

// Each headset sample minus the true fingertip in the (true) headset frame: what the headset added.
Eigen::Matrix<double, 12, Eigen::Dynamic> headset_error(const sim::HumanDemoRun& run, const Eigen::Isometry3d& H_OW) {
  Eigen::Matrix<double, 12, Eigen::Dynamic> e(12, run.fingertips_world_true.cols());
  for (Eigen::Index k = 0; k < e.cols(); ++k)
    for (int f = 0; f < 4; ++f)
      e.col(k).segment<3>(3 * f) = run.demonstration.fingertips.position_m.col(k).segment<3>(3 * f) -
                                   H_OW.inverse() * Eigen::Vector3d(run.fingertips_world_true.col(k).segment<3>(3 * f));
  return e;
}

}  // namespace

TEST_CASE("the headset's depth bias moves every fingertip estimate towards the headset along its optical axis", "[sim][tasks][demo]") {
  TaskScene scene("paper_sliding");
  // The constant model (a fixed 15 mm, no time-correlated error), so that the mean error is the constant part.
  const sim::HeadsetModel biased = sim::HeadsetModel::constant();
  sim::HeadsetModel unbiased = biased;
  unbiased.depth_bias_m = 0.0;
  REQUIRE(biased.depth_bias_m == 0.015);
  const auto run_0 = paper_run(scene, unbiased, 3);
  const auto run_d = paper_run(scene, biased, 3);
  REQUIRE(run_0.fingertips_world_true.cols() == run_d.fingertips_world_true.cols());
  // Same seed, same per-finger bias and noise draws: the two runs' headset errors differ by the
  // depth bias alone, (0, 0, +d) in the headset frame (its forward is -z).
  const Eigen::Matrix<double, 12, Eigen::Dynamic> difference = headset_error(run_d, biased.H_OW) - headset_error(run_0, unbiased.H_OW);
  for (int f = 0; f < 4; ++f) {
    const auto finger = difference.middleRows<3>(3 * f);
    CHECK((finger.row(0).cwiseAbs().maxCoeff()) < 1e-12);
    CHECK((finger.row(1).cwiseAbs().maxCoeff()) < 1e-12);
    CHECK((finger.row(2).array() - 0.015).abs().maxCoeff() < 1e-12);
  }
  // In the world, towards the default headset at (0.45, 0.05, 0.5) looking at the origin: 15 mm
  // along the unit ray (0.45, 0.05, 0.5) / 0.6745, i.e. about 10.0 mm in +x and 11.1 mm up.
  const Eigen::Vector3d towards_headset = biased.H_OW.linear() * Eigen::Vector3d(0, 0, 0.015);
  CHECK((towards_headset - 0.015 * Eigen::Vector3d(0.45, 0.05, 0.5).normalized()).norm() < 1e-12);
  CHECK(towards_headset.x() == Approx(0.0100).margin(1e-4));
  CHECK(towards_headset.z() == Approx(0.0111).margin(1e-4));
  // The ground truth written beside the demonstration says the same: per finger, the mean headset
  // error over the run is its recorded bias plus the recorded depth bias (the noise averages out:
  // 1.5 mm / sqrt(300 samples) = 0.09 mm; 0.5 mm allowed).
  const auto dir = hudor::test::binary_dir() / "test_scratch" / "sim" / "demo_depth_bias";
  std::filesystem::remove_all(dir);
  sim::write_human_demonstration(dir, run_d);
  std::ifstream in(dir / "simulation.json");
  const nlohmann::json truth = nlohmann::json::parse(in);
  const auto depth = truth.at("fingertip_depth_bias_headset_m").get<std::vector<double>>();
  REQUIRE(depth.size() == 3);
  CHECK(Eigen::Vector3d(depth[0], depth[1], depth[2]) == Eigen::Vector3d(0, 0, 0.015));
  const Eigen::Matrix<double, 12, 1> mean_error = headset_error(run_d, biased.H_OW).rowwise().mean();
  for (int f = 0; f < 4; ++f) {
    const auto bias = truth.at("fingertip_bias_headset_m").at(static_cast<std::size_t>(f)).get<std::vector<double>>();
    const Eigen::Vector3d recorded = Eigen::Vector3d(bias[0], bias[1], bias[2]) + Eigen::Vector3d(depth[0], depth[1], depth[2]);
    INFO("finger " << f << ": mean error " << mean_error.segment<3>(3 * f).transpose() << " m, recorded " << recorded.transpose());
    CHECK((mean_error.segment<3>(3 * f) - recorded).norm() < 5e-4);
  }
}

TEST_CASE("the user's headset calibration does not know the depth bias", "[sim][tasks][demo]") {
  const sim::HeadsetModel fixed = sim::HeadsetModel::constant();
  sim::HeadsetModel none = fixed;
  none.depth_bias_m = 0.0;
  sim::HeadsetModel spread = fixed;
  spread.depth_bias_sigma_m = 0.004;
  hudor::SplitMix64 a(9), b(9), c(9);
  const auto e_fixed = sim::HeadsetErrors::draw(fixed, a);
  const auto e_none = sim::HeadsetErrors::draw(none, b);
  const auto e_spread = sim::HeadsetErrors::draw(spread, c);
  CHECK(e_fixed.depth_bias_m == 0.015);
  CHECK(e_none.depth_bias_m == 0.0);
  CHECK(e_spread.depth_bias_m != e_fixed.depth_bias_m);
  for (const auto* e : {&e_none, &e_spread}) {
    CHECK(e->H_OW_estimated.matrix() == e_fixed.H_OW_estimated.matrix());
    CHECK(e->bias_m == e_fixed.bias_m);
  }
  // Through a whole demonstration: the saved calibration is the same with and without it.
  TaskScene scene("paper_sliding");
  const auto run_0 = paper_run(scene, none, 4);
  const auto run_d = paper_run(scene, fixed, 4);
  CHECK(run_d.demonstration.calibration.H_OW.matrix() == run_0.demonstration.calibration.H_OW.matrix());
  CHECK(run_d.demonstration.calibration.H_RW.matrix() == run_0.demonstration.calibration.H_RW.matrix());
  REQUIRE(run_d.demonstration.calibration.H_CW.has_value());
  CHECK(run_d.demonstration.calibration.H_CW->matrix() == run_0.demonstration.calibration.H_CW->matrix());
}

TEST_CASE("a fingertip is occluded when the headset's line of sight to it passes through the object or the table", "[sim][tasks][demo]") {
  TaskScene scene("bread_picking");
  auto objects = scene.task->objects_at(Eigen::Vector2d(0.0, 0.0));
  scene.env.reset({SimEnv::default_home_configuration(), objects});
  sim::MujocoScene& m = scene.env.scene();
  const sim::HeadsetModel headset;
  const Eigen::Vector3d eye = headset.H_OW.translation();
  const Eigen::Vector3d bread = m.body_pose("bread").translation();
  const auto place_index = [&](const Eigen::Vector3d& p) {
    Eigen::Isometry3d h = Eigen::Isometry3d::Identity();
    h.translation() = p;
    m.set_free_body_pose(sim::human_fingertip_body(0), h);
    m.forward();
    return sim::human_fingertips_occluded(m.model(), m.data(), eye, {});
  };
  // In the open, between the headset and the bread: seen; the other (parked) fingers too.
  const auto open = place_index(bread + 0.5 * (eye - bread));
  CHECK_FALSE(open[0]);
  for (int f = 1; f < 4; ++f) CHECK_FALSE(open[static_cast<std::size_t>(f)]);
  // At the bread's centre (behind its near surface): hidden by the bread.
  CHECK(place_index(bread)[0]);
  // Under the table top: hidden by the table.
  CHECK(place_index(Eigen::Vector3d(0.15, 0.1, -0.03))[0]);
}

TEST_CASE("a fingertip is in contact while its pad touches the table or an object, not in the air", "[sim][tasks][demo]") {
  TaskScene scene("paper_sliding");
  scene.env.reset({SimEnv::default_home_configuration(), scene.task->objects_at(Eigen::Vector2d(0.3, 0.3))});
  sim::MujocoScene& m = scene.env.scene();
  const auto touch = [&](double z_m) {
    Eigen::Isometry3d h = Eigen::Isometry3d::Identity();
    h.translation() = Eigen::Vector3d(0.0, 0.0, z_m);
    m.set_free_body_pose(sim::human_fingertip_body(3), h);
    m.forward();
    return sim::human_fingertips_in_contact(m.model(), m.data());
  };
  const double radius = sim::HumanHandSpec{}.pad_radius_m[3];
  CHECK(touch(radius - 0.001)[3]);   // the thumb's pad 1 mm into the table
  CHECK_FALSE(touch(0.1)[3]);        // 10 cm above it
  CHECK_FALSE(touch(radius - 0.001)[0]);  // the index, parked above the scene
}

TEST_CASE("the headset's error is correlated in time and larger while a fingertip is occluded or in contact", "[sim][tasks][demo]") {
  // The card: the fingers go under the card (hidden from the headset) and pinch it (in contact).
  TaskScene scene("card_sliding");
  sim::HumanDemoOptions options;
  options.seed = 2;
  options.render = false;
  const auto run = sim::run_human_demonstration(scene.env, *scene.task, options);
  const Eigen::Index n = run.drift_headset_m.cols();
  REQUIRE(n == static_cast<Eigen::Index>(run.occluded.size()));
  REQUIRE(n > 300);
  // The spread of the time-correlated error by the fingertip's state, and its lag-1 correlation.
  double free_sq = 0, busy_sq = 0, lag = 0, var = 0;
  long free_n = 0, busy_n = 0;
  for (Eigen::Index k = 0; k < n; ++k)
    for (int f = 0; f < 4; ++f) {
      const auto i = static_cast<std::size_t>(f);
      const bool busy = run.occluded[static_cast<std::size_t>(k)][i] || run.in_contact[static_cast<std::size_t>(k)][i];
      const double sq = run.drift_headset_m.col(k).segment<3>(3 * f).squaredNorm() / 3.0;
      (busy ? busy_sq : free_sq) += sq;
      ++(busy ? busy_n : free_n);
      var += sq;
      if (k > 0) lag += run.drift_headset_m.col(k).segment<3>(3 * f).dot(run.drift_headset_m.col(k - 1).segment<3>(3 * f)) / 3.0;
    }
  REQUIRE(free_n > 100);
  REQUIRE(busy_n > 100);
  const double free_rms = std::sqrt(free_sq / free_n), busy_rms = std::sqrt(busy_sq / busy_n);
  const double rho = std::exp(-1.0 / (options.headset.rate_hz * options.headset.drift_time_constant_s));
  INFO("rms " << 1e3 * free_rms << " mm free (" << free_n << " samples), " << 1e3 * busy_rms << " mm occluded or in contact (" << busy_n
              << "); lag-1 correlation " << lag / var << " (process " << rho << ")");
  CHECK(busy_rms > 1.5 * free_rms);
  CHECK(free_rms < 2.0 * options.headset.drift_sigma_m);
  CHECK(lag / var == Approx(rho).margin(0.03));
  // The estimates are the truth plus the constant errors, this error and white noise: the residual
  // after the first three has the noise's spread and no mean.
  const Eigen::Isometry3d H_WO = options.headset.H_OW.inverse();
  double sum = 0, sum_sq = 0;
  for (Eigen::Index k = 0; k < n; ++k)
    for (int f = 0; f < 4; ++f) {
      const Eigen::Vector3d rest = run.demonstration.fingertips.position_m.col(k).segment<3>(3 * f) -
                                   H_WO * Eigen::Vector3d(run.fingertips_world_true.col(k).segment<3>(3 * f)) -
                                   run.headset_errors.fingertip_offset_headset_m(f) - run.drift_headset_m.col(k).segment<3>(3 * f);
      sum += rest.sum();
      sum_sq += rest.squaredNorm();
    }
  const double count = 12.0 * static_cast<double>(n);
  CHECK(sum / count == Approx(0.0).margin(2e-4));
  CHECK(std::sqrt(sum_sq / count) == Approx(options.headset.noise_sigma_m).epsilon(0.1));
}

namespace {

struct HumanAndReplay {
  sim::SuccessResult human;
  sim::SuccessResult replay;
  long ik_failures = 0;  // steps whose IK stopped before converging
  double min_link_table_clearance_m = std::numeric_limits<double>::infinity();  // the hand's links but the fingertips' bodies
};

// hudor-make-demo then hudor-replay: the scripted human's run written as a demonstration folder, and
// the session's open-loop replay of it from the same initial objects, on the episode engine every
// app plays (the per-step IK that keeps the hand's links off the table, the safety layer), judged
// through replay_task (the task itself if null).
HumanAndReplay human_then_replay(const std::string& name, std::uint64_t seed, const sim::SimTask* replay_task = nullptr) {
  TaskScene scene(name);
  sim::HumanDemoOptions options;
  options.seed = seed;  // rendered: the session tracks the human video
  const auto run = sim::run_human_demonstration(scene.env, *scene.task, options);
  const std::filesystem::path scratch = hudor::test::fresh_scratch_dir("replay_" + name);
  sim::write_human_demonstration(scratch / "demo", run);
  ex::TaskSessionOptions session_options;
  session_options.demo_dir = scratch / "demo";
  session_options.tasks_dir = hudor::test::source_dir() / "tasks";
  session_options.robot_urdf = hudor::test::source_dir() / "robots" / "jaco_allegro.urdf";
  session_options.scene_dir = scratch / "scene";
  ex::TaskDefinition definition = ex::load_task_definition(session_options);
  auto env = ex::make_sim_environment<JacoAllegro>(session_options, definition);
  const sim::SimTask& judged = replay_task ? *replay_task : *definition.task;  // the task lives on the heap, moved into the session
  ex::SimTaskSession<JacoAllegro> session(session_options, std::move(definition), std::move(env), sim::SimTaskJudge<JacoAllegro>(judged),
                                          SimEnv::default_home_configuration());
  const ex::Episode<JacoAllegro> replay = session.run(run.initial_objects, nullptr, hudor::pipeline::ResidualMode::replay, false, "replay");
  CHECK(replay.rollout.refusals.empty());
  HumanAndReplay out;
  out.human = run.result;
  out.replay = replay.result;
  out.ik_failures = replay.rollout.ik_not_converged;
  out.min_link_table_clearance_m = replay.rollout.min_clearance_m;
  return out;
}

// Paper sliding that also counts, at every observation, the contacts of the sheet with the
// robot's fingertip pads and with the rest of the robot.
class ContactCountingPaperTask : public sim::PaperSlidingTask {
 public:
  using PaperSlidingTask::PaperSlidingTask;
  mutable int tip_contacts = 0;
  mutable int other_robot_contacts = 0;

  [[nodiscard]] sim::TaskState observe(const sim::MujocoScene& scene) const override {
    const mjModel* m = scene.model();
    const mjData* d = scene.data();
    const int paper = scene.body_id("paper");
    for (int c = 0; c < d->ncon; ++c) {
      const int b1 = m->geom_bodyid[d->contact[c].geom1];
      const int b2 = m->geom_bodyid[d->contact[c].geom2];
      if (b1 != paper && b2 != paper) continue;
      const std::string other = mj_id2name(m, mjOBJ_BODY, b1 == paper ? b2 : b1);
      if (other.size() > 4 && other.compare(other.size() - 4, 4, "_tip") == 0) {
        ++tip_contacts;
      } else if (other.rfind("allegro_", 0) == 0 || other.rfind("j2n6s300_", 0) == 0) {
        ++other_robot_contacts;
      }
    }
    return PaperSlidingTask::observe(scene);
  }
};

}  // namespace

TEST_CASE("open-loop replay of the human's demonstration does not pick up the bread at seed 0", "[sim][tasks][replay]") {
  const HumanAndReplay r = human_then_replay("bread_picking", 0);
  INFO("human " << r.human.measure << " cm, replay " << r.replay.measure << " cm, " << r.ik_failures << " IK failures");
  CHECK(r.human.success);
  CHECK_FALSE(r.replay.success);
}

TEST_CASE("in the open-loop replay of paper sliding at seed 0 the fingertips never touch the sheet", "[sim][tasks][replay]") {
  // The human's contact is not reproduced: the pads the human pressed on the sheet are replayed
  // about 11 mm higher (the headset's depth bias) and the robot's tip spheres are larger, so at this
  // seed's draw of the estimate errors no pad reaches the sheet. The replay's IK keeps the hand's
  // other links 5 mm above the table (their margin); they may graze the 2 mm sheet where the IK is
  // held by the velocity limits, never go through the table as a fingertip-only IK's did (2-3 cm).
  const ContactCountingPaperTask counting(description("paper_sliding"));
  const HumanAndReplay r = human_then_replay("paper_sliding", 0, &counting);
  INFO("human " << r.human.measure << " cm, replay " << r.replay.measure << " cm; sheet contacts: " << counting.tip_contacts
                << " with fingertips, " << counting.other_robot_contacts << " with other robot links; links at least "
                << 1000.0 * r.min_link_table_clearance_m << " mm above the table");
  CHECK(r.human.success);
  CHECK_FALSE(r.replay.success);
  CHECK(counting.tip_contacts == 0);
  CHECK(r.min_link_table_clearance_m > -0.002);
}

TEST_CASE("the gap grid spans every explored axis from -limit to +limit and moves only the masked fingertip axes", "[sim][gap]") {
  const auto d = description("paper_sliding");
  const Eigen::Matrix<double, 12, 1> mask = d.exploration_mask;
  const std::vector<int> axes = ex::explored_axes<4>(mask);
  CHECK(axes == std::vector<int>{0, 2});  // x and z of every finger
  const auto grid = ex::gap_grid(axes, 0.015, 3);
  REQUIRE(grid.size() == 9);
  for (const Eigen::Vector3d& c : grid) {
    CHECK(c.y() == 0.0);
    CHECK((c.x() == -0.015 || c.x() == 0.0 || c.x() == 0.015));
  }
  CHECK(grid.front() == Eigen::Vector3d(-0.015, 0, -0.015));
  CHECK(grid[4].isZero());
  const Eigen::Matrix<double, 3, 4> moved = ex::masked_correction<4>(Eigen::Vector3d(0.01, 0.02, -0.005), mask);
  for (int f = 0; f < 4; ++f) CHECK(moved.col(f) == Eigen::Vector3d(0.01, 0.0, -0.005));
  CHECK_THROWS_AS(ex::gap_grid(axes, 0.015, 1), ex::ExperimentError);
}
