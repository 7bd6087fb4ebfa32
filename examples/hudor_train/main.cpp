// hudor-train --demo DIR --out DIR [--reward hudor|point_ot|image_ot] [--policy per_step|held] [--episodes N]
//             [--explore-episodes E] [--updates-per-step K] [--episode-end bootstrap|terminal] [--actor-smoothness W] [--critic-warmup N] [--residual-penalty W]
//             [--exploration-noise per_axis|shared]
//             [--validate-every N] [--validate-episodes M] [--validation-rule highest_mean|significant_gain] [--base-correction GAP_JSON]
//             [--seed S] [--envs N | --mpi [--mpi-timeout S]] [--resume] [--no-offset] [--fixed-start]
//             [--grid G] [--tasks DIR] [--robot URDF] [--save-frames] [--quiet]
//             [--env sim|ros] [--calibration FILE] [--operator prompt|topic] [--operator-timeout S]
// Online residual RL from one human demonstration, in the task's MuJoCo scene (--env sim) or on the
// robot through the ROS bridge (--env ros: the JACO + Allegro's drivers, or hudor-sim-robot; the
// operator judges each episode and resets the scene, docs/real_robot.md), the same loop on both: each
// episode replays the retargeted fingertip trajectory plus the policy's residual, tracks the
// object in the rendered frames, scores it against the human video with the chosen reward, and
// updates the policy. Writes to --out: run.json (the settings and the demonstration's hash),
// train_log.csv (one row an episode), checkpoint.bin (after every episode; --resume continues from
// it, also after a kill), best_checkpoint.bin and best.json (the policy at the end of the
// k_selection_window learning episodes with the highest mean training reward, or with
// --validate-every N the validated policy with the highest mean reward: at the exploring episodes'
// end and every N learning episodes after, the policy's mean action plays M validation starts, default 10, never the evaluation's, logged in
// validation.csv; what hudor-eval evaluates by default; --validation-rule significant_gain keeps a later
// policy only where a paired t test at 95 % puts its rewards above the first validated policy's,
// pipeline::ValidationRule), trajectories.csv (the object's image trajectory of the human and of
// selected episodes) and reward.png, measure.png, trajectory.png. SIGINT/SIGTERM stop it after the
// running episode (exit status 130/143); docs/reliability.md says what it promises.
// --policy held learns the variant <reward>_held (one correction per axis shared by the fingertips, held
// through the episode; experiment::PolicyVariant) instead of the paper's per-step residual.
// --updates-per-step and --episode-end default to the held variant's (16, terminal), then to the task
// file's 'training' section where it has one.
// --base-correction RUNS/constant/gap.json (hudor-gap --starts N --out, on this demonstration): every
// episode, and hudor-eval's of the run, adds the grid's correction with the highest HuDOR reward (the
// constant method's) below the residual, which then corrects the replay plus that constant
// (run.json 'base_correction_m'; docs/sim_tasks_gap.md, deviation 21).
// --actor-smoothness W weighs the actor's temporal smoothness term (policy::DrqV2Config::actor_smoothness).
// --critic-warmup N runs N critic-only updates on the exploring episodes before the actor's first
// update (policy::DrqV2Config::critic_warmup_updates). --residual-penalty W weighs the actor's
// residual-magnitude term (policy::DrqV2Config::actor_residual_penalty).
// --exploration-noise shared: the exploring episodes shift the explored fingertips together, one OU
// process per axis (policy::ResidualPolicyConfig::shared_exploration); per_axis is the reference's.
// --envs N plays N environments in parallel, one thread each, in rounds of N episodes from the same
// policy, learnt from in episode order (experiment::train; run.json 'envs'); default 1.
// --mpi: under `mpirun -np P` (P >= 3), rank 0 learns and ranks 1 .. P-1 are actors, one episode
// each a round: the run of --envs P-1, on as many machines as mpirun spreads the ranks over
// (experiment/mpi_training.hpp, docs/scaling.md). --mpi-timeout S (default 300): an actor silent
// this long after its work is lost (the learner plays its episodes; start mpirun with
// --enable-recovery so that a dead rank does not end the job); the learner waits three times as
// long for the actors' hellos, and an actor that hears nothing from the learner that long stops.
// Progress: one status line (episode, successes of the last 25, reward, ETA), redrawn in place when
// stderr is a terminal, every 10th episode's appended otherwise, with --quiet only the last; each
// episode's full line (timings included) and every message in --out's progress.log.

#include <unistd.h>

#include <filesystem>
#include <iostream>
#include <optional>
#include <string>

#include "hudor/core/cleanup.hpp"
#include "hudor/core/files.hpp"
#include "hudor/core/app_main.hpp"
#include "hudor/experiment/session_options.hpp"
#include "hudor/experiment/sim_session.hpp"
#include "hudor/experiment/training.hpp"
#ifdef HUDOR_WITH_MPI
#include "hudor/experiment/mpi_training.hpp"
#endif
#include "hudor/robots/jaco_allegro.hpp"
#include "hudor/robots/hand_traits.hpp"
#if HUDOR_WITH_ROS
#include "hudor/experiment/ros_session.hpp"
#endif

namespace {

using Robot = hudor::robots::JacoAllegro;
namespace ex = hudor::experiment;

constexpr const char* k_usage =
    "usage: hudor-train --demo DIR --out DIR [--reward hudor|point_ot|image_ot] [--policy per_step|held] [--episodes N] [--explore-episodes E] [--updates-per-step K] [--episode-end bootstrap|terminal]"
    " [--actor-smoothness W] [--critic-warmup N] [--residual-penalty W] [--exploration-noise per_axis|shared] [--validate-every N] [--validate-episodes M] [--validation-rule highest_mean|significant_gain] [--base-correction GAP_JSON] [--seed S] [--envs N | --mpi [--mpi-timeout S]] [--resume] [--no-offset] [--fixed-start] [--grid G] [--tasks DIR] [--robot URDF] [--save-frames] [--quiet]"
    " [--env sim|ros] [--calibration FILE] [--operator prompt|topic] [--operator-timeout S]";

int run(int argc, char** argv) {
  const hudor::Arguments args(argc, argv,
                           {"--demo", "--out", "--reward", "--policy", "--episodes", "--explore-episodes", "--updates-per-step", "--episode-end", "--actor-smoothness", "--critic-warmup", "--residual-penalty", "--exploration-noise", "--validate-every", "--validation-rule",
                            "--validate-episodes", "--seed", "--envs", "--grid", "--base-correction",
                            "--tasks", "--robot", "--mpi-timeout", "--env", "--calibration", "--operator", "--operator-timeout"},
                           {"--resume", "--no-offset", "--fixed-start", "--quiet", "--save-frames", "--mpi"});
  const bool mpi_run = args.has("--mpi");
  const std::string environment = args.choice("--env", "sim", {"sim", "ros"});
  if (environment == "ros" && (mpi_run || args.has("--envs")))
    throw hudor::ArgumentError("--env ros: one robot, one environment; --envs and --mpi are for the simulator");
  if (environment == "sim")
    for (const char* option : {"--calibration", "--operator", "--operator-timeout"})
      if (args.has(option)) throw hudor::ArgumentError(std::string("option ") + option + ": only with --env ros");
  if (mpi_run && args.has("--envs")) throw hudor::ArgumentError("--envs and --mpi: the actors of an MPI run are its ranks (mpirun -np P: P - 1 actors); give one of them");
  if (!mpi_run && args.has("--mpi-timeout")) throw hudor::ArgumentError("option --mpi-timeout: only with --mpi");
#ifdef HUDOR_WITH_MPI
  std::optional<ex::MpiProcess> mpi;
  std::optional<ex::MpiRoundPlayer> player;  // rank 0's: made first, it tells the actors to stop however the learner ends
  ex::MpiOptions mpi_options;
  if (mpi_run) {
    mpi_options.timeout_s = args.positive("--mpi-timeout", mpi_options.timeout_s);
    mpi.emplace();
    if (mpi->size() < 3)
      throw hudor::ArgumentError("--mpi: " + std::to_string(mpi->size()) + " rank" + (mpi->size() == 1 ? "" : "s") +
                                 ": needs at least 3 (the learner and two actors: mpirun -np P with P >= 3); with one actor, run without --mpi");
    if (mpi->rank() == 0) player.emplace(*mpi, mpi_options);
  }
  // The status the process ends with, also if MPI_Finalize hangs after a rank died.
  const auto finish = [&mpi](int status) {
    if (mpi) mpi->set_exit_status(status);
    return status;
  };
#else
  if (mpi_run) throw hudor::ArgumentError("--mpi: this hudor-train was built without MPI (install libopenmpi-dev and openmpi-bin, configure again)");
  const auto finish = [](int status) { return status; };
#endif
  ex::TrainingRequest request;
  request.out = args.required("--out");
  request.config.reward = hudor::pipeline::parse_reward_kind(args.text("--reward", "hudor"));
  request.config.policy = *ex::parse_policy_variant(args.choice("--policy", "per_step", {"per_step", "held"}));
  request.config.seed = args.unsigned_integer("--seed", 0);
  request.config.explore_episodes = args.integer("--explore-episodes", 10, 0, hudor::SizeBounds::episodes);
  request.config.updates_per_step = args.integer("--updates-per-step", request.config.updates_per_step, 1, 64);
  const std::string episode_end = args.text("--episode-end", request.config.terminal_episode_end ? "terminal" : "bootstrap");
  const std::optional<bool> terminal = ex::parse_terminal_episode_end(episode_end);
  if (!terminal) throw hudor::ArgumentError("option --episode-end: '" + episode_end + "' is neither bootstrap nor terminal");
  request.config.terminal_episode_end = *terminal;
  request.config.actor_smoothness = args.non_negative("--actor-smoothness", request.config.actor_smoothness);
  request.config.critic_warmup_updates = args.integer("--critic-warmup", request.config.critic_warmup_updates, 0, 1000000);
  request.config.residual_penalty = args.non_negative("--residual-penalty", request.config.residual_penalty);
  request.config.shared_exploration =
      *ex::parse_exploration_noise(args.choice("--exploration-noise", ex::exploration_noise_name(request.config.shared_exploration), {"per_axis", "shared"}));
  request.config.validate_every = args.integer("--validate-every", request.config.validate_every, 0, hudor::SizeBounds::episodes);
  request.config.validate_episodes = args.integer("--validate-episodes", request.config.validate_episodes, 1, hudor::SizeBounds::configs);
  request.config.validation_rule = *hudor::pipeline::parse_validation_rule(
      args.choice("--validation-rule", hudor::pipeline::validation_rule_name(request.config.validation_rule), {"highest_mean", "significant_gain"}));
  request.config.envs = args.integer("--envs", 1, 1, hudor::SizeBounds::envs);
#ifdef HUDOR_WITH_MPI
  if (mpi) {
    if (mpi->size() - 1 > hudor::SizeBounds::envs)
      throw hudor::ArgumentError("--mpi: " + std::to_string(mpi->size() - 1) + " actors, more than " + std::to_string(hudor::SizeBounds::envs));
    request.config.envs = mpi->size() - 1;
  }
#endif
  request.config.spatial_offset = !args.has("--no-offset");
  request.config.fixed_start = args.has("--fixed-start");
  request.episodes = args.integer("--episodes", 60, 1, hudor::SizeBounds::episodes);
  request.resume = args.has("--resume");
  request.quiet = args.has("--quiet");
  request.terminal = hudor::is_terminal(STDERR_FILENO);
  request.save_frames = args.has("--save-frames");
  request.config.environment = environment;
  // The settings a session decides: the task file's training defaults and the run's identity.
  const auto settle = [&](const auto& session) {
    ex::apply_task_training_defaults(request.config, session.description(), args.has("--updates-per-step"), args.has("--episode-end"));
    ex::identify(request.config, session);
    if (args.has("--base-correction")) {  // checked against the demonstration's hash and the task
      const ex::ConstantCorrection base = ex::read_constant_correction(args.required("--base-correction"), request.config.task, request.config.demo_hash);
      request.config.base_correction_m = base.correction_m;
      request.config.base_correction_episodes = base.episodes;
    }
  };
#ifdef HUDOR_WITH_MPI
  if (mpi && mpi->rank() > 0) {  // an actor: its own session, no run folder
    const hudor::ScratchDirectory scratch("hudor-train-actor");
    const ex::TaskSessionOptions options = ex::session_options(args, HUDOR_SOURCE_DIR, scratch.path());
    request.config.grid_size = options.grid_size;
    auto session = ex::make_sim_session<Robot>(options);
    settle(session);
    static_cast<void>(ex::serve_actor(session, request.config, *mpi, mpi_options));
    return finish(hudor::ExitStatus::ok);
  }
#endif
  hudor::check_creatable_folder<ex::ExperimentError>(request.out, "--out");  // before the session's work

  const hudor::ScratchDirectory scratch("hudor-train");
  const ex::TaskSessionOptions options = ex::session_options(args, HUDOR_SOURCE_DIR, scratch.path());
  hudor::check_output_not_input<ex::ExperimentError>(request.out, "--out", options.demo_dir, "--demo");
  const hudor::FolderLock lock(request.out, "--out");  // one writer per run folder, for the whole run
  request.config.grid_size = options.grid_size;
  // The run's last line (its status), once the session settled the task's name.
  const auto report = [&](const ex::TrainingOutcome& outcome) {
    const std::string name = request.config.task + "/" + ex::method_name(request.config);
    if (outcome.stopped_by_signal != 0) {
      std::cerr << "hudor-train: " << name << ": stopped by signal " << outcome.stopped_by_signal << " after episode " << outcome.episodes_done
                << "; checkpoint and logs are consistent, --resume continues\n";
      return finish(hudor::ExitStatus::stopped(outcome.stopped_by_signal));
    }
    std::cout << "hudor-train: " << name << ": " << outcome.episodes_done << " episodes -> " << (request.out / ex::RunFiles::checkpoint).string()
              << ", " << (request.out / ex::RunFiles::log).string() << ", plots " << (request.out / "reward.png").string() << "\n";
    return finish(hudor::ExitStatus::ok);
  };
  if (environment == "ros") {
#if HUDOR_WITH_ROS
    auto session = ex::make_ros_session<Robot>(options, ex::robot_session_options(args));
    settle(session);
    return report(ex::train(session, request, std::cerr));
#else
    throw hudor::ArgumentError("--env ros: this build has no ROS bridge (hudor::ros: ROS 1 was not found, scripts/deps.sh)");
#endif
  }
  auto session = ex::make_sim_session<Robot>(options);
  settle(session);
  // Environment i > 0 of --envs: a session of its own, its scene compiled in its own folder.
  const auto make_session = [&](int i) {
    ex::TaskSessionOptions own = options;
    own.scene_dir = scratch.path() / ("scene_" + std::to_string(i));
    return ex::make_sim_session<Robot>(own);
  };
#ifdef HUDOR_WITH_MPI
  const ex::TrainingOutcome outcome = player ? ex::train_mpi(session, request, std::cerr, *player) : ex::train(session, request, std::cerr, make_session);
  if (player && !request.quiet) std::cerr << player->traffic_line();
#else
  const ex::TrainingOutcome outcome = ex::train(session, request, std::cerr, make_session);
#endif
  return report(outcome);
}

}  // namespace

int main(int argc, char** argv) { return hudor::run_main("hudor-train", k_usage, argc, argv, run, hudor::Signals::stop_at_safe_point); }
