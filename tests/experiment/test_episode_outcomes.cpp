// The measured task outcomes that every change to the episode's cost (contact pairs, solver and
// integrator settings, rendering, tracking) must keep: per task, the scripted human's measure at
// demonstration seed 0, and the episode engine's measure (TaskSession::run, as hudor-replay,
// hudor-gap and every training episode play it) of the open-loop replay and of a replay with a
// constant correction that closes the task's gap (docs/sim_tasks_gap.md), from the
// demonstration's own start and from dev starts 0 and 1 (with the detected object's offset). The
// demonstration is recorded with the constant headset (HeadsetModel::constant(), the gap those
// corrections were chosen for). The pinned figures are the reference episode's (MuJoCo's implicit
// integrator, the trackers' masks by hsv_in_range and the whole frame's closing: the episode as it
// was before issue 27's changes), measured after the simulator's draws moved to core/random.hpp
// and the start sets (issue 25); the first pins, at commit 76d809d with the earlier draws, agreed
// with the cheaper episode within the same tolerance. Each task is played twice: the cheaper episode (the defaults: semi-implicit
// Euler, HsvLookup's masks, the closing near the mask) and the reference one (SceneOptions's
// implicit integrator, MaskGuidedOptions::colour_table off), which must still give the pinned
// figures: the reference is the previous episode itself, run now.
//
// Tolerance: each measure within 15 % of the task's success threshold of its pinned value (paper
// 1.2 cm, bread 0.6 cm, card 0.45 cm, music box 6.75 deg), and the same success. Measured at the
// pinned commit, the solver's tolerance alone (1e-8 -> 1e-9, the same physics by any reading)
// moved the paper's replay from start 7000 by 0.87 cm (a grazing contact of the palm's links,
// -1.97 or -1.10 cm) and the music box's corrected replay from its own start by 0.65 deg: the
// tolerance sits above that chaos and far below any change of outcome.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <string>

#include "hudor/experiment/gap_diagnostic.hpp"
#include "hudor/sim/human_demo.hpp"
#include "hudor/experiment/sim_session.hpp"
#include "hudor/experiment/start_sets.hpp"
#include "hudor/sim/scene.hpp"
#include "../sim/task_scene.hpp"

namespace ex = hudor::experiment;
namespace sim = hudor::sim;
using hudor::test::JacoAllegro;

namespace {

constexpr int k_starts = 3;  // the demonstration's own start, then dev starts 0 and 1

struct PinnedOutcome {
  const char* task;
  Eigen::Vector3d correction_m;  // on the task's explored (finger, axis) pairs
  double human;
  std::array<double, k_starts> replay;
  std::array<double, k_starts> corrected;
};

struct MeasuredOutcome {
  double human = 0;
  bool human_success = false;
  std::array<double, k_starts> replay{}, corrected{};
  std::array<bool, k_starts> replay_success{}, corrected_success{};
};

MeasuredOutcome measure(const PinnedOutcome& pinned, bool reference) {
  const std::string task = pinned.task;
  const auto dir = hudor::test::fresh_scratch_dir("hudor_outcomes_" + task + (reference ? "_reference" : "_cheaper"));
  hudor::sim::SceneOptions scene;
  if (reference) scene.integrator = hudor::sim::SceneOptions::Integrator::implicit;
  const auto description = hudor::test::description(task);
  sim::HumanDemoOptions demo_options;
  demo_options.scene = scene;
  demo_options.headset = hudor::sim::HeadsetModel::constant();  // the constant gap the pinned corrections close
  const auto demo = sim::make_human_demonstration<JacoAllegro>(description, hudor::test::source_dir() / "robots" / "jaco_allegro.urdf",
                                                              dir / "demo", demo_options);
  MeasuredOutcome out;
  out.human = demo.result.measure;
  out.human_success = demo.result.success;
  ex::TaskSessionOptions options;
  options.demo_dir = dir / "demo";
  options.tasks_dir = hudor::test::source_dir() / "tasks";
  options.robot_urdf = hudor::test::source_dir() / "robots" / "jaco_allegro.urdf";
  options.scene_dir = dir / "session";
  options.colour_table = !reference;
  auto session = ex::make_sim_session<JacoAllegro>(options, scene);
  const auto correction = ex::masked_correction<JacoAllegro::num_tips>(pinned.correction_m, session.exploration_mask());
  for (int s = 0; s < k_starts; ++s) {
    const bool own = s == 0;
    const auto objects = own ? session.demo_objects() : session.sample_objects(ex::dev_start(s - 1));
    const auto replay = session.run(objects, nullptr, hudor::pipeline::ResidualMode::replay, !own, task + " replay");
    const auto corrected = session.run(objects, nullptr, hudor::pipeline::ResidualMode::replay, !own, task + " corrected", correction);
    out.replay[s] = replay.result.measure;
    out.replay_success[s] = replay.result.success;
    out.corrected[s] = corrected.result.measure;
    out.corrected_success[s] = corrected.result.success;
  }
  std::filesystem::remove_all(dir);
  return out;
}

void check_outcome(const PinnedOutcome& pinned, bool reference) {
  const MeasuredOutcome m = measure(pinned, reference);
  const auto description = hudor::test::description(pinned.task);
  const double threshold = description.success_threshold;
  const double tolerance = 0.15 * threshold;
  const auto same = [&](double measured, bool success, double expected) {
    CHECK(std::abs(measured - expected) <= tolerance);
    CHECK(success == (expected >= threshold));
  };
  INFO((reference ? "reference " : "cheaper ") << pinned.task << " (" << description.success_unit << "): human " << m.human << "; replay " << m.replay[0] << ", " << m.replay[1] << ", "
                   << m.replay[2] << "; corrected " << m.corrected[0] << ", " << m.corrected[1] << ", " << m.corrected[2]
                   << "; tolerance " << tolerance);
  same(m.human, m.human_success, pinned.human);
  for (int s = 0; s < k_starts; ++s) {
    INFO("start " << s);
    same(m.replay[static_cast<std::size_t>(s)], m.replay_success[static_cast<std::size_t>(s)], pinned.replay[static_cast<std::size_t>(s)]);
    same(m.corrected[static_cast<std::size_t>(s)], m.corrected_success[static_cast<std::size_t>(s)],
         pinned.corrected[static_cast<std::size_t>(s)]);
  }
}


const PinnedOutcome k_paper{"paper_sliding", {0.0, 0.0, -0.0075}, 12.7221, {-0.5595, -1.9557, -0.8730}, {14.1328, 9.7330, 12.5021}};
const PinnedOutcome k_bread{"bread_picking", {0.0, 0.0, -0.020}, 9.5153, {-0.0378, 0.0711, -0.0362}, {9.1786, 10.0854, 8.1937}};
const PinnedOutcome k_card{"card_sliding", {-0.010, 0.0, -0.010}, 6.1221, {-0.0438, -0.0382, -0.0439}, {6.8682, 5.8519, 5.8100}};
const PinnedOutcome k_music{"music_box_opening", {0.0, 0.0, -0.010}, 80.3585, {-0.2069, -0.2069, -0.2069}, {55.1559, 76.2999, 31.9893}};

}  // namespace

TEST_CASE("paper sliding's measured outcomes hold on the cheaper episode", "[sim][tasks][outcomes]") { check_outcome(k_paper, false); }
TEST_CASE("paper sliding's measured outcomes hold on the reference episode", "[sim][tasks][outcomes]") { check_outcome(k_paper, true); }
TEST_CASE("bread picking's measured outcomes hold on the cheaper episode", "[sim][tasks][outcomes]") { check_outcome(k_bread, false); }
TEST_CASE("bread picking's measured outcomes hold on the reference episode", "[sim][tasks][outcomes]") { check_outcome(k_bread, true); }
TEST_CASE("card sliding's measured outcomes hold on the cheaper episode", "[sim][tasks][outcomes]") { check_outcome(k_card, false); }
TEST_CASE("card sliding's measured outcomes hold on the reference episode", "[sim][tasks][outcomes]") { check_outcome(k_card, true); }
TEST_CASE("music box opening's measured outcomes hold on the cheaper episode", "[sim][tasks][outcomes]") { check_outcome(k_music, false); }
TEST_CASE("music box opening's measured outcomes hold on the reference episode", "[sim][tasks][outcomes]") { check_outcome(k_music, true); }
