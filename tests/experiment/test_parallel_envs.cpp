// Training with parallel environments (experiment::train, RunConfig::envs; issue 27): with one
// environment train() is the loop it replaced (one episode after another, the learner playing),
// checkpoint for checkpoint; with two, a run is the same for its seed, also when stopped at a
// round's end and resumed, and its episodes start where train_start puts them. Paper sliding with
// the JACO + Allegro, a simulated demonstration, 3-4 episodes a run.

#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hudor/experiment/episode_message.hpp"
#include "hudor/sim/human_demo.hpp"
#include "hudor/experiment/sim_session.hpp"
#include "hudor/experiment/training.hpp"
#include "hudor/robots/hand_traits.hpp"
#include "hudor/robots/jaco_allegro.hpp"
#include "hudor_test_support.hpp"

namespace {

using Robot = hudor::robots::JacoAllegro;
namespace fs = std::filesystem;
namespace ex = hudor::experiment;
namespace sim = hudor::sim;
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
    static_cast<void>(sim::make_human_demonstration<Robot>(description, x.options.robot_urdf, x.dir / "demo", 0));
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

// The session of environment i of the run of r (its own scene folder beside the run's).
auto session_maker(const ex::TrainingRequest& r) {
  return [&r](int i) {
    ex::TaskSessionOptions own = setup().options;
    own.scene_dir = r.out.parent_path() / (r.out.filename().string() + "_scene_" + std::to_string(i));
    return ex::make_sim_session<Robot>(own);
  };
}

ex::TrainingOutcome train(const ex::TrainingRequest& r) {
  Setup& s = setup();
  const auto make_session = session_maker(r);
  std::ostringstream progress;
  const ex::TrainingOutcome outcome = ex::train(*s.session, r, progress, make_session);
  INFO(progress.str());
  CHECK(outcome.stopped_by_signal == 0);
  return outcome;
}

// ThreadRoundPlayer but for its validations, played one after another in the learner's session
// (experiment::validate), as a run of one environment plays them.
template <class Session, class MakeSession>
struct SeriallyValidating : ex::ThreadRoundPlayer<Session, MakeSession> {
  using ex::ThreadRoundPlayer<Session, MakeSession>::ThreadRoundPlayer;
  template <class Trainer>
  std::vector<ex::ValidationEpisode> validate(Session& session, const ex::RunConfig& config, Trainer& trainer, int episode) {
    return ex::validate(session, trainer, config, episode);
  }
};

std::string bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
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
  const auto rows = hudor::test::untimed_log_rows(a.out / ex::RunFiles::log);
  REQUIRE(rows.size() == 5);
  CHECK(rows == hudor::test::untimed_log_rows(b.out / ex::RunFiles::log));
  CHECK(rows == hudor::test::untimed_log_rows(c.out / ex::RunFiles::log));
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

TEST_CASE("with two parallel environments the validations are those played one after another, and so is the run") {
  Setup& s = setup();
  ex::TrainingRequest parallel = request(s.dir / "validated_parallel", 4, 2);
  parallel.config.validate_every = 2;
  parallel.config.validate_episodes = 3;  // an odd number: the last block of the validation has one episode
  ex::TrainingRequest serial = parallel;
  serial.out = s.dir / "validated_serial";
  REQUIRE(train(parallel).episodes_done == 4);
  const auto make_session = session_maker(serial);
  SeriallyValidating<ex::SimTaskSession<Robot>, const decltype(make_session)> player(2, make_session);
  std::ostringstream progress;
  REQUIRE(ex::train_in_rounds(*s.session, serial, progress, player).episodes_done == 4);
  INFO(progress.str());
  const std::string validation = bytes(parallel.out / ex::RunFiles::validation);
  CHECK(validation == bytes(serial.out / ex::RunFiles::validation));
  // Two validations (after episodes 1, the exploring one, and 3) of three starts each, under the header.
  CHECK(std::count(validation.begin(), validation.end(), '\n') == 7);
  for (const char* file : {ex::RunFiles::checkpoint, ex::RunFiles::best_checkpoint, ex::RunFiles::best}) {
    INFO(file);
    CHECK(bytes(parallel.out / file) == bytes(serial.out / file));
  }
  CHECK(hudor::test::untimed_log_rows(parallel.out / ex::RunFiles::log) == hudor::test::untimed_log_rows(serial.out / ex::RunFiles::log));
}

// What an MPI actor rank does with the learner's policy and its episode, without MPI
// (experiment/mpi_training.hpp sends exactly these payloads): the acting state through
// save_acting/load_acting, the episode through write_episode/read_episode, the actor's recorded
// decisions through save_episode/load_episode.
TEST_CASE("mpi messages: an actor given the learner's acting state plays the same episode, and the learner learns the same from its message, with or without pixels") {
  Setup& s = setup();
  const ex::TrainingRequest r = request(s.dir / "messages", 1, 2);
  const ex::RunConfig& config = r.config;
  const auto settings = ex::policy_config<Robot::num_tips>(s.session->description(), s.session->exploration_mask(), config, s.session->steps() - 1);
  const auto make_trainer = [&] {
    pl::ResidualTrainer<Robot::num_tips> t(settings, pl::EpisodeRewarder(config.reward, s.session->human_reference(), s.session->reward_settings()));
    t.set_identity({config.task, config.demo_hash, config.robot_hash});
    return t;
  };
  using Policy = pl::ResidualPolicyFor<Robot>;
  // A learner that has learnt one episode (weights and statistics of its own), twice.
  pl::ResidualTrainer<Robot::num_tips> direct = make_trainer(), by_message = make_trainer();
  {
    const auto first = ex::play_training_episode(*s.session, config, 1, &direct.policy());
    static_cast<void>(direct.learn(first.episode->rollout, first.episode->result.success, first.episode->result.measure, "episode 1"));
    const auto again = ex::play_training_episode(*s.session, config, 1, &by_message.policy());
    static_cast<void>(by_message.learn(again.episode->rollout, again.episode->result.success, again.episode->result.measure, "episode 1"));
  }
  const std::int64_t step = direct.policy().global_step() + 22;
  const std::uint64_t seed = ex::actor_stream_seed(config.seed, 3);

  // The actor in this process (ThreadRoundPlayer's) and the actor of another process.
  Policy local(Policy::actor_config(settings)), mirror(Policy::actor_config(settings)), remote(Policy::actor_config(settings));
  local.act_as(direct.policy(), step, seed);
  const auto played_here = ex::play_training_episode(*s.session, config, 3, &local);
  hudor::policy::CheckpointWriter work;
  by_message.policy().save_acting(work, "policy");
  auto work_reader = hudor::policy::CheckpointReader::from_payload(work.payload(), "the work message");
  mirror.load_acting(work_reader, "policy");
  work_reader.finish();
  remote.act_as(mirror, step, seed);
  const auto played_there = ex::play_training_episode(*s.session, config, 3, &remote);
  const ex::Episode<Robot>& a = *played_here.episode;
  const ex::Episode<Robot>& b = *played_there.episode;
  REQUIRE(a.rollout.frames.size() == b.rollout.frames.size());
  CHECK(a.rollout.residual_m == b.rollout.residual_m);
  CHECK(a.rollout.tracks.positions == b.rollout.tracks.positions);
  CHECK(a.result.measure == b.result.measure);

  // The played message, read back field for field.
  hudor::policy::CheckpointWriter played;
  ex::write_episode(played, "episode", b);
  remote.save_episode(played, "actor");
  auto reader = hudor::policy::CheckpointReader::from_payload(played.payload(), "the played message");
  ex::Episode<Robot> c;
  Policy adopted(Policy::actor_config(settings));
  ex::read_episode(reader, "episode", c);
  adopted.load_episode(reader, "actor");
  reader.finish();
  REQUIRE(c.rollout.frames.size() == b.rollout.frames.size());
  for (std::size_t k = 0; k < c.rollout.frames.size(); ++k) {
    REQUIRE(c.rollout.frames[k].size() == b.rollout.frames[k].size());
    CHECK(cv::norm(c.rollout.frames[k], b.rollout.frames[k], cv::NORM_INF) == 0);
  }
  CHECK(c.rollout.tracks.positions == b.rollout.tracks.positions);
  CHECK((c.rollout.tracks.visible == b.rollout.tracks.visible).all());
  REQUIRE(c.rollout.observations.size() == b.rollout.observations.size());
  for (std::size_t k = 0; k < c.rollout.observations.size(); ++k) CHECK(c.rollout.observations[k].vector() == b.rollout.observations[k].vector());
  CHECK(c.rollout.residual_m == b.rollout.residual_m);
  CHECK(c.rollout.commanded_tips_m == b.rollout.commanded_tips_m);
  CHECK(c.rollout.measured_tips_m == b.rollout.measured_tips_m);
  CHECK(c.rollout.ik_not_converged == b.rollout.ik_not_converged);
  CHECK(c.rollout.worst_ik_residual_m == b.rollout.worst_ik_residual_m);
  CHECK(c.rollout.min_clearance_m == b.rollout.min_clearance_m);
  CHECK(c.rollout.refusals == b.rollout.refusals);
  CHECK(c.rollout.times.physics_s == b.rollout.times.physics_s);
  CHECK(c.result.success == b.result.success);
  CHECK(c.result.measure == b.result.measure);
  REQUIRE(c.result.stages.size() == b.result.stages.size());
  REQUIRE(!c.result.stages.empty());
  for (std::size_t k = 0; k < c.result.stages.size(); ++k) {
    CHECK(c.result.stages[k].name == b.result.stages[k].name);
    CHECK(c.result.stages[k].reached == b.result.stages[k].reached);
  }
  REQUIRE(c.trace.size() == b.trace.size());
  REQUIRE(!c.trace.empty());
  for (std::size_t k = 0; k < c.trace.size(); ++k) {
    CHECK(c.trace[k].object_pose.matrix() == b.trace[k].object_pose.matrix());
    CHECK(c.trace[k].joint_rad == b.trace[k].joint_rad);
    CHECK(c.trace[k].hand_contacts == b.trace[k].hand_contacts);
  }
  CHECK(c.offset_m == b.offset_m);
  CHECK(s.session->true_object_px(c) == s.session->true_object_px(b));

  // Without pixels (what an actor sends unless Image-OT or --save-frames needs them) only the
  // number of frames travels; the learner takes that copy as it takes the actor's own episode:
  // the same checkpoint.
  hudor::policy::CheckpointWriter lean;
  ex::write_episode(lean, "episode", b, false);
  remote.save_episode(lean, "actor");
  CHECK(lean.payload().size() * 20 < played.payload().size());
  auto lean_reader = hudor::policy::CheckpointReader::from_payload(lean.payload(), "the lean message");
  ex::Episode<Robot> e;
  ex::read_episode(lean_reader, "episode", e);
  adopted.load_episode(lean_reader, "actor");
  lean_reader.finish();
  REQUIRE(e.rollout.frames.size() == b.rollout.frames.size());
  for (const cv::Mat& f : e.rollout.frames) CHECK(f.empty());
  CHECK(e.rollout.tracks.positions == b.rollout.tracks.positions);
  direct.policy().adopt_episode(local);
  static_cast<void>(direct.learn(a.rollout, a.result.success, a.result.measure, "episode 3"));
  by_message.policy().adopt_episode(adopted);
  static_cast<void>(by_message.learn(e.rollout, e.result.success, e.result.measure, "episode 3"));
  direct.save_checkpoint(s.dir / "direct.bin");
  by_message.save_checkpoint(s.dir / "by_message.bin");
  CHECK(bytes(s.dir / "direct.bin") == bytes(s.dir / "by_message.bin"));

  // A message cut short is refused, naming its source and the field.
  auto cut = hudor::policy::CheckpointReader::from_payload(played.payload().substr(0, played.payload().size() / 2), "the played message of actor rank 1");
  ex::Episode<Robot> d;
  try {
    ex::read_episode(cut, "episode", d);
    FAIL("a cut message was read");
  } catch (const hudor::policy::PolicyError& e) {
    CHECK_THAT(e.what(), Catch::Contains("the played message of actor rank 1") && Catch::Contains("field 'episode."));
  }
}
