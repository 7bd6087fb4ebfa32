// The behaviour-cloning data against the simulator's ground truth (experiment/bc_training.hpp):
// a demonstration's episode holds the replay's targets shifted into the reference's frame, the
// shift is where the objects truly are apart, and each step's cloud lies on the table and the
// object where the simulator has them.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "hudor/experiment/bc_training.hpp"
#include "hudor/sim/human_demo.hpp"
#include "hudor/robots/hand_traits.hpp"
#include "hudor/robots/jaco_allegro.hpp"
#include "hudor_test_support.hpp"

namespace ex = hudor::experiment;
namespace sim = hudor::sim;
using Robot = hudor::robots::JacoAllegro;
using hudor::TipPositions;

namespace {

std::filesystem::path demo(const std::filesystem::path& scratch, std::uint64_t seed) {
  const std::filesystem::path dir = scratch / ("demo" + std::to_string(seed));
  const auto description = hudor::sim::load_task_description(hudor::test::source_dir() / "tasks" / "paper_sliding.json");
  static_cast<void>(sim::make_human_demonstration<Robot>(description, hudor::test::source_dir() / "robots" / "jaco_allegro.urdf", dir, seed));
  return dir;
}

ex::TaskSessionOptions options(const std::filesystem::path& scratch, const std::filesystem::path& demo_dir, bool depth) {
  ex::TaskSessionOptions o;
  o.demo_dir = demo_dir;
  o.tasks_dir = hudor::test::source_dir() / "tasks";
  o.robot_urdf = hudor::test::source_dir() / "robots" / "jaco_allegro.urdf";
  o.scene_dir = scratch / ("scene_" + demo_dir.filename().string());
  o.render_depth = depth;
  return o;
}

}  // namespace

TEST_CASE("a BC episode is the replay in the reference's frame, its shift and clouds where the simulator has the objects", "[sim][bc]") {
  const std::filesystem::path scratch = hudor::test::fresh_scratch_dir("bc_data");
  const std::filesystem::path reference_dir = demo(scratch, 0), other_dir = demo(scratch, 100);
  auto reference = ex::make_sim_session<Robot>(options(scratch, reference_dir, false));
  auto other = ex::make_sim_session<Robot>(options(scratch, other_dir, true));
  const Eigen::Isometry3d H_RW = other.environment().robot_base_pose();

  // The reference seen at its own start: no shift (the detection's error, under a centimetre).
  CHECK(ex::bc_demo_shift(reference, reference.demo_object_location()).norm() < 0.01);
  // Another start: the true horizontal displacement between the two objects, in the robot base frame.
  const Eigen::Vector3d shift = ex::bc_demo_shift(other, reference.demo_object_location());
  Eigen::Vector3d truth_w = other.demo_objects().front().H_OW.translation() - reference.demo_objects().front().H_OW.translation();
  truth_w.z() = 0.0;
  const Eigen::Vector3d truth = H_RW.linear().transpose() * truth_w;
  INFO("shift " << shift.transpose() << ", true " << truth.transpose());
  CHECK(truth.norm() > 0.03);  // the seeds draw starts apart
  CHECK((shift - truth).norm() < 0.01);

  const hudor::bc::BcEpisode e = ex::record_bc_episode(other, shift, 20000, 7);
  REQUIRE(e.steps() == other.steps() - 1);
  REQUIRE(e.clouds.size() == static_cast<std::size_t>(e.steps()));
  for (Eigen::Index t = 0; t < e.steps(); ++t) {  // the action after observation t is command t + 1's replayed target, shifted
    const TipPositions<Robot> target = other.replay_targets()[static_cast<std::size_t>(t + 1)];
    const Eigen::VectorXf expected = TipPositions<Robot>(target.colwise() - shift).cast<float>().reshaped();
    CHECK((e.actions.col(t) - expected).cwiseAbs().maxCoeff() < 1e-6f);
  }
  // The first observation's fingertips: the robot at the replay's first target (the reset solves its IK), shifted.
  const Eigen::VectorXf first = TipPositions<Robot>(other.replay_targets().front().colwise() - shift).cast<float>().reshaped();
  CHECK((e.obs.col(0).head(3 * Robot::num_tips) - first).cwiseAbs().maxCoeff() < 0.01f);

  // The first cloud, mapped back to the world: many points on the table top (z = 0) and points on
  // the paper around its true centre.
  const hudor::bc::PointCloud& cloud = e.clouds.front();
  REQUIRE(cloud.cols() == 20000);
  int on_table = 0;
  double nearest_m = 1e9;
  const Eigen::Vector3d paper_w = other.demo_objects().front().H_OW.translation();
  for (Eigen::Index j = 0; j < cloud.cols(); ++j) {
    const Eigen::Vector3d p_w = H_RW * (cloud.col(j).cast<double>() + shift);
    on_table += std::abs(p_w.z()) < 0.005;
    nearest_m = std::min(nearest_m, (p_w - paper_w).norm());
  }
  INFO(on_table << " of " << cloud.cols() << " points within 5 mm of the table top; nearest point to the paper's centre " << nearest_m << " m");
  CHECK(on_table > cloud.cols() / 3);
  CHECK(nearest_m < 0.02);
  std::filesystem::remove_all(scratch);
}
