// DrqV2 end to end: it learns a small control problem, resumes bit for bit from a checkpoint,
// refuses bad checkpoints, and the residual policy stays within its bounds.

#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <string>

#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include "hudor/policy/policy.hpp"
#include "reference_tasks.hpp"
#include "hudor_test_support.hpp"

using namespace hudor::policy;

namespace {

// A 2-D point mass that must reach a goal: obs [position, goal], action a velocity command in
// [-1, 1]^2 moving it by 0.1 a per step, reward minus the distance to the goal after the move.
// Start and goal are uniform in [-1, 1]^2, drawn from the episode's own seed.
struct PointMass {
  static constexpr int k_episode_steps = 25;
  Eigen::Vector2f position = Eigen::Vector2f::Zero();
  Eigen::Vector2f goal = Eigen::Vector2f::Zero();
  int t = 0;

  Eigen::Vector4f reset(std::uint64_t episode) {
    Rng rng(1000003 * episode + 17);
    position = Eigen::Vector2f(static_cast<float>(rng.uniform(-1, 1)), static_cast<float>(rng.uniform(-1, 1)));
    goal = Eigen::Vector2f(static_cast<float>(rng.uniform(-1, 1)), static_cast<float>(rng.uniform(-1, 1)));
    t = 0;
    return obs();
  }
  [[nodiscard]] Eigen::Vector4f obs() const { return {position.x(), position.y(), goal.x(), goal.y()}; }
  // Returns the reward; done after k_episode_steps.
  float step(const Eigen::Vector2f& action) {
    position += 0.1f * action.cwiseMax(-1.0f).cwiseMin(1.0f);
    ++t;
    return -(position - goal).norm();
  }
  [[nodiscard]] bool done() const { return t >= k_episode_steps; }
};

DrqV2Config point_mass_config() {
  DrqV2Config c;
  c.obs_dim = 4;
  c.action_dim = 2;
  c.hidden = {64, 64};
  c.batch_size = 64;
  c.actor_lr = 1e-3;
  c.critic_lr = 1e-3;
  c.gamma = 0.9;
  c.nstep = 3;
  c.tau = 0.01;
  c.stddev_schedule = "linear(0.5, 0.1, 5000)";
  c.stddev_clip = 0.3;
  c.num_expl_steps = 1000;
  c.num_seed_steps = 1000;
  c.obs_stats_steps = 1000;
  c.replay_capacity = 20000;
  c.update_every_steps = 1;
  c.actor_update_every_steps = 2;
  c.target_update_every_steps = 1;
  c.seed = 42;
  return c;
}

// Trains for `steps` environment steps, episodes numbered from 0.
void train(DrqV2<float>& agent, PointMass& env, std::uint64_t& episode, Eigen::Vector4f& obs, std::int64_t steps) {
  for (std::int64_t i = 0; i < steps; ++i) {
    const Eigen::Vector2f action = agent.act(obs, false);
    const float reward = env.step(action);
    const Eigen::Vector4f next = env.obs();
    agent.observe(obs, action, reward, next, false, env.done());
    obs = env.done() ? env.reset(++episode) : next;
  }
}

// Mean return of a policy over 50 held-out episodes.
template <class Policy>
double mean_return(Policy&& policy) {
  PointMass env;
  double total = 0.0;
  for (std::uint64_t e = 0; e < 50; ++e) {
    Eigen::Vector4f obs = env.reset(900000 + e);
    while (!env.done()) {
      const Eigen::Vector2f action = policy(obs);
      total += env.step(action);
      obs = env.obs();
    }
  }
  return total / 50.0;
}

/// A learner of `config` trained from episode 0 for `steps` steps of the point mass.
std::unique_ptr<DrqV2<float>> trained_on_point_mass(const DrqV2Config& config, std::int64_t steps) {
  auto agent = std::make_unique<DrqV2<float>>(config);
  PointMass env;
  std::uint64_t episode = 0;
  Eigen::Vector4f obs = env.reset(0);
  train(*agent, env, episode, obs, steps);
  return agent;
}

/// The mean of per_step(mu, first step of its episode) over the mean actions of 20 held-out
/// episodes played with them; a negative value is left out of the mean.
template <class PerStep>
double held_out_mean(DrqV2<float>& agent, PerStep&& per_step) {
  PointMass env;
  double total = 0.0;
  int n = 0;
  for (std::uint64_t e = 0; e < 20; ++e) {
    env.reset(900000 + e);
    bool first = true;
    while (!env.done()) {
      const Eigen::Vector2f mu = agent.act(env.obs(), true);
      const double v = per_step(mu, first);
      if (v >= 0.0) {
        total += v;
        ++n;
      }
      first = false;
      env.step(mu);
    }
  }
  return total / n;
}

std::filesystem::path temp_path(const std::string& name) {
  const auto dir = hudor::test::binary_dir() / "policy_test_tmp";
  std::filesystem::create_directories(dir);
  return dir / name;
}

void check_identical(const DrqV2<float>& a, const DrqV2<float>& b) {
  CHECK(a.step() == b.step());
  CHECK(a.critic_updates() == b.critic_updates());
  CHECK(a.actor_updates() == b.actor_updates());
  CHECK(a.actor().params() == b.actor().params());
  CHECK(a.critic1().params() == b.critic1().params());
  CHECK(a.critic2().params() == b.critic2().params());
  CHECK(a.target_critic1().params() == b.target_critic1().params());
  CHECK(a.target_critic2().params() == b.target_critic2().params());
  CHECK(a.actor_optimizer().m == b.actor_optimizer().m);
  CHECK(a.actor_optimizer().v == b.actor_optimizer().v);
  CHECK(a.critic1_optimizer().v == b.critic1_optimizer().v);
  CHECK(a.critic2_optimizer().m == b.critic2_optimizer().m);
  CHECK(a.act_rng() == b.act_rng());
  CHECK(a.update_rng() == b.update_rng());
  CHECK(a.obs_stats().mean() == b.obs_stats().mean());
  CHECK(a.replay().size() == b.replay().size());
  for (Eigen::Index t = 0; t < a.replay().size(); ++t) {
    CHECK(a.replay().obs(t) == b.replay().obs(t));
    CHECK(a.replay().reward(t) == b.replay().reward(t));
  }
}

// The music box's residual policy with 40 exploring steps, minibatches of 16 and episodes of at most 30 steps.
ResidualPolicyConfig<4> short_music_box_config() {
  ResidualPolicyConfig<4> config = hudor::test::config_for(hudor::test::k_music_box);
  config.learner.num_expl_steps = 40;
  config.learner.num_seed_steps = 40;
  config.learner.obs_stats_steps = 40;
  config.learner.batch_size = 16;
  config.max_episode_steps = 30;
  return config;
}

}  // namespace

TEST_CASE("DrQ-v2 learns to reach the goal and a random policy does not", "[policy][drqv2][learning]") {
  // Optimal play returns about -6 (straight to the goal at 0.1 per step), standing still or a
  // random policy about -26. The agent must reach a mean return above -10 within 12000 steps.
  const double random_return = mean_return([rng = Rng(5)](const Eigen::Vector4f&) mutable {
    return Eigen::Vector2f(static_cast<float>(rng.uniform(-1, 1)), static_cast<float>(rng.uniform(-1, 1)));
  });
  CHECK(random_return < -20.0);

  DrqV2<float> agent(point_mass_config());
  PointMass env;
  std::uint64_t episode = 0;
  Eigen::Vector4f obs = env.reset(episode);
  const auto start = std::chrono::steady_clock::now();
  train(agent, env, episode, obs, 12000);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double learned_return = mean_return([&](const Eigen::Vector4f& o) { return Eigen::Vector2f(agent.act(o, true)); });
  std::cout << "point mass: random policy " << random_return << ", DrQ-v2 after 12000 steps " << learned_return << " ("
            << agent.critic_updates() << " critic updates, " << seconds << " s)\n";
  CHECK(learned_return > -10.0);
}

TEST_CASE("a run resumed from a checkpoint continues bit for bit like an uninterrupted one", "[policy][drqv2][checkpoint]") {
  DrqV2Config config = point_mass_config();
  config.num_expl_steps = 100;
  config.num_seed_steps = 100;
  config.obs_stats_steps = 100;
  config.actor_update_every_steps = 4;
  config.target_update_every_steps = 4;
  const std::int64_t n = 310;  // mid-episode and between actor updates

  DrqV2<float> a(config);
  PointMass env_a;
  std::uint64_t episode_a = 0;
  Eigen::Vector4f obs_a = env_a.reset(0);
  train(a, env_a, episode_a, obs_a, 2 * n);

  const auto path = temp_path("resume.ckpt");
  PointMass env_b;  // the environment's state is the application's to restore; it is kept here
  std::uint64_t episode_b = 0;
  Eigen::Vector4f obs_b = env_b.reset(0);
  {
    DrqV2<float> b(config);
    train(b, env_b, episode_b, obs_b, n);
    b.save_checkpoint(path);
  }
  DrqV2<float> resumed(config);
  resumed.load_checkpoint(path);
  train(resumed, env_b, episode_b, obs_b, n);
  check_identical(a, resumed);
  REQUIRE(a.actor_updates() > 0);
}

TEST_CASE("a residual policy resumed mid-episode continues bit for bit", "[policy][residual][checkpoint]") {
  const ResidualPolicyConfig<4> config = short_music_box_config();
  // A synthetic episode: the replayed targets drift, the object follows the residual's sum.
  const auto run = [](ResidualPolicy<float, 4>& p, int from, int to, ResidualObservation<float, 4>& o, std::vector<double>& rewards) {
    for (int s = from; s < to; ++s) {
      if (s % 30 == 0) p.begin_episode();
      o.targets.setConstant(0.001f * static_cast<float>(s % 30));
      o.fingertip_change.setConstant(0.001f);
      p.act(o);
      rewards.push_back(-std::abs(static_cast<double>(p.residual().sum()) - 0.003));
      o.object_motion[0] = p.residual().sum();
      if (s % 30 == 29) {
        p.end_episode(rewards, o);
        rewards.clear();
      }
    }
  };
  ResidualPolicy<float, 4> a(config);
  ResidualObservation<float, 4> oa;
  std::vector<double> ra;
  run(a, 0, 200, oa, ra);

  const auto path = temp_path("residual.ckpt");
  ResidualObservation<float, 4> ob;
  std::vector<double> rb;
  {
    ResidualPolicy<float, 4> b(config);
    run(b, 0, 115, ob, rb);
    b.save_checkpoint(path);
  }
  ResidualPolicy<float, 4> resumed(config);
  resumed.load_checkpoint(path);
  run(resumed, 115, 200, ob, rb);
  check_identical(a.learner(), resumed.learner());
  CHECK(a.residual() == resumed.residual());
  REQUIRE(a.learner().critic_updates() > 0);
}

TEST_CASE("corrupt, truncated and wrong-version checkpoints are refused naming file and field", "[policy][checkpoint]") {
  DrqV2Config config = point_mass_config();
  config.num_seed_steps = 50;
  config.num_expl_steps = 50;
  DrqV2<float> agent(config);
  PointMass env;
  std::uint64_t episode = 0;
  Eigen::Vector4f obs = env.reset(0);
  train(agent, env, episode, obs, 80);
  const auto good = temp_path("good.ckpt");
  agent.save_checkpoint(good);
  std::string bytes;
  {
    std::ifstream in(good, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  const auto write = [](const std::filesystem::path& p, const std::string& data) {
    std::ofstream(p, std::ios::binary) << data;
  };
  const auto refused = [&](const std::filesystem::path& p, const std::string& field) {
    DrqV2<float> fresh(config);
    const auto before = fresh.actor().params();
    try {
      fresh.load_checkpoint(p);
      FAIL("checkpoint " << p << " was accepted");
    } catch (const PolicyError& e) {
      const std::string what = e.what();
      INFO(what);
      CHECK(what.find(p.string()) != std::string::npos);
      CHECK(what.find("'" + field + "'") != std::string::npos);
    }
    CHECK(fresh.actor().params() == before);  // a refused load changes nothing
    CHECK(fresh.step() == 0);
  };

  std::string flipped = bytes;
  flipped[bytes.size() / 2] = static_cast<char>(flipped[bytes.size() / 2] ^ 0x40);
  write(temp_path("flipped.ckpt"), flipped);
  refused(temp_path("flipped.ckpt"), "checksum");

  write(temp_path("truncated.ckpt"), bytes.substr(0, bytes.size() - 100));
  refused(temp_path("truncated.ckpt"), "payload");

  write(temp_path("header.ckpt"), bytes.substr(0, 10));
  refused(temp_path("header.ckpt"), "header");

  std::string version = bytes;
  version[8] = 9;
  write(temp_path("version.ckpt"), version);
  refused(temp_path("version.ckpt"), "version");

  std::string magic = bytes;
  magic[0] = 'X';
  write(temp_path("magic.ckpt"), magic);
  refused(temp_path("magic.ckpt"), "magic");

  refused(temp_path("does_not_exist.ckpt"), "file");

  // A checkpoint of a differently shaped learner: the field that differs is named.
  DrqV2Config other = config;
  other.hidden = {32, 64};
  DrqV2<float> wide(other);
  try {
    wide.load_checkpoint(good);
    FAIL("a 64-wide checkpoint loaded into a 32-wide learner");
  } catch (const PolicyError& e) {
    CHECK(std::string(e.what()).find("'drqv2.hidden0'") != std::string::npos);
  }

  DrqV2<float> ok(config);
  ok.load_checkpoint(good);
  check_identical(agent, ok);
}

TEST_CASE("a failed save leaves the previous checkpoint intact", "[policy][checkpoint]") {
  DrqV2<float> agent(point_mass_config());
  const auto path = temp_path("intact.ckpt");
  agent.save_checkpoint(path);
  const auto size = std::filesystem::file_size(path);
  PointMass env;
  std::uint64_t episode = 0;
  Eigen::Vector4f obs = env.reset(0);
  train(agent, env, episode, obs, 30);
  // The process may write only half a checkpoint per file (SIGXFSZ ignored: the write fails with
  // EFBIG instead), so the save fails while writing its temporary, before the rename.
  ::signal(SIGXFSZ, SIG_IGN);
  rlimit old_limit{};
  REQUIRE(::getrlimit(RLIMIT_FSIZE, &old_limit) == 0);
  rlimit limit = old_limit;
  limit.rlim_cur = static_cast<rlim_t>(size / 2);
  REQUIRE(::setrlimit(RLIMIT_FSIZE, &limit) == 0);
  CHECK_THROWS_AS(agent.save_checkpoint(path), PolicyError);
  REQUIRE(::setrlimit(RLIMIT_FSIZE, &old_limit) == 0);
  CHECK(std::filesystem::file_size(path) == size);
  for (const auto& entry : std::filesystem::directory_iterator(path.parent_path()))  // no temporary left
    CHECK(entry.path().filename().string().find(path.filename().string() + ".hudor") != 0);
  DrqV2<float> reloaded(point_mass_config());
  reloaded.load_checkpoint(path);
  CHECK(reloaded.step() == 0);
}

TEST_CASE("the residual stays within residual_limit and zero on unmasked axes", "[policy][residual]") {
  for (const hudor::test::TaskPreset& task : hudor::test::k_task_presets) {
    ResidualPolicyConfig<4> config = hudor::test::config_for(task);
    config.learner.num_expl_steps = 20;  // cover both exploration phases
    config.learner.num_seed_steps = 20;
    config.learner.obs_stats_steps = 20;
    config.learner.batch_size = 8;
    config.max_episode_steps = 10;
    ResidualPolicy<float, 4> policy(config);
    Rng rng(99);
    const auto limit = static_cast<float>(task.residual_limit_m);
    for (int episode = 0; episode < 8; ++episode) {
      policy.begin_episode();
      std::vector<double> rewards;
      ResidualObservation<float, 4> o;
      for (int s = 0; s < 10; ++s) {
        for (int i = 0; i < 12; ++i) {
          o.targets[i] = static_cast<float>(rng.normal());
          o.fingertip_change[i] = static_cast<float>(100 * rng.normal());  // far outside the statistics
        }
        o.object_motion.setConstant(static_cast<float>(1e3 * rng.normal()));
        for (const bool eval : {true, false}) {
          const Eigen::Matrix<float, 12, 1> a = policy.act(o, eval);
          for (int i = 0; i < 12; ++i) {
            INFO(task.name << " axis " << i << " eval " << eval);
            CHECK(a[i] == policy.residual()[i]);
            if (task.exploration_mask[static_cast<std::size_t>(i)])
              CHECK(std::abs(policy.residual()[i]) <= limit);
            else
              CHECK(policy.residual()[i] == 0.0f);
          }
        }
        rewards.push_back(-1.0);
      }
      policy.end_episode(rewards, o);
    }
    CHECK(policy.learner().critic_updates() > 0);
  }
}

TEST_CASE("evaluation returns the residual mask * residual_limit * pi(obs)", "[policy][residual]") {
  ResidualPolicy<float, 4> policy(hudor::test::config_for(hudor::test::k_paper_sliding));
  ResidualObservation<float, 4> o;
  o.targets.setConstant(0.3f);
  o.object_centroid << 0.5f, 0.4f;
  const Eigen::Matrix<float, 12, 1> a = policy.act(o, true);
  const Eigen::Matrix<float, 12, 1> pi = policy.learner().policy_mean(o.vector());
  const Eigen::Matrix<float, 12, 1> expected = (mask_vector<float>(hudor::test::k_paper_sliding.exploration_mask).array() * 0.015f * pi.array()).matrix();
  CHECK((a - expected).cwiseAbs().maxCoeff() == 0.0f);
  CHECK(policy.episode_step() == 0);  // evaluation records nothing
}

TEST_CASE("a non-finite actor output becomes a zero residual and is counted", "[policy][residual]") {
  ResidualPolicy<float, 4> policy(hudor::test::config_for(hudor::test::k_bread_picking));
  ResidualObservation<float, 4> o;
  o.object_motion[2] = std::numeric_limits<float>::quiet_NaN();
  const Eigen::Matrix<float, 12, 1> a = policy.act(o, true);
  CHECK(a.allFinite());
  CHECK(a.isZero());
  CHECK(policy.nonfinite_residuals() == 4);  // the four masked axes
}

TEST_CASE("end_episode refuses a reward count that does not match the steps", "[policy][residual]") {
  ResidualPolicy<float, 4> policy(hudor::test::config_for(hudor::test::k_card_sliding));
  ResidualObservation<float, 4> o;
  policy.begin_episode();
  policy.act(o);
  policy.act(o);
  CHECK_THROWS_AS(policy.end_episode(std::vector<double>{1.0}, o), PolicyError);
}

TEST_CASE("an episode's end bootstraps (the reference's) or, with terminal_episode_end, ends the return", "[policy][residual]") {
  for (const bool terminal : {false, true}) {
    ResidualPolicyConfig<4> config = hudor::test::config_for(hudor::test::k_card_sliding);
    config.learner.num_expl_steps = 0;
    config.learner.num_seed_steps = 1000;  // no updates: only the stored transitions matter
    config.terminal_episode_end = terminal;
    ResidualPolicy<float, 4> policy(config);
    ResidualObservation<float, 4> o;
    policy.begin_episode();
    for (int t = 0; t < 4; ++t) static_cast<void>(policy.act(o));
    policy.end_episode(std::vector<double>{-1.0, -1.0, -1.0, -2.0}, o);
    INFO("terminal_episode_end = " << terminal);
    const auto& replay = policy.learner().replay();
    REQUIRE(replay.num_sampleable() == 4);
    // The last step's return: its own reward, then gamma times the critic's value of the final
    // observation, or nothing after it.
    const auto last = replay.nstep_return(3);
    CHECK(last.reward == Approx(-2.0));
    CHECK(last.steps == 1);
    if (terminal) CHECK(last.discount == 0.0);
    else CHECK(last.discount == Approx(config.learner.gamma));
    // Three steps before the end the n-step window (3) does not reach it: the same either way.
    CHECK(replay.nstep_return(0).discount == Approx(std::pow(config.learner.gamma, 3)));
  }
}

TEST_CASE("an action repeat holds each decision and stores one transition per decision", "[policy][residual]") {
  ResidualPolicyConfig<4> config = hudor::test::config_for(hudor::test::k_card_sliding);
  config.learner.num_expl_steps = 0;
  config.learner.num_seed_steps = 1000;  // no updates: only the stored transitions matter
  config.action_repeat = 3;
  config.terminal_episode_end = true;
  ResidualPolicy<float, 4> policy(config);
  Rng rng(7);
  const auto observation = [&] {
    ResidualObservation<float, 4> o;
    for (int i = 0; i < 12; ++i) o.targets[i] = static_cast<float>(rng.normal());
    o.object_centroid << static_cast<float>(rng.uniform()), static_cast<float>(rng.uniform());
    return o;
  };
  // 7 steps: decisions at steps 0, 3 and 6, each held until the next.
  policy.begin_episode();
  std::vector<ResidualObservation<float, 4>> seen;
  std::vector<Eigen::Matrix<float, 12, 1>> residuals;
  for (int t = 0; t < 7; ++t) {
    seen.push_back(observation());
    residuals.push_back(policy.act(seen.back()));
    CHECK(policy.episode_step() == t + 1);
    CHECK(policy.episode_decisions() == t / 3 + 1);
  }
  for (const int t : {1, 2}) CHECK(residuals[static_cast<std::size_t>(t)] == residuals[0]);
  for (const int t : {4, 5}) CHECK(residuals[static_cast<std::size_t>(t)] == residuals[3]);
  CHECK(residuals[3] != residuals[0]);  // exploration draws anew at a decision
  CHECK(policy.global_step() == 3);
  const ResidualObservation<float, 4> final_obs = observation();
  policy.end_episode(std::vector<double>{-1, -2, -3, -4, -5, -6, -7}, final_obs);
  const auto& replay = policy.learner().replay();
  REQUIRE(replay.num_sampleable() == 3);
  CHECK(policy.learner().step() == 3);
  // Each decision's reward is the sum over the steps it was held; the n-step return (3) of the
  // first decision sums the three decisions' rewards with gamma per decision and stops at the end.
  const double g = config.learner.gamma;
  CHECK(replay.nstep_return(2).reward == Approx(-7.0));
  CHECK(replay.nstep_return(1).reward == Approx(-15.0 + g * -7.0));
  CHECK(replay.nstep_return(0).reward == Approx(-6.0 + g * -15.0 + g * g * -7.0));
  CHECK(replay.nstep_return(0).discount == 0.0);

  // Evaluation holds the mean action in the same way, restarted by begin_episode().
  policy.begin_episode();
  const ResidualObservation<float, 4> first = observation();
  const Eigen::Matrix<float, 12, 1> a0 = policy.act(first, true);
  const Eigen::Array<float, 12, 1> mask = mask_vector<float>(config.exploration_mask).array();
  const float limit = static_cast<float>(config.residual_limit_m);
  const Eigen::Matrix<float, 12, 1> pi0 = policy.learner().policy_mean(first.vector());
  // To a rounding of the product: under HUDOR_NATIVE (-march=native) GCC fuses this line's
  // multiply and subtract into an FMA, which keeps the product unrounded.
  const float rounding = 4 * std::numeric_limits<float>::epsilon() * limit;
  CHECK((a0.array() - mask * limit * pi0.array()).abs().maxCoeff() <= rounding);
  CHECK(policy.act(observation(), true) == a0);
  CHECK(policy.act(observation(), true) == a0);
  const ResidualObservation<float, 4> fourth = observation();
  const Eigen::Matrix<float, 12, 1> a3 = policy.act(fourth, true);
  const Eigen::Matrix<float, 12, 1> pi3 = policy.learner().policy_mean(fourth.vector());
  CHECK((a3.array() - mask * limit * pi3.array()).abs().maxCoeff() <= rounding);
  CHECK(policy.episode_step() == 0);  // evaluation records nothing

  // A checkpoint between two decisions is refused on load (the held residual is not stored).
  policy.begin_episode();
  static_cast<void>(policy.act(observation()));
  const auto path = temp_path("action_repeat_mid.ckpt");
  policy.save_checkpoint(path);
  ResidualPolicy<float, 4> other(config);
  CHECK_THROWS_WITH(other.load_checkpoint(path), Catch::Contains("between two decisions of action_repeat 3"));
  config.action_repeat = 0;
  CHECK_THROWS_WITH((ResidualPolicy<float, 4>{config}), Catch::Contains("action_repeat = 0"));
}

/// One training episode of 5 steps from random targets (seed), handed to the learner with a reward
/// of -1 a step: the residuals; o is left at the last observation.
static std::vector<Eigen::Matrix<float, 12, 1>> five_step_episode(ResidualPolicy<float, 4>& policy, std::uint64_t seed,
                                                                  ResidualObservation<float, 4>& o) {
  Rng rng(seed);
  policy.begin_episode();
  std::vector<Eigen::Matrix<float, 12, 1>> residuals;
  for (int t = 0; t < 5; ++t) {
    for (int i = 0; i < 12; ++i) o.targets[i] = static_cast<float>(rng.normal());
    residuals.push_back(policy.act(o));
  }
  policy.end_episode(std::vector<double>(5, -1.0), o);
  REQUIRE(policy.learner().replay().num_sampleable() == 5);
  return residuals;
}

TEST_CASE("shared axes: one learned residual per axis, commanded on every explored fingertip", "[policy][residual]") {
  ResidualPolicyConfig<4> config = hudor::test::config_for(hudor::test::k_card_sliding);
  // x and z of every fingertip but the index's x (index, middle, ring, thumb x xyz).
  config.exploration_mask = {false, false, true, true, false, true, true, false, true, true, false, true};
  config.shared_axes = true;
  config.learner.num_seed_steps = 1000;  // no updates: only the stored transitions matter
  for (const std::int64_t explore : {std::int64_t{1000}, std::int64_t{0}}) {  // the OU phase, then the policy's
    config.learner.num_expl_steps = explore;
    ResidualPolicy<float, 4> policy(config);
    CHECK(policy.learner().config().action_dim == 3);
    CHECK(policy.learner().config().action_mask == std::vector<double>{1.0, 0.0, 1.0});
    ResidualObservation<float, 4> o;
    const std::vector<Eigen::Matrix<float, 12, 1>> residuals = five_step_episode(policy, 11, o);
    const float limit = static_cast<float>(config.residual_limit_m);
    const auto& replay = policy.learner().replay();
    for (int t = 0; t < 5; ++t) {
      const Eigen::Matrix<float, 12, 1>& r = residuals[static_cast<std::size_t>(t)];
      INFO("explore " << explore << " step " << t);
      CHECK(r[0] == 0.0f);  // the index's x is not explored
      for (const int i : {3, 6, 9}) CHECK(r[i] == r[3]);
      for (const int i : {2, 5, 8, 11}) CHECK(r[i] == r[2]);
      for (const int i : {1, 4, 7, 10}) CHECK(r[i] == 0.0f);
      CHECK(r[3] != 0.0f);
      CHECK(std::abs(r[3]) <= limit);
      // The learner stored the shared action: x, y, z in [-1, 1].
      const auto a = replay.action(t);
      REQUIRE(a.size() == 3);
      CHECK(a[0] == Approx(r[3] / limit));
      CHECK(a[1] == 0.0f);
      CHECK(a[2] == Approx(r[2] / limit));
    }
    // Evaluation expands the actor's mean in the same way.
    const Eigen::Matrix<float, 12, 1> e = policy.act(o, true);
    const Eigen::VectorXf pi = policy.learner().policy_mean(o.vector());
    for (const int i : {3, 6, 9}) CHECK(e[i] == limit * pi[0]);
    for (const int i : {2, 5, 8, 11}) CHECK(e[i] == limit * pi[2]);
    CHECK(e[0] == 0.0f);
  }
}

TEST_CASE("shared exploration: the exploring episodes shift the explored fingertips together", "[policy][residual]") {
  ResidualPolicyConfig<4> config = hudor::test::config_for(hudor::test::k_card_sliding);
  config.exploration_mask = {false, false, true, true, false, true, true, false, true, true, false, true};
  config.ou_start = OuStart::stationary;
  config.learner.num_seed_steps = 1000;  // no updates
  const auto episode = [&](bool shared, std::int64_t explore) {
    config.shared_exploration = shared;
    config.learner.num_expl_steps = explore;
    ResidualPolicy<float, 4> policy(config);
    CHECK(policy.learner().config().action_dim == 12);  // the actor keeps one output per fingertip axis
    ResidualObservation<float, 4> o;
    const std::vector<Eigen::Matrix<float, 12, 1>> residuals = five_step_episode(policy, 5, o);
    const auto& replay = policy.learner().replay();
    const float limit = static_cast<float>(config.residual_limit_m);
    for (int t = 0; t < 5; ++t)  // the learner stores each fingertip axis's commanded residual
      for (int i = 0; i < 12; ++i) CHECK(replay.action(t)[i] == Approx(residuals[static_cast<std::size_t>(t)][i] / limit));
    return residuals;
  };
  // Exploring: x is the middle's on the middle, ring and thumb, z the index's on every fingertip.
  for (const auto& r : episode(true, 1000)) {
    CHECK(r[0] == 0.0f);
    CHECK(r[3] != 0.0f);
    for (const int i : {6, 9}) CHECK(r[i] == r[3]);
    for (const int i : {5, 8, 11}) CHECK(r[i] == r[2]);
    for (const int i : {1, 4, 7, 10}) CHECK(r[i] == 0.0f);
  }
  // The reference's noise: one process per fingertip axis.
  for (const auto& r : episode(false, 1000)) {
    CHECK_FALSE((r[6] == r[3] && r[9] == r[3]));
    CHECK_FALSE((r[5] == r[2] && r[8] == r[2] && r[11] == r[2]));
  }
  // After the exploring episodes the noise is the reference's again (re-anchored per axis).
  const auto after = episode(true, 0);
  const auto reference = episode(false, 0);
  for (std::size_t t = 0; t < after.size(); ++t) CHECK(after[t] == reference[t]);
}

TEST_CASE("invalid configurations are rejected naming the field", "[policy][drqv2]") {
  const auto message = [](DrqV2Config c) {
    try {
      DrqV2<float> learner(c);
    } catch (const PolicyError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  DrqV2Config c;
  c.nstep = 0;
  CHECK(message(c).find("nstep") != std::string::npos);
  c = DrqV2Config{};
  c.stddev_schedule = "linear(1,2)";
  CHECK(message(c).find("linear(1,2)") != std::string::npos);
  c = DrqV2Config{};
  c.action_mask = {1, 0};
  CHECK(message(c).find("action_mask") != std::string::npos);
  c = DrqV2Config{};
  c.tau = 0;
  CHECK(message(c).find("tau") != std::string::npos);
  c = DrqV2Config{};
  c.updates_per_step = 0;
  CHECK(message(c).find("updates_per_step") != std::string::npos);
  c = DrqV2Config{};
  c.actor_smoothness = -0.5;
  CHECK(message(c).find("actor_smoothness") != std::string::npos);
  c = DrqV2Config{};
  c.critic_warmup_updates = -1;
  CHECK(message(c).find("critic_warmup_updates = -1") != std::string::npos);
  c = DrqV2Config{};
  c.actor_residual_penalty = -0.1;
  CHECK(message(c).find("actor_residual_penalty") != std::string::npos);
}

TEST_CASE("the actor's smoothness term has the gradients of lambda mean ||mask (mu - mu')||^2 (central differences)", "[policy][drqv2]") {
  Rng rng(5);
  const Eigen::Index a = 3, b = 4;
  Eigen::MatrixXd mu(a, b), next(a, b);
  for (Eigen::Index k = 0; k < mu.size(); ++k) {
    mu(k) = rng.uniform(-1, 1);
    next(k) = rng.uniform(-1, 1);
  }
  const Eigen::Vector3d mask(1, 0, 1);
  const double lambda = 0.7;
  Eigen::MatrixXd d_mu = Eigen::MatrixXd::Constant(a, b, 0.25), d_next(a, b);  // d_mu accumulates onto what is there
  const double loss = temporal_smoothness(mu, next, mask, lambda, d_mu, d_next);
  const auto value = [&](const Eigen::MatrixXd& m, const Eigen::MatrixXd& n) {
    Eigen::MatrixXd scratch_a = Eigen::MatrixXd::Zero(a, b), scratch_b(a, b);
    return temporal_smoothness(m, n, mask, lambda, scratch_a, scratch_b);
  };
  CHECK(loss == Approx(value(mu, next)));
  const double h = 1e-6;
  for (Eigen::Index k = 0; k < mu.size(); ++k) {
    Eigen::MatrixXd up = mu, down = mu;
    up(k) += h;
    down(k) -= h;
    CHECK(d_mu(k) - 0.25 == Approx((value(up, next) - value(down, next)) / (2 * h)).margin(1e-7));
    up = next;
    down = next;
    up(k) += h;
    down(k) -= h;
    CHECK(d_next(k) == Approx((value(mu, up) - value(mu, down)) / (2 * h)).margin(1e-7));
  }
  CHECK(d_next.row(1).isZero());  // the unmasked axis is left alone
}

TEST_CASE("with the smoothness term the actor changes less from one state to the next and still learns", "[policy][drqv2][learning]") {
  const auto trained = [](double lambda) {
    DrqV2Config config = point_mass_config();
    config.updates_per_step = 4;
    config.actor_smoothness = lambda;
    return trained_on_point_mass(config, 4000);
  };
  // The mean change of the actor's mean action between consecutive steps of held-out episodes.
  const auto change = [](DrqV2<float>& agent) {
    Eigen::Vector2f last;
    return held_out_mean(agent, [&](const Eigen::Vector2f& now, bool first) {
      const double d = first ? -1.0 : (now - last).norm();
      last = now;
      return d;
    });
  };
  auto plain = trained(0.0), smooth = trained(20.0);
  const double plain_change = change(*plain), smooth_change = change(*smooth);
  const double smooth_return = mean_return([&](const Eigen::Vector4f& o) { return Eigen::Vector2f(smooth->act(o, true)); });
  INFO("mean step-to-step change of the action: " << plain_change << " plain, " << smooth_change << " smoothed; smoothed return "
                                                  << smooth_return);
  CHECK(smooth_change < 0.7 * plain_change);
  CHECK(smooth->last_smoothness_loss() > 0.0);
  CHECK(plain->last_smoothness_loss() == 0.0);
  CHECK(smooth_return > -15.0);
}

TEST_CASE("updates_per_step runs each due update that many times, each on its own minibatch, and learns", "[policy][drqv2][learning]") {
  DrqV2Config config = point_mass_config();
  config.actor_update_every_steps = 2;
  DrqV2Config quad = config;
  quad.updates_per_step = 4;
  DrqV2<float> one(config), four(quad);
  PointMass env_one, env_four;
  std::uint64_t e1 = 0, e4 = 0;
  Eigen::Vector4f o1 = env_one.reset(0), o4 = env_four.reset(0);
  train(one, env_one, e1, o1, 1200);
  train(four, env_four, e4, o4, 1200);
  // Updates start at step num_seed_steps (1000): 201 due critic steps, 101 due actor steps.
  CHECK(one.critic_updates() == 201);
  CHECK(one.actor_updates() == 101);
  CHECK(four.critic_updates() == 4 * 201);
  CHECK(four.actor_updates() == 4 * 101);
  CHECK(one.actor().params() != four.actor().params());
  // A quarter of the environment steps at four updates a step reaches the return the
  // single-update learner reaches in 12000 steps (the test above).
  train(four, env_four, e4, o4, 4000 - 1200);
  const double learned = mean_return([&](const Eigen::Vector4f& o) { return Eigen::Vector2f(four.act(o, true)); });
  INFO("mean return after 4000 steps at 4 updates a step: " << learned);
  CHECK(learned > -10.0);
}

TEST_CASE("the default configuration is the HuDOR reference's", "[policy][drqv2]") {
  const DrqV2Config c;
  CHECK(c.hidden == std::vector<Eigen::Index>{64, 64});
  CHECK(c.actor_lr == 1e-4);
  CHECK(c.critic_lr == 1e-4);
  CHECK(c.batch_size == 64);
  CHECK(c.gamma == 0.99);
  CHECK(c.nstep == 3);
  CHECK(c.tau == 0.01);
  CHECK(c.stddev_schedule == "0.1");
  CHECK(c.stddev_clip == 0.1);
  CHECK(c.replay_capacity == 150000);
  CHECK(c.num_expl_steps == 5000);
  CHECK(c.update_every_steps == 1);
  CHECK(c.actor_update_every_steps == 4);
  CHECK(c.target_update_every_steps == 4);
  CHECK(c.actor_smoothness == 0.0);
}

TEST_CASE("an actor acting as the learner plays its policy from its own streams, and the learner learns the actor's episode", "[policy][residual]") {
  const ResidualPolicyConfig<4> config = short_music_box_config();
  ResidualObservation<float, 4> o;
  // An episode of 30 steps from p; the rewards follow the residual.
  const auto episode = [&o](ResidualPolicy<float, 4>& p, std::vector<double>& rewards, std::vector<Eigen::Matrix<float, 12, 1>>& residuals) {
    p.begin_episode();
    o = ResidualObservation<float, 4>{};
    for (int s = 0; s < 30; ++s) {
      o.targets.setConstant(0.001f * static_cast<float>(s));
      o.fingertip_change.setConstant(0.001f);
      residuals.push_back(p.act(o));
      rewards.push_back(-std::abs(static_cast<double>(p.residual().sum()) - 0.003));
      o.object_motion[0] = p.residual().sum();
    }
  };
  ResidualPolicy<float, 4> learner(config);
  for (int e = 0; e < 3; ++e) {  // past exploration, with updates
    std::vector<double> rewards;
    std::vector<Eigen::Matrix<float, 12, 1>> residuals;
    episode(learner, rewards, residuals);
    learner.end_episode(rewards, o);
  }
  REQUIRE(learner.learner().critic_updates() > 0);

  ResidualPolicy<float, 4> actor(ResidualPolicy<float, 4>::actor_config(config));
  CHECK(actor.learner().replay().capacity() == config.learner.nstep);
  actor.act_as(learner, learner.global_step() + 30, 7);
  CHECK(actor.global_step() == learner.global_step() + 30);
  // The learner's mean action.
  learner.begin_episode();
  actor.begin_episode();
  const Eigen::Matrix<float, 12, 1> mean = learner.act(o, true);
  CHECK((actor.act(o, true) == mean));
  // Exploring: the same seed plays the same episode, another seed another.
  std::vector<double> rewards, rewards_again, rewards_other;
  std::vector<Eigen::Matrix<float, 12, 1>> residuals, residuals_again, residuals_other;
  actor.act_as(learner, learner.global_step(), 7);
  episode(actor, rewards, residuals);
  ResidualPolicy<float, 4> again(ResidualPolicy<float, 4>::actor_config(config));
  again.act_as(learner, learner.global_step(), 7);
  episode(again, rewards_again, residuals_again);
  CHECK((residuals == residuals_again));
  again.act_as(learner, learner.global_step(), 8);
  episode(again, rewards_other, residuals_other);
  CHECK((residuals != residuals_other));
  // The learner takes the actor's 30 transitions as its own episode.
  const std::int64_t step = learner.learner().step();
  const auto stored = learner.learner().replay().size();
  learner.adopt_episode(actor);
  CHECK(learner.episode_step() == 30);
  CHECK_THROWS_WITH(actor.act_as(learner, 0, 1), Catch::Contains("middle of an episode"));
  learner.end_episode(rewards, o);
  CHECK(learner.learner().step() == step + 30);
  CHECK(learner.learner().replay().size() == stored + 30);
  // An actor of another configuration is refused.
  ResidualPolicyConfig<4> other = config;
  other.residual_limit_m *= 2;
  ResidualPolicy<float, 4> stranger(other);
  CHECK_THROWS_WITH(stranger.act_as(learner, 0, 1), Catch::Contains("configuration differs"));
}

TEST_CASE("a zero-initialised actor's mean action is 0 everywhere until it learns, and it still learns", "[policy][drqv2][learning]") {
  DrqV2Config config = point_mass_config();
  config.zero_initial_actor = true;
  DrqV2<float> agent(config);
  Rng rng(11);
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector4f obs = Eigen::Vector4f::NullaryExpr([&] { return static_cast<float>(rng.uniform(-3, 3)); });
    CHECK(agent.act(obs, true).cwiseAbs().maxCoeff() == 0.0f);
  }
  // The default, DrQ-v2's orthogonal initialisation, does not start at 0.
  DrqV2<float> orthogonal(point_mass_config());
  CHECK(orthogonal.act(Eigen::Vector4f(0.5f, -0.5f, 0.2f, 0.1f), true).cwiseAbs().maxCoeff() > 0.0f);
  // The output layer's gradient is the hidden activations' times the output's: it learns as the default does.
  PointMass env;
  std::uint64_t episode = 0;
  Eigen::Vector4f obs = env.reset(episode);
  train(agent, env, episode, obs, 12000);
  const double learned = mean_return([&](const Eigen::Vector4f& o) { return Eigen::Vector2f(agent.act(o, true)); });
  INFO("mean return after 12000 steps from a zero actor: " << learned);
  CHECK(learned > -10.0);
}

TEST_CASE("the critic's warm-up runs its critic-only updates once, when updates begin, and a resume does not repeat it", "[policy][drqv2][checkpoint]") {
  DrqV2Config config = point_mass_config();
  config.num_expl_steps = 100;
  config.num_seed_steps = 100;
  config.obs_stats_steps = 100;
  config.actor_update_every_steps = 4;
  config.target_update_every_steps = 4;
  DrqV2Config warm = config;
  warm.critic_warmup_updates = 300;
  DrqV2<float> plain(config), warmed(warm);
  PointMass env_p, env_w;
  std::uint64_t e_p = 0, e_w = 0;
  Eigen::Vector4f o_p = env_p.reset(0), o_w = env_w.reset(0);
  // Up to the step before updates begin nothing is updated; the actor is the same in both.
  train(plain, env_p, e_p, o_p, 99);
  train(warmed, env_w, e_w, o_w, 99);
  CHECK(warmed.critic_updates() == 0);
  CHECK(warmed.actor().params() == plain.actor().params());
  // At step 100 (due for the critic and the actor) the warm-up's 300 critic updates come first.
  train(plain, env_p, e_p, o_p, 1);
  train(warmed, env_w, e_w, o_w, 1);
  CHECK(plain.critic_updates() == 1);
  CHECK(warmed.critic_updates() == 301);
  CHECK(warmed.actor_updates() == plain.actor_updates());
  CHECK(warmed.actor_updates() == 1);
  CHECK(warmed.critic1().params() != plain.critic1().params());
  // The warm-up fits the critic to the buffer: its TD loss on a fresh minibatch is lower.
  plain.sample_batch();
  plain.update_critic();
  warmed.sample_batch();
  warmed.update_critic();
  INFO("critic loss without / with the warm-up: " << plain.last_critic_loss() << " / " << warmed.last_critic_loss());
  CHECK(warmed.last_critic_loss() < plain.last_critic_loss());

  // A run checkpointed after the warm-up and resumed continues as the uninterrupted one.
  DrqV2<float> a(warm);
  PointMass env_a;
  std::uint64_t episode_a = 0;
  Eigen::Vector4f obs_a = env_a.reset(0);
  train(a, env_a, episode_a, obs_a, 400);
  const auto path = temp_path("warmup.ckpt");
  PointMass env_b;
  std::uint64_t episode_b = 0;
  Eigen::Vector4f obs_b = env_b.reset(0);
  {
    DrqV2<float> b(warm);
    train(b, env_b, episode_b, obs_b, 200);
    b.save_checkpoint(path);
  }
  DrqV2<float> resumed(warm);
  resumed.load_checkpoint(path);
  train(resumed, env_b, episode_b, obs_b, 200);
  check_identical(a, resumed);
  CHECK(a.critic_updates() == 300 + 301);
}

TEST_CASE("the residual-magnitude term has the gradient of lambda mean ||mask mu||^2 (central differences)", "[policy][drqv2]") {
  Rng rng(9);
  const Eigen::Index a = 3, b = 5;
  Eigen::MatrixXd mu(a, b);
  for (Eigen::Index k = 0; k < mu.size(); ++k) mu(k) = rng.uniform(-1, 1);
  const Eigen::Vector3d mask(1, 0, 1);
  const double lambda = 1.3;
  Eigen::MatrixXd d_mu = Eigen::MatrixXd::Constant(a, b, -0.5);  // accumulates onto what is there
  const double loss = residual_magnitude(mu, mask, lambda, d_mu);
  const auto value = [&](const Eigen::MatrixXd& m) {
    Eigen::MatrixXd scratch = Eigen::MatrixXd::Zero(a, b);
    return residual_magnitude(m, mask, lambda, scratch);
  };
  double expected = 0.0;
  for (Eigen::Index j = 0; j < b; ++j) expected += mu(0, j) * mu(0, j) + mu(2, j) * mu(2, j);
  CHECK(loss == Approx(lambda * expected / b));
  const double h = 1e-6;
  for (Eigen::Index k = 0; k < mu.size(); ++k) {
    Eigen::MatrixXd up = mu, down = mu;
    up(k) += h;
    down(k) -= h;
    CHECK(d_mu(k) + 0.5 == Approx((value(up) - value(down)) / (2 * h)).margin(1e-7));
  }
  CHECK((d_mu.row(1).array() == -0.5).all());  // the unmasked axis is left alone
}

TEST_CASE("with the residual-magnitude term a zero-initialised actor stays nearer zero", "[policy][drqv2][learning]") {
  const auto trained = [](double lambda) {
    DrqV2Config config = point_mass_config();
    config.updates_per_step = 4;
    config.zero_initial_actor = true;
    config.actor_residual_penalty = lambda;
    return trained_on_point_mass(config, 2000);
  };
  const auto magnitude = [](DrqV2<float>& agent) { return held_out_mean(agent, [](const Eigen::Vector2f& mu, bool) { return double(mu.norm()); }); };
  auto plain = trained(0.0), held = trained(50.0);
  const double plain_size = magnitude(*plain), held_size = magnitude(*held);
  INFO("mean |action|: " << plain_size << " plain, " << held_size << " with the term");
  CHECK(held_size < 0.5 * plain_size);
  CHECK(held->last_residual_loss() > 0.0);
  CHECK(plain->last_residual_loss() == 0.0);
}
