#pragma once
// A training run of HuDOR's online residual RL in a task session (hudor-train): its folder (run.json,
// train_log.csv, trajectories.csv, validation.csv, checkpoint.bin, best_checkpoint.bin and best.json,
// plots), opened new or resumed, and the episode loop with its validations (the policy's mean action
// on validation starts every validate_every learning episodes; the best of them is kept). After every episode the log rows are flushed and then the checkpoint is replaced
// atomically: a run killed at any instant resumes with --resume and ends with the same logs and
// checkpoint as a run never interrupted. SIGINT or SIGTERM (handle_stop_signals with safe points)
// stops the loop after the episode that is running, with everything consistent. With parallel
// environments (RunConfig::envs, hudor-train --envs) the episodes are played in rounds, one thread
// an environment (or one MPI actor rank, mpi_training.hpp), the checkpoint written after each
// round, and the threads' environments play the validations too: see train_in_rounds().

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <future>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "hudor/core/cleanup.hpp"
#include "hudor/core/files.hpp"
#include "hudor/core/random.hpp"
#include "hudor/core/status_line.hpp"
#include "hudor/core/worker_thread.hpp"
#include "hudor/experiment/error.hpp"
#include "hudor/experiment/gap_diagnostic.hpp"
#include "hudor/experiment/run_config.hpp"
#include "hudor/experiment/run_log.hpp"
#include "hudor/pipeline/checkpoint_selection.hpp"
#include "hudor/pipeline/trainer.hpp"
#include "hudor/experiment/task_session.hpp"

namespace hudor::experiment {

/// What a training run was asked to do.
struct TrainingRequest {
  std::filesystem::path out;  ///< the run folder
  RunConfig config;           ///< settings; the identity hashes are filled in by identify()
  int episodes = 60;          ///< train until the checkpoint holds this many
  bool resume = false;        ///< continue the run in out (its run.json must match)
  bool save_frames = false;   ///< the rendered frames of the logged episodes, under out/frames/
  bool quiet = false;         ///< the status line only for the last episode (progress.log has every episode)
  bool terminal = false;      ///< the progress stream is a terminal: the status line is redrawn in place
};

/// The files every run folder holds.
struct RunFiles {
  static constexpr const char* config = "run.json";
  static constexpr const char* checkpoint = "checkpoint.bin";
  static constexpr const char* best_checkpoint = "best_checkpoint.bin";  ///< the policy hudor-eval evaluates by default
  static constexpr const char* best = "best.json";                       ///< which episode best_checkpoint.bin is, and why
  static constexpr const char* log = "train_log.csv";
  static constexpr const char* trajectories = "trajectories.csv";
  static constexpr const char* validation = "validation.csv";
  static constexpr const char* progress = "progress.log";  ///< every progress line of the run, each episode's in full
};

/// Where a training run's progress goes: every line to the run's progress.log (appended; a new run
/// starts it anew); to the progress stream the messages (start, validations, refusals, the end)
/// and one status line: redrawn in place on a terminal, every 10th episode's appended elsewhere,
/// with quiet only the last episode's.
class RunProgress {
 public:
  RunProgress(std::ostream& out, const std::filesystem::path& file, bool terminal, bool quiet) : file_(file), status_(out, terminal, 10), quiet_(quiet) {}

  /// A line of its own (newline included), in the file and on the stream.
  void message(const std::string& line) {
    file_.append(line);
    status_.message(line);
  }
  /// An episode: its full line (newline included) in the file, its status line (none) on the stream.
  void episode(const std::string& full_line, const std::string& status, bool last) {
    file_.append(full_line);
    if (!quiet_ || last) status_.update(status, last);
  }

 private:
  AppendFile file_;
  StatusLine status_;
  bool quiet_;
};

/// The identity of what a session learns from: the demonstration's, task file's and robot's hashes.
template <class Env, class Judge>
void identify(RunConfig& config, const TaskSession<Env, Judge>& session) {
  const TaskSessionOptions& options = session.options();
  config.task = session.description().task;
  config.demo_hash = demonstration_hash(options.demo_dir, session.demonstration());
  config.task_hash = file_hash(session.task_file());
  config.robot_hash = file_hash(options.robot_urdf);
  config.demo_dir = options.demo_dir.string();
}

/// Prepares request.out for the run: creates it, removes temporaries that killed runs left, and
/// refuses (ExperimentError naming the file and the reason) a resume whose run.json is missing or
/// differs in a setting or identity, and a new run over a folder that holds a checkpoint. Writes
/// run.json. Returns whether a checkpoint is there to load.
inline bool open_run_folder(const TrainingRequest& request) {
  namespace fs = std::filesystem;
  const fs::path& out = request.out;
  create_folder<ExperimentError>(out, "--out");
  remove_stale_temporaries(out);
  const fs::path config_file = out / RunFiles::config, checkpoint = out / RunFiles::checkpoint;
  std::error_code ec;
  if (request.resume) {
    if (!fs::exists(config_file, ec))
      throw ExperimentError(config_file.string() + ": missing: there is no run to resume in " + out.string() + " (start it without --resume)");
    const RunConfig saved = RunConfig::read(config_file);
    if (saved.version < 2)
      throw ExperimentError(config_file.string() + ": field 'version' = 1: written before runs recorded their demonstration's hash, so " +
                            "resuming it cannot be checked; start a new run in another --out");
    if (const std::string d = saved.difference(request.config); !d.empty())
      throw ExperimentError(config_file.string() + ": the run to resume differs in " + d);
  } else if (fs::exists(checkpoint, ec)) {
    throw ExperimentError(checkpoint.string() + " exists: pass --resume to continue that run, or another --out");
  }
  request.config.write(config_file);
  return request.resume && fs::exists(checkpoint, ec);
}

/// The centroid of every frame's point estimates (px), occluded points at the tracker's estimates
/// as the reward scores them.
[[nodiscard]] inline std::vector<Eigen::Vector2d> centroids_px(const tracking::PointTracksf& tracks) {
  std::vector<Eigen::Vector2d> out;
  for (int t = 0; t < tracks.num_frames(); ++t) out.push_back(tracks.frame(t).rowwise().mean().cast<double>());
  return out;
}

/// The human's own success measure from a simulated demonstration's simulation.json, or nullopt
/// for a recorded demonstration (no such file). Throws ExperimentError for a malformed file.
[[nodiscard]] inline std::optional<double> simulated_human_measure(const std::filesystem::path& demo_dir) {
  const auto j = sim::simulation_truth(demo_dir);
  if (!j) return std::nullopt;
  if (!j->contains("measure") || !(*j)["measure"].is_number())
    throw ExperimentError((demo_dir / "simulation.json").string() + ": field 'measure' is missing or not a number");
  return (*j)["measure"].get<double>();
}

/// The seed a simulated demonstration was drawn from (simulation.json's 'seed'), or nullopt for a
/// recorded demonstration or one simulated before the seed was recorded. Throws ExperimentError
/// for a seed that is not an unsigned integer.
[[nodiscard]] inline std::optional<std::uint64_t> simulated_demo_seed(const std::filesystem::path& demo_dir) {
  const auto j = sim::simulation_truth(demo_dir);
  if (!j || !j->contains("seed")) return std::nullopt;
  if (!(*j)["seed"].is_number_unsigned())
    throw ExperimentError((demo_dir / "simulation.json").string() + ": field 'seed' = " + (*j)["seed"].dump() + " is not an unsigned integer");
  return (*j)["seed"].get<std::uint64_t>();
}

/// The run's base correction as fingertip corrections on the session's exploration mask (zero
/// without one; RunConfig::base_correction_m): what every episode of the run and its evaluation add
/// below the residual.
template <class Session>
[[nodiscard]] TipPositions<typename Session::Robot> base_correction(const Session& session, const RunConfig& config) {
  using Robot = typename Session::Robot;
  if (!config.base_correction_m) return TipPositions<Robot>::Zero();
  return masked_correction<Robot::num_tips>(*config.base_correction_m, session.exploration_mask());
}

/// What validation episode i of the policy after `episode` is called in messages.
[[nodiscard]] inline std::string validation_label(int i, int episode) {
  return "validation " + std::to_string(i) + " after episode " + std::to_string(episode);
}

/// Validation episode i (0-based) of the policy after `episode`: the policy's mean action from
/// dev start i (start_sets.hpp), with the run's base correction and object offset. The same
/// wherever it is played (this thread or an environment's): the mean action draws nothing.
template <class Session, class Policy>
[[nodiscard]] Episode<typename Session::Robot> play_validation_episode(Session& session, const RunConfig& config, int i, int episode, Policy* policy) {
  return session.run(session.sample_objects(dev_start(i)), policy, pipeline::ResidualMode::eval, config.spatial_offset,
                     validation_label(i, episode), base_correction(session, config));
}

/// Validation episode i's record, scored with the run's reward (on the learner's thread).
template <RobotModel Robot>
[[nodiscard]] ValidationEpisode validation_record(pipeline::ResidualTrainer<Robot::num_tips>& trainer, const Episode<Robot>& played, int i,
                                                  int episode) {
  ValidationEpisode v;
  v.start = i;
  v.seed = dev_start(i).seed;
  v.reward = trainer.score(played.rollout, validation_label(i, episode));
  v.success = played.result.success;
  v.measure = played.result.measure;
  return v;
}

/// The validation of the policy after `episode`, one episode after another in session: its mean
/// action from dev starts 0, 1, .. (start_sets.hpp), scored with the run's reward.
template <class Env, class Judge>
[[nodiscard]] std::vector<ValidationEpisode> validate(TaskSession<Env, Judge>& session, pipeline::ResidualTrainer<Env::Robot::num_tips>& trainer,
                                                      const RunConfig& config, int episode) {
  std::vector<ValidationEpisode> out;
  for (int i = 0; i < config.validate_episodes; ++i)
    out.push_back(validation_record(trainer, play_validation_episode(session, config, i, episode, &trainer.policy()), i, episode));
  return out;
}

/// Which policy of a run is kept (best_checkpoint.bin, best.json): the one at the end of the best
/// window of learning episodes by training reward, or, in a validated run, the one whose validation
/// scored the highest mean reward (pipeline/checkpoint_selection.hpp). Restored from the kept logs
/// of a resumed run.
class KeptPolicy {
 public:
  KeptPolicy(const RunConfig& config, const std::vector<double>& kept_rewards, const std::vector<ValidationMean>& kept_validations)
      : window_(config.explore_episodes, k_selection_window), config_(config) {
    for (std::size_t k = 0; k < kept_rewards.size(); ++k) window_.add(static_cast<int>(k) + 1, kept_rewards[k]);
    if (config.validate_every > 0) {
      validation_.emplace(config.explore_episodes, config.validate_every, config.validation_rule);
      for (const ValidationMean& m : kept_validations) validation_->add(m.episode, m.rewards);
    }
  }

  /// After learning episode `episode`: true when its policy is the one to keep now.
  bool after_episode(int episode, double reward) { return window_.add(episode, reward) && !validation_; }
  /// Whether the policy after `episode` is validated.
  [[nodiscard]] bool validation_due(int episode) const { return validation_ && validation_->due(episode); }
  /// The validations due after `episode` up to `last` (for the ETA).
  [[nodiscard]] int validations_between(int episode, int last) const { return validation_ ? validation_->due_between(episode, last) : 0; }
  /// After a validation: true when its policy is the one to keep now.
  bool after_validation(const ValidationMean& m) { return validation_->add(m.episode, m.rewards); }
  /// The kept policy's episode (0: none chosen yet; the run's last policy is kept at its end).
  [[nodiscard]] int best_episode() const { return validation_ ? validation_->best_episode() : window_.best_episode(); }
  /// best.json's account of the choice.
  [[nodiscard]] nlohmann::json selection() const {
    if (best_episode() == 0) return {{"selected_by", "last (no full window of learning episodes)"}, {"window", 0}, {"window_mean_reward", 0.0}};
    if (validation_)
      return {{"selected_by", config_.validation_rule == pipeline::ValidationRule::significant_gain
                                  ? "the highest mean reward of the policy's mean action on the validation starts, among the first validated policy and those beating it by a paired t test at 95 %"
                                  : "the highest mean reward of the policy's mean action on the validation starts"},
              {"window", 0}, {"validate_every", config_.validate_every}, {"validate_episodes", config_.validate_episodes},
              {"validation_rule", pipeline::validation_rule_name(config_.validation_rule)},
              {"validation_mean_reward", validation_->best_mean()}};
    return {{"selected_by", "the highest mean training reward over a window of learning episodes"}, {"window", window_.window()},
            {"window_mean_reward", window_.best_mean()}};
  }

 private:
  pipeline::RewardWindowSelector window_;
  std::optional<pipeline::ValidationSelector> validation_;
  RunConfig config_;
};

/// How a training run ended.
struct TrainingOutcome {
  int episodes_done = 0;
  int stopped_by_signal = 0;  ///< SIGINT/SIGTERM that stopped it at a safe point (0: it ran to the end)
};

/// The seed of the exploration streams of training episode `episode` (1-based) of the run with
/// seed `run_seed` when an actor of parallel environments plays it (RunConfig::envs > 1;
/// ResidualPolicy::act_as): the episode's own, so that no two episodes share their noise.
[[nodiscard]] constexpr std::uint64_t actor_stream_seed(std::uint64_t run_seed, int episode) {
  return splitmix64_mix(training_start_seed(run_seed, episode) ^ 0xA0761D6478BD642FULL);
}

/// The sessions of a training run's environments 1 .. envs - 1 (environment 0 is the caller's):
/// each made by make_session(i) on its own worker thread, where it plays and is destroyed (its
/// renderer's OSMesa context never changes threads). They are made one after another, and their
/// renderers made at once. MuJoCo's XML compiler and OSMesa are not thread-safe: the scene's
/// compilation and every GL call take a process-wide lock (sim/scene.hpp, sim/offscreen_renderer.hpp).
template <class Session>
class EnvironmentPool {
 public:
  template <class MakeSession>
  EnvironmentPool(int envs, MakeSession& make_session) {
    try {
      for (int i = 1; i < envs; ++i) {
        Slot& slot = *slots_.emplace_back(std::make_unique<Slot>());
        slot.thread.submit([&slot, &make_session, i] {
          slot.session.emplace(make_session(i));
          static_cast<void>(slot.session->safety().camera_frame());  // the renderer, made here
        }).get();
      }
    } catch (...) {
      release();
      throw;
    }
  }
  EnvironmentPool(const EnvironmentPool&) = delete;
  EnvironmentPool& operator=(const EnvironmentPool&) = delete;
  ~EnvironmentPool() { release(); }

  /// Runs play(session i) on environment i's thread (1 <= i < envs).
  template <class Play>
  [[nodiscard]] std::future<void> submit(int i, Play play) {
    Slot& slot = *slots_.at(static_cast<std::size_t>(i - 1));
    return slot.thread.submit([&slot, play = std::move(play)]() mutable { play(*slot.session); });
  }

 private:
  struct Slot {
    std::optional<Session> session;
    WorkerThread thread;  // after the session: joined before it is destroyed (empty by then)
  };
  void release() noexcept {
    for (auto& slot : slots_) {
      try {
        slot->thread.submit([s = slot.get()] { s->session.reset(); }).wait();
      } catch (...) {  // a session that cannot be destroyed on its thread is destroyed with its slot
      }
    }
  }
  std::vector<std::unique_ptr<Slot>> slots_;
};

/// An episode of a training round: its start, what the session played and the wall time it took.
template <RobotModel Robot>
struct PlayedEpisode {
  Start start;
  std::optional<Episode<Robot>> episode;
  double play_s = 0;
};

/// Training episode `episode` (1-based) of the run of config, played in session by policy (exploring)
/// from its train start (the demonstration's start with fixed_start): the same wherever it is played
/// (this thread, an environment's thread, an MPI actor rank).
template <class Session, class Policy>
[[nodiscard]] PlayedEpisode<typename Session::Robot> play_training_episode(Session& session, const RunConfig& config, int episode, Policy* policy) {
  PlayedEpisode<typename Session::Robot> p;
  const auto t0 = std::chrono::steady_clock::now();
  p.start = train_start(config.seed, episode);
  const auto objects = config.fixed_start ? session.demo_objects() : session.sample_objects(p.start);
  p.episode.emplace(session.run(objects, policy, pipeline::ResidualMode::explore, config.spatial_offset, "episode " + std::to_string(episode),
                                base_correction(session, config)));
  p.play_s = pipeline::seconds_since(t0);
  return p;
}

/// Whether training episode `episode` of a run of `episodes` is logged in full (trajectories.csv,
/// and its frames with --save-frames): the first, every 10th and the last.
[[nodiscard]] constexpr bool logged_in_full(int episode, int episodes) { return episode == 1 || episode % 10 == 0 || episode == episodes; }

/// What the actor of a round's episode plays as (ResidualPolicy::act_as): the episode, the learner's
/// global step it acts at and its exploration streams' seed (actor_stream_seed), and whether the
/// learner needs the episode's pixels (Image-OT's reward, or its frames saved); without them an
/// actor in another process sends only their number (mpi_training.hpp).
struct ActorAssignment {
  int episode = 0;
  std::int64_t step = 0;
  std::uint64_t stream_seed = 0;
  bool pixels = true;
};

/// The players of parallel rounds for train_in_rounds(): an object with
///   std::string parallelism() const         the start line's account ("2 environments in parallel")
///   void prepare(Session& session, const RunConfig& config, RunProgress& report)
///                                           before the first round (the sessions made, the actors met)
///   void play(Session& session, const RunConfig& config, const std::vector<ActorAssignment>& round,
///             std::vector<PlayedEpisode<Robot>>& played, std::vector<Policy>& actors,
///             const Policy& learner, RunProgress& report)
///                                           plays round[i] as actors[i] (act_as(learner) already
///                                           done), filling played[i] and leaving actors[i] holding
///                                           its episode; report takes what the run should say
///   std::vector<ValidationEpisode> validate(Session& session, const RunConfig& config,
///             ResidualTrainer& trainer, int episode)
///                                           validate()'s records of the policy after `episode`,
///                                           played wherever the player plays
/// This one plays environment 0 in the caller's session and environment i in make_session(i) on
/// its own thread (EnvironmentPool), the validations too.
template <class Session, class MakeSession>
class ThreadRoundPlayer {
 public:
  ThreadRoundPlayer(int envs, MakeSession& make_session) : envs_(envs), make_session_(make_session) {}
  [[nodiscard]] std::string parallelism() const { return std::to_string(envs_) + " environments in parallel"; }
  void prepare(Session& session, const RunConfig&, RunProgress&) {
    pool_.emplace(envs_, make_session_);
    static_cast<void>(session.safety().camera_frame());  // environment 0's renderer, before the others render
  }
  template <class Policy, class Played>
  void play(Session& session, const RunConfig& config, const std::vector<ActorAssignment>& round, std::vector<Played>& played,
            std::vector<Policy>& actors, const Policy&, RunProgress&) {
    on_environments(session, static_cast<int>(round.size()), [&](Session& s, int i) {
      const auto k = static_cast<std::size_t>(i);
      played[k] = play_training_episode(s, config, round[k].episode, &actors[k]);
    });
  }
  /// validate()'s records, its episodes played N at a time: validation episode i in environment
  /// i mod N, each environment's policy a copy of the learner's acting state (the mean action
  /// draws nothing, so each episode is the one validate() plays), scored in order on this thread.
  template <class Trainer>
  [[nodiscard]] std::vector<ValidationEpisode> validate(Session& session, const RunConfig& config, Trainer& trainer, int episode) {
    using Robot = typename Session::Robot;
    using Policy = std::remove_cvref_t<decltype(trainer.policy())>;
    std::vector<Policy> policies(static_cast<std::size_t>(envs_), Policy(Policy::actor_config(trainer.policy().config())));
    for (Policy& p : policies) p.act_as(trainer.policy(), trainer.policy().global_step(), 0);
    std::vector<ValidationEpisode> out;
    for (int first = 0; first < config.validate_episodes; first += envs_) {
      const int n = std::min(envs_, config.validate_episodes - first);
      std::vector<std::optional<Episode<Robot>>> played(static_cast<std::size_t>(n));
      on_environments(session, n, [&](Session& s, int k) {
        played[static_cast<std::size_t>(k)].emplace(play_validation_episode(s, config, first + k, episode, &policies[static_cast<std::size_t>(k)]));
      });
      for (int k = 0; k < n; ++k) out.push_back(validation_record(trainer, *played[static_cast<std::size_t>(k)], first + k, episode));
    }
    return out;
  }

 private:
  /// play(session of environment k, k) for k = 0 .. n-1 (n <= N): environment 0 here in the
  /// caller's session, environment k >= 1 on its own thread; once every one has ended, the first
  /// failure is rethrown.
  template <class Play>
  void on_environments(Session& session, int n, Play play) {
    std::vector<std::future<void>> running;
    for (int k = 1; k < n; ++k) running.push_back(pool_->submit(k, [&play, k](Session& s) { play(s, k); }));
    std::exception_ptr failure;  // the first episode's that failed, once every episode has ended
    try {
      play(session, 0);
    } catch (...) {
      failure = std::current_exception();
    }
    for (auto& r : running) {
      try {
        r.get();
      } catch (...) {
        if (!failure) failure = std::current_exception();
      }
    }
    if (failure) std::rethrow_exception(failure);
  }

 private:
  int envs_;
  MakeSession& make_session_;
  std::optional<EnvironmentPool<Session>> pool_;
};

/// Trains in session until the checkpoint holds request.episodes episodes (or a stop signal),
/// writing the run folder; progress lines go to progress. Plots are drawn when the run is complete.
///
/// With config.envs = N > 1 the episodes are played in rounds of N by `player` (ThreadRoundPlayer:
/// N environments on N threads; mpi_training.hpp: N actor ranks). Round r plays episodes
/// rN + 1 .. rN + N, each from its own train_start, all from the policy at the round's start: the
/// actor of episode rN + 1 + i acts as the learner would at its global step after i more episodes
/// (ResidualPolicy::act_as) with the episode's own exploration streams (actor_stream_seed). After
/// the round the learner takes the episodes in order (one log row and progress line each, the
/// learner's updates of each), and the checkpoint is written: a run is the same for a seed and N,
/// whoever plays the episodes, and one stopped at a round's end and resumed repeats the run never
/// stopped (a kill too: the checkpoint is always a round's end). A last round cut short by
/// request.episodes (not a multiple of N) is played as it is: extending that run later differs from
/// a run asked for more episodes at once. N = 1 is the learner itself playing one episode after
/// another (player unused). The stop signal is honoured between rounds.
template <class Env, class Judge, class Player>
TrainingOutcome train_in_rounds(TaskSession<Env, Judge>& session, const TrainingRequest& request, std::ostream& progress, Player& player) {
  using Robot = typename Env::Robot;
  using Clock = std::chrono::steady_clock;
  namespace fs = std::filesystem;
  namespace pl = pipeline;
  const RunConfig& config = request.config;
  const fs::path& out = request.out;
  const int envs = config.envs;
  if (envs < 1 || envs > SizeBounds::envs)
    throw ExperimentError("train: envs = " + std::to_string(envs) + " is not in [1, " + std::to_string(SizeBounds::envs) + "]");
  const std::optional<double> human_measure = simulated_human_measure(config.demo_dir);  // the plots' input, read before the work
  const bool has_checkpoint = open_run_folder(request);
  pl::ResidualTrainer<Robot::num_tips> trainer(policy_config<Robot::num_tips>(session.description(), session.exploration_mask(), config, session.steps() - 1),
                              pl::EpisodeRewarder(config.reward, session.human_reference(), session.reward_settings()));
  trainer.set_identity({config.task, config.demo_hash, config.robot_hash});
  if (has_checkpoint) trainer.load_checkpoint(out / RunFiles::checkpoint);
  const int done = trainer.episodes_done();
  TrainingLog log(out / RunFiles::log, done, request.resume);
  if (!request.resume) {
    std::error_code ec;
    std::filesystem::remove(out / RunFiles::progress, ec);  // a new run's progress.log starts empty
  }
  RunProgress report(progress, out / RunFiles::progress, request.terminal, request.quiet);
  std::vector<bool> recent = log.kept_successes();  // the successes of the status line's last 25 episodes
  constexpr std::size_t k_status_window = 25;
  const bool validated = config.validate_every > 0;
  std::optional<ValidationLog> validation_log;
  if (validated) validation_log.emplace(out / RunFiles::validation, done, request.resume, config.validate_episodes);
  KeptPolicy kept(config, log.kept_rewards(), validated ? validation_log->kept_means() : std::vector<ValidationMean>{});
  TrajectoryLog trajectories(out / RunFiles::trajectories, done, request.resume, session.human_centroids_px());
  const std::string name = config.task + "/" + method_name(config);
  const std::string unit = session.description().success_unit;
  {
    std::ostringstream line;
    line << "hudor-train [" << name << "]: " << session.steps() << " steps an episode, " << session.human_reference().tracks.num_points()
         << " tracked points, ";
    if (done < request.episodes)
      line << "episodes " << done + 1 << ".." << request.episodes << " (" << config.explore_episodes << " exploring), "
           << (envs > 1 ? player.parallelism() + ", " : std::string()) << "-> " << out.string() << "\n";
    else
      line << "the run in " << out.string() << " already holds " << done << " episodes (--episodes " << request.episodes << "): nothing to train\n";
    report.message(line.str());
  }

  // The parallel rounds' actors (none for N = 1).
  using Policy = typename pl::ResidualTrainer<Robot::num_tips>::Policy;
  std::vector<Policy> actors;
  if (envs > 1 && done < request.episodes) {
    player.prepare(session, config, report);
    actors.assign(static_cast<std::size_t>(envs), Policy(Policy::actor_config(trainer.policy().config())));
  }
  const std::int64_t decisions_per_episode = policy::decisions_in(session.steps() - 1, trainer.policy().config().action_repeat);

  TrainingOutcome outcome;
  const auto start = Clock::now();
  double validation_s = 0;      // wall time in validation episodes since the start
  int validation_episodes = 0;  // and their number
  for (int first = done + 1; first <= request.episodes && !stop_requested();) {
    // The round: up to the next multiple of N (rounds are counted from episode 1, so a run resumed
    // at a round's end plays the rounds of the run never stopped).
    const int last = std::min(request.episodes, (first - 1) / envs * envs + envs);
    std::vector<PlayedEpisode<Robot>> round(static_cast<std::size_t>(last - first + 1));
    if (envs == 1) {
      round[0] = play_training_episode(session, config, first, &trainer.policy());
    } else {
      std::vector<ActorAssignment> assignments;
      for (std::size_t i = 0; i < round.size(); ++i) {
        const int episode = first + static_cast<int>(i);
        const ActorAssignment a{episode, trainer.policy().global_step() + static_cast<std::int64_t>(i) * decisions_per_episode,
                                actor_stream_seed(config.seed, episode),
                                config.reward == pl::RewardKind::image_ot || (request.save_frames && logged_in_full(episode, request.episodes))};
        actors[i].act_as(trainer.policy(), a.step, a.stream_seed);
        assignments.push_back(a);
      }
      player.play(session, config, assignments, round, actors, trainer.policy(), report);
    }
    for (int episode = first; episode <= last; ++episode) {
      PlayedEpisode<Robot>& p = round[static_cast<std::size_t>(episode - first)];
      const Episode<Robot>& result = *p.episode;
      const std::string what = "episode " + std::to_string(episode);
      if (!result.rollout.refusals.empty())
        report.message("hudor-train [" + name + "] " + what + ": the safety layer refused " + std::to_string(result.rollout.refusals.size()) +
                       " commands; the first: " + result.rollout.refusals.front() + "\n");
      const auto t0 = Clock::now();
      if (envs > 1) trainer.policy().adopt_episode(actors[static_cast<std::size_t>(episode - first)]);
      pl::EpisodeSummary s = trainer.learn(result.rollout, result.result.success, result.result.measure, what);
      s.episode_s = p.play_s + pl::seconds_since(t0);
      log.append(s, config.fixed_start ? 0 : p.start.seed);
      const bool selected = logged_in_full(episode, request.episodes);
      if (selected) trajectories.add(episode, centroids_px(result.rollout.tracks), session.true_object_px(result));
      if (selected && request.save_frames) {
        const fs::path dir = out / "frames" / ("episode_" + std::to_string(episode));
        create_folder<ExperimentError>(dir, "frames");
        for (std::size_t k = 0; k < result.rollout.frames.size(); ++k)
          write_atomically<ExperimentError>(dir / retarget::image_frame_name(static_cast<int>(k), ".png"), [&](const fs::path& tmp) {
            if (!cv::imwrite(tmp.string(), result.rollout.frames[k])) throw ExperimentError(tmp.string() + ": cannot write the frame");
          });
      }
      // The kept policy before the checkpoint: a kill in between replays this episode.
      if (kept.after_episode(episode, s.reward)) {
        trainer.save_checkpoint(out / RunFiles::best_checkpoint);
        write_best(out / RunFiles::best, kept.best_episode(), kept.selection());
      }
      if (kept.validation_due(episode)) {
        const auto v0 = Clock::now();
        const std::vector<ValidationEpisode> episodes = envs > 1 ? player.validate(session, config, trainer, episode) : validate(session, trainer, config, episode);
        validation_s += pl::seconds_since(v0);
        validation_episodes += static_cast<int>(episodes.size());
        const ValidationMean m = validation_mean(episode, episodes);
        validation_log->append(episode, episodes);
        const bool best = kept.after_validation(m);
        if (best) {
          trainer.save_checkpoint(out / RunFiles::best_checkpoint);
          write_best(out / RunFiles::best, kept.best_episode(), kept.selection());
        }
        std::ostringstream line;
        line << "hudor-train [" << name << "] validation after episode " << episode << ": mean reward " << std::fixed << std::setprecision(3)
             << m.mean_reward << (best ? " (the best so far: kept)" : "") << ", " << m.successes << "/" << m.episodes << " succeeded\n";
        report.message(line.str());
      }
      // The safe point at the round's end: logs and checkpoint agree (a resume drops the log rows
      // of a round whose checkpoint was not written).
      if (episode == last) trainer.save_checkpoint(out / RunFiles::checkpoint);
      // The ETA: the training episodes left at this run's pace, and the validation episodes left at theirs.
      const double per_episode = (pl::seconds_since(start) - validation_s) / (episode - done);
      const double per_validation_episode = validation_episodes > 0 ? validation_s / validation_episodes : per_episode;
      const double remaining_s = per_episode * (request.episodes - episode) +
                                 per_validation_episode * config.validate_episodes * kept.validations_between(episode, request.episodes);
      recent.push_back(s.success);
      const std::size_t window = std::min(recent.size(), k_status_window);
      const auto successes = std::count(recent.end() - static_cast<std::ptrdiff_t>(window), recent.end(), true);
      const std::string eta = pl::format_duration(remaining_s);
      std::ostringstream full, status;
      full << "hudor-train [" << name << "] episode " << episode << "/" << request.episodes << "  reward " << std::fixed << std::setprecision(3)
           << s.reward << "  " << (s.success ? "success" : "failure") << " (" << std::setprecision(2) << s.measure << " " << unit << ")  "
           << std::setprecision(2) << s.episode_s << " s/episode (physics " << s.times.physics_s << ", render " << s.times.render_s
           << ", tracking " << s.times.tracking_s << ", reward " << s.reward_s << ", learning " << s.learning_s << ")  ETA " << eta << "\n";
      status << "hudor-train [" << name << "] episode " << episode << "/" << request.episodes << "  success " << successes << " of the last "
             << window << "  reward " << std::fixed << std::setprecision(3) << s.reward << "  ETA " << eta;
      report.episode(full.str(), status.str(), episode == request.episodes);
    }
    first = last + 1;
  }
  outcome.episodes_done = trainer.episodes_done();
  if (outcome.episodes_done > done) {
    const double wall_s = pl::seconds_since(start);
    std::ostringstream line;
    line << "hudor-train [" << name << "]: " << outcome.episodes_done - done << " episodes in " << std::fixed << std::setprecision(1) << wall_s
         << " s (" << std::setprecision(3) << (outcome.episodes_done - done) / wall_s << " episodes/s with "
         << (envs == 1 ? std::string("1 environment") : player.parallelism()) << (validation_episodes > 0 ? ", validations included" : "") << ")\n";
    report.message(line.str());
  }
  outcome.stopped_by_signal = outcome.episodes_done < request.episodes ? stop_signal() : 0;
  if (outcome.stopped_by_signal == 0) {
    if (kept.best_episode() == 0) {  // nothing selected: the last policy is the one kept
      trainer.save_checkpoint(out / RunFiles::best_checkpoint);
      write_best(out / RunFiles::best, trainer.episodes_done(), kept.selection());
    }
    write_training_plots(out, name, unit, human_measure);
  }
  return outcome;
}

/// train_in_rounds() with config.envs environments: environment 0 in session (this thread) and
/// environment i in make_session(i) (a callable int -> TaskSession of the same task, each with its
/// own scene folder) on its own thread.
template <class Env, class Judge, class MakeSession>
TrainingOutcome train(TaskSession<Env, Judge>& session, const TrainingRequest& request, std::ostream& progress, MakeSession&& make_session) {
  ThreadRoundPlayer<TaskSession<Env, Judge>, std::remove_reference_t<MakeSession>> player(request.config.envs, make_session);
  return train_in_rounds(session, request, progress, player);
}

/// train() with one environment: config.envs must be 1.
template <class Env, class Judge>
TrainingOutcome train(TaskSession<Env, Judge>& session, const TrainingRequest& request, std::ostream& progress) {
  if (request.config.envs != 1)
    throw ExperimentError("train: envs = " + std::to_string(request.config.envs) + " needs a way to make the other environments' sessions");
  return train(session, request, progress, [](int) -> TaskSession<Env, Judge> { throw ExperimentError("train: no other environments"); });
}

}  // namespace hudor::experiment
