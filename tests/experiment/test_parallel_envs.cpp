// Training with parallel environments (experiment::train, RunConfig::envs; issue 27): with one
// environment train() is the loop it replaced (one episode after another, the learner playing),
// checkpoint for checkpoint; with two, a run is the same for its seed, also when stopped at a
// round's end and resumed, and its episodes start where train_start puts them. Paper sliding with
// the JACO + Allegro, a simulated demonstration, 3-4 episodes a run.

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hudor/experiment/human_demo.hpp"
#include "hudor/experiment/sim_session.hpp"
#include "hudor/experiment/training.hpp"
#include "hudor/robots/hand_traits.hpp"
#include "hudor/robots/jaco_allegro.hpp"
#include "hudor_test_support.hpp"

namespace {

using Robot = hudor::robots::JacoAllegro;
namespace fs = std::filesystem;
namespace ex = hudor::experiment;
namespace pl = hudor::pipeline;

struct Setup {
  fs::path dir;
  ex::TaskSessionOptions options;
  std::unique_ptr<ex::SimTaskSession<Robot>> session;
};

// One paper-sliding demonstration (seed 0) and its session for the process.
Setup& setup() {
  static Setup s = [] {
    Setup x;
    x.dir = hudor::test::fresh_scratch_dir("parallel_envs");
    const fs::path source = hudor::test::source_dir();
    x.options.tasks_dir = source / "tasks";
    x.options.robot_urdf = source / "robots" / "jaco_allegro.urdf";
    const auto description = hudor::sim::load_task_description(x.options.tasks_dir / "paper_sliding.json");
    static_cast<void>(ex::make_human_demonstration<Robot>(description, x.options.robot_urdf, x.dir / "demo", 0));
    x.options.demo_dir = x.dir / "demo";
    x.options.scene_dir = x.dir / "scene_0";
    x.session = std::make_unique<ex::SimTaskSession<Robot>>(ex::make_sim_session<Robot>(x.options));
    return x;
  }();
  return s;
}

ex::TrainingRequest request(const fs::path& out, int episodes, int envs) {
  Setup& s = setup();
  ex::TrainingRequest r;
  r.out = out;
  r.episodes = episodes;
  r.quiet = true;
  r.config.seed = 3;
  r.config.explore_episodes = 1;
  r.config.envs = envs;
  r.config.grid_size = s.options.grid_size;
  ex::identify(r.config, *s.session);
  return r;
}

ex::TrainingOutcome train(const ex::TrainingRequest& r) {
  Setup& s = setup();
  const auto make_session = [&s, &r](int i) {
    ex::TaskSessionOptions own = s.options;
    own.scene_dir = r.out.parent_path() / (r.out.filename().string() + "_scene_" + std::to_string(i));
    return ex::make_sim_session<Robot>(own);
  };
  std::ostringstream progress;
  const ex::TrainingOutcome outcome = ex::train(*s.session, r, progress, make_session);
  INFO(progress.str());
  CHECK(outcome.stopped_by_signal == 0);
  return outcome;
}

std::string bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// train_log.csv without its timing columns (physics_s .. episode_s: 8-15).
std::vector<std::string> untimed_rows(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::string> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::stringstream cells(line);
    std::string cell, row;
    for (int column = 0; std::getline(cells, cell, ','); ++column)
      if (column < 8 || column > 15) row += cell + ",";
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

TEST_CASE("train with one environment is the loop of one episode after another that the learner plays, checkpoint for checkpoint") {
  Setup& s = setup();
  const ex::TrainingRequest r = request(s.dir / "one_env", 3, 1);
  REQUIRE(train(r).episodes_done == 3);

  // The loop train() replaced: each episode from its train start, played by the learner's policy, learnt from.
  const ex::RunConfig& config = r.config;
  pl::ResidualTrainer<Robot::num_tips> trainer(ex::policy_config<Robot::num_tips>(s.session->description(), s.session->exploration_mask(), config,
                                                                                  s.session->steps() - 1),
                                               pl::EpisodeRewarder(config.reward, s.session->human_reference(), s.session->reward_settings()));
  trainer.set_identity({config.task, config.demo_hash, config.robot_hash});
  std::vector<double> rewards;
  for (int episode = 1; episode <= 3; ++episode) {
    const std::string what = "episode " + std::to_string(episode);
    const auto result = s.session->run(s.session->sample_objects(ex::train_start(config.seed, episode)), &trainer.policy(),
                                       pl::ResidualMode::explore, config.spatial_offset, what);
    rewards.push_back(trainer.learn(result.rollout, result.result.success, result.result.measure, what).reward);
  }
  trainer.save_checkpoint(s.dir / "reference.bin");
  CHECK(bytes(r.out / ex::RunFiles::checkpoint) == bytes(s.dir / "reference.bin"));
  const ex::TrainingLog log(r.out / ex::RunFiles::log, 3, true);
  REQUIRE(log.kept_rewards().size() == 3);
  for (std::size_t k = 0; k < 3; ++k) CHECK(log.kept_rewards()[k] == Approx(rewards[k]).epsilon(1e-8));  // the log's 9 digits
}

TEST_CASE("with two parallel environments a run is the same for its seed, also stopped at a round's end and resumed") {
  Setup& s = setup();
  const ex::TrainingRequest a = request(s.dir / "two_envs_a", 4, 2), b = request(s.dir / "two_envs_b", 4, 2);
  REQUIRE(train(a).episodes_done == 4);
  REQUIRE(train(b).episodes_done == 4);
  ex::TrainingRequest c = request(s.dir / "two_envs_c", 2, 2);
  REQUIRE(train(c).episodes_done == 2);
  c.episodes = 4;
  c.resume = true;
  REQUIRE(train(c).episodes_done == 4);

  const std::string checkpoint = bytes(a.out / ex::RunFiles::checkpoint);
  CHECK(checkpoint == bytes(b.out / ex::RunFiles::checkpoint));
  CHECK(checkpoint == bytes(c.out / ex::RunFiles::checkpoint));
  const auto rows = untimed_rows(a.out / ex::RunFiles::log);
  REQUIRE(rows.size() == 5);
  CHECK(rows == untimed_rows(b.out / ex::RunFiles::log));
  CHECK(rows == untimed_rows(c.out / ex::RunFiles::log));
  // One row an episode in episode order, each from its own train start; the learner took 4 episodes.
  for (int episode = 1; episode <= 4; ++episode) {
    const std::string& row = rows[static_cast<std::size_t>(episode)];
    CHECK(row.substr(0, row.find(',')) == std::to_string(episode));
    CHECK(row.substr(row.rfind(',', row.size() - 2) + 1) == std::to_string(ex::train_start(3, episode).seed) + ",");
  }
  CHECK(nlohmann::json::parse(bytes(a.out / ex::RunFiles::config)).at("envs") == 2);
  // The episodes of a round differ (their starts and their exploration are their own).
  CHECK(rows[1].substr(rows[1].find(',')) != rows[2].substr(rows[2].find(',')));
}
