#pragma once
// Training on MPI ranks (hudor::mpi, Debian's OpenMPI; `mpirun -np P hudor-train --mpi ...`):
// rank 0 is the learner, ranks 1 .. P-1 are actors, each with its own task session. The run is
// train_in_rounds() with N = P - 1: every round the learner sends each actor its episode (the
// episode's number, the global step and exploration seed it acts at, and the policy's actor
// weights and observation statistics: the weights go out once a round, after the round's
// updates), the actors play them at once, and each sends back its whole episode (frames, point
// tracks, observations, the judge's result; the frames' pixels only when the learner needs them:
// Image-OT's reward, --save-frames; experiment/episode_message.hpp), which the learner
// takes in episode order as it takes the threads' episodes. A run on P ranks is therefore the same
// as `hudor-train --envs P-1` for its seed, file for file (tested), and resumes from its checkpoint
// like any run.
//
// An actor that sends nothing for MpiOptions::timeout_s after its work was sent (it died, its node
// went away) is lost: the learner says so, plays that episode itself from the same state (so the
// run stays the same) and plays that actor's episodes from then on. mpirun ends the whole job when
// a rank dies unless it is started with --enable-recovery (OpenMPI 4), which lets the learner go on.
// An actor that fails with an error sends it, and the learner stops with it. An actor that hears
// nothing from the learner for three times timeout_s stops with an error. Messages are point to point
// (MPI_Isend / MPI_Iprobe polled against a deadline), never collectives, so that no rank waits
// forever on a dead one.

#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <condition_variable>
#include <cstdlib>
#include <cstdint>
#include <iostream>
#include <list>
#include <memory>
#include <mutex>
#include <iomanip>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "hudor/experiment/episode_message.hpp"
#include "hudor/experiment/error.hpp"
#include "hudor/experiment/training.hpp"
#include "hudor/policy/checkpoint.hpp"

namespace hudor::experiment {

/// MPI for this process: MPI_Init on construction (errors returned, not fatal), MPI_Finalize on
/// destruction. One per process. After a rank died, OpenMPI 4's MPI_Finalize may wait for it for
/// ever (measured on loopback: about one run in ten); the destructor then gives it
/// k_finalize_timeout_s and ends the process with the exit status set_exit_status() gave (1 if
/// none), saying so: by then the run's files are written.
class MpiProcess {
 public:
  MpiProcess() {
    int initialised = 0;
    MPI_Initialized(&initialised);
    if (initialised) throw ExperimentError("MPI is already initialised in this process");
    if (MPI_Init(nullptr, nullptr) != MPI_SUCCESS) throw ExperimentError("MPI_Init failed");
    MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  MpiProcess(const MpiProcess&) = delete;
  MpiProcess& operator=(const MpiProcess&) = delete;
  ~MpiProcess() {
    std::mutex mutex;
    std::condition_variable finalized;
    bool done = false;
    std::thread watchdog([&] {
      std::unique_lock lock(mutex);
      if (finalized.wait_for(lock, std::chrono::duration<double>(k_finalize_timeout_s), [&] { return done; })) return;
      std::cerr << "hudor: MPI_Finalize has not returned in " << k_finalize_timeout_s
                << " s (an MPI rank died and OpenMPI waits for it); everything is written, exiting\n"
                << std::flush;
      std::_Exit(exit_status_);
    });
    MPI_Finalize();
    {
      const std::lock_guard lock(mutex);
      done = true;
    }
    finalized.notify_one();
    watchdog.join();
  }
  static constexpr double k_finalize_timeout_s = 20;

  /// The status the process ends with if MPI_Finalize hangs (see above).
  void set_exit_status(int status) { exit_status_ = status; }

  [[nodiscard]] int rank() const { return rank_; }
  [[nodiscard]] int size() const { return size_; }

  /// A message received: who sent it, its tag and its bytes.
  struct Message {
    int source = 0;
    int tag = 0;
    std::string payload;
  };

  /// Sends payload to rank `to` with `tag`, waiting until MPI has taken it or until timeout_s;
  /// returns false on the timeout (the send stays pending until MPI_Finalize: its receiver is gone).
  /// Throws ExperimentError for an MPI error.
  bool send(int to, int tag, std::string payload, double timeout_s) {
    if (payload.size() > static_cast<std::size_t>(INT_MAX))
      throw ExperimentError("MPI message of " + std::to_string(payload.size()) + " bytes to rank " + std::to_string(to) + ": more than MPI's int count");
    auto p = std::make_unique<Pending>();
    p->payload = std::move(payload);
    check(MPI_Isend(p->payload.data(), static_cast<int>(p->payload.size()), MPI_BYTE, to, tag, MPI_COMM_WORLD, &p->request), "MPI_Isend to rank " + std::to_string(to));
    const auto deadline = Clock::now() + seconds(timeout_s);
    for (;;) {
      int done = 0;
      check(MPI_Test(&p->request, &done, MPI_STATUS_IGNORE), "MPI_Test of a send to rank " + std::to_string(to));
      if (done) return true;
      if (Clock::now() >= deadline) {
        pending_.push_back(std::move(p));
        return false;
      }
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  }

  /// The next message from `from` (MPI_ANY_SOURCE: any rank) of any tag, or nullopt when none
  /// arrives before `deadline`. Throws ExperimentError for an MPI error.
  std::optional<Message> receive(int from, std::chrono::steady_clock::time_point deadline) {
    for (;;) {
      int arrived = 0;
      MPI_Status status;
      check(MPI_Iprobe(from, MPI_ANY_TAG, MPI_COMM_WORLD, &arrived, &status), "MPI_Iprobe");
      if (arrived) {
        int count = 0;
        check(MPI_Get_count(&status, MPI_BYTE, &count), "MPI_Get_count");
        Message m;
        m.source = status.MPI_SOURCE;
        m.tag = status.MPI_TAG;
        m.payload.resize(static_cast<std::size_t>(count));
        check(MPI_Recv(m.payload.data(), count, MPI_BYTE, m.source, m.tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE),
              "MPI_Recv from rank " + std::to_string(m.source));
        return m;
      }
      if (Clock::now() >= deadline) return std::nullopt;
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  }

  using Clock = std::chrono::steady_clock;
  [[nodiscard]] static Clock::duration seconds(double s) { return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s)); }

 private:
  struct Pending {
    std::string payload;
    MPI_Request request = MPI_REQUEST_NULL;
  };
  static void check(int code, const std::string& what) {
    if (code == MPI_SUCCESS) return;
    char text[MPI_MAX_ERROR_STRING];
    int n = 0;
    MPI_Error_string(code, text, &n);
    throw ExperimentError(what + ": " + std::string(text, static_cast<std::size_t>(n)));
  }
  int rank_ = 0;
  int size_ = 1;
  int exit_status_ = 1;
  std::list<std::unique_ptr<Pending>> pending_;  // sends never completed (to a lost rank), kept past MPI_Finalize
};

/// How a training on MPI ranks waits for the others.
struct MpiOptions {
  /// An actor that has not answered this long after its work was sent is lost.
  double timeout_s = 300;
  /// Three times timeout_s: how long the learner waits for the actors' hellos (their sessions are
  /// made at the same time as its own, and slower ones may take longer), and how long an actor
  /// waits for the learner's next word before it stops (between two rounds the learner may wait
  /// timeout_s for a lost actor, then play that actor's episode, learn and validate).
  [[nodiscard]] double patience_s() const { return 3 * timeout_s; }
};

/// The tags of the messages between the learner (rank 0) and the actors.
struct MpiTags {
  static constexpr int hello = 11;   ///< actor -> learner: ready, with its session's identity
  static constexpr int work = 12;    ///< learner -> actor: an episode to play and the policy to play it with
  static constexpr int played = 13;  ///< actor -> learner: the episode
  static constexpr int failed = 14;  ///< actor -> learner: the episode (or the actor) failed, with the error
  static constexpr int stop = 15;    ///< learner -> actor: the run is over
};

namespace internal {

/// What the learner and an actor must agree on: the session's task, demonstration, task file,
/// robot and episode length.
template <class Session>
[[nodiscard]] std::string mpi_identity(const Session& session, const RunConfig& config) {
  return "task " + config.task + ", demonstration " + config.demo_hash + ", task file " + config.task_hash + ", robot " + config.robot_hash + ", " +
         std::to_string(session.steps()) + " steps an episode";
}

}  // namespace internal

/// The round player of train_in_rounds() on MPI ranks (the learner's side, rank 0): round episode
/// i goes to actor rank i + 1; a lost actor's episodes are played by the learner in its own session.
/// Made before anything else of the run: however the learner ends (an error included), its
/// destructor tells the actors to stop.
class MpiRoundPlayer {
 public:
  MpiRoundPlayer(MpiProcess& mpi, const MpiOptions& options) : mpi_(mpi), options_(options), lost_(static_cast<std::size_t>(mpi.size()), false) {
    if (mpi.rank() != 0) throw ExperimentError("MpiRoundPlayer: the learner is rank 0, this is rank " + std::to_string(mpi.rank()));
    if (mpi.size() < 3)
      throw ExperimentError("--mpi: " + std::to_string(mpi.size()) + " rank" + (mpi.size() == 1 ? "" : "s") +
                            ": needs at least 3 (the learner and two actors: mpirun -np P with P >= 3); with one actor, run without --mpi");
  }
  MpiRoundPlayer(const MpiRoundPlayer&) = delete;
  MpiRoundPlayer& operator=(const MpiRoundPlayer&) = delete;
  /// Tells every actor the run is over (without waiting on a lost one).
  ~MpiRoundPlayer() {
    for (int r = 1; r < mpi_.size(); ++r) {
      try {
        static_cast<void>(mpi_.send(r, MpiTags::stop, std::string(), lost_[static_cast<std::size_t>(r)] ? 0.0 : 5.0));
      } catch (...) {  // an actor that cannot be told times out by itself
      }
    }
  }

  [[nodiscard]] std::string parallelism() const { return std::to_string(mpi_.size() - 1) + " actor ranks (MPI)"; }
  [[nodiscard]] int actors() const { return mpi_.size() - 1; }
  /// Actors lost so far.
  [[nodiscard]] int lost() const { return static_cast<int>(std::count(lost_.begin(), lost_.end(), true)); }
  /// What went between the ranks so far (docs/scaling.md's model of how a run grows).
  struct Traffic {
    std::int64_t work_messages = 0, work_bytes = 0;      ///< the policy's weights with each episode's work
    std::int64_t episode_messages = 0, episode_bytes = 0;  ///< the actors' episodes
    double send_s = 0;  ///< the learner's wall time in sending the work (the weights' broadcast)
    double wait_s = 0;  ///< its wall time waiting for the actors' episodes (and reading them)
  };
  [[nodiscard]] const Traffic& traffic() const { return traffic_; }
  /// traffic() in a line.
  [[nodiscard]] std::string traffic_line() const {
    const Traffic& t = traffic_;
    std::ostringstream line;
    line << std::fixed << std::setprecision(1) << "hudor-train: MPI traffic: " << t.work_messages << " work messages of "
         << (t.work_messages > 0 ? static_cast<double>(t.work_bytes) / static_cast<double>(t.work_messages) / 1024.0 : 0.0) << " KiB (the weights), "
         << std::setprecision(3) << (t.work_messages > 0 ? 1e3 * t.send_s / static_cast<double>(t.work_messages) : 0.0) << " ms each to send; "
         << t.episode_messages << " episodes of " << std::setprecision(1)
         << (t.episode_messages > 0 ? static_cast<double>(t.episode_bytes) / static_cast<double>(t.episode_messages) / 1024.0 : 0.0) << " KiB; "
         << std::setprecision(2) << t.wait_s << " s waiting for the actors; " << lost() << " of " << actors() << " actors lost\n";
    return line.str();
  }

  /// Waits for every actor's hello (patience_s) and checks that it plays the learner's task.
  template <class Session>
  void prepare(Session& session, const RunConfig& config, RunProgress& report) {
    const std::string identity = internal::mpi_identity(session, config);
    std::vector<bool> heard(static_cast<std::size_t>(mpi_.size()), false);
    heard[0] = true;
    const auto deadline = MpiProcess::Clock::now() + MpiProcess::seconds(options_.patience_s());
    while (std::count(heard.begin(), heard.end(), false) > 0) {
      const auto m = mpi_.receive(MPI_ANY_SOURCE, deadline);
      if (!m) break;
      if (m->tag == MpiTags::failed) throw ExperimentError("actor rank " + std::to_string(m->source) + " failed before the run: " + m->payload);
      if (m->tag != MpiTags::hello) continue;
      if (m->payload != identity)
        throw ExperimentError("actor rank " + std::to_string(m->source) + " plays " + m->payload + "; the learner " + identity +
                              ": every rank must be given the same --demo, --tasks and --robot");
      heard[static_cast<std::size_t>(m->source)] = true;
    }
    for (int r = 1; r < mpi_.size(); ++r)
      if (!heard[static_cast<std::size_t>(r)]) lose(r, "said nothing in " + pipeline::format_duration(options_.patience_s()) + " (three times --mpi-timeout) before the first round", report);
  }

  /// The validations are played by the learner in its own session, one episode after another
  /// (validate()): the actors wait for the next round's work.
  template <class Session, class Trainer>
  [[nodiscard]] std::vector<ValidationEpisode> validate(Session& session, const RunConfig& config, Trainer& trainer, int episode) {
    return experiment::validate(session, trainer, config, episode);
  }

  template <class Session, class Policy, class Played>
  void play(Session& session, const RunConfig& config, const std::vector<ActorAssignment>& round, std::vector<Played>& played,
            std::vector<Policy>& actors, const Policy& learner, RunProgress& report) {
    // The work, to every actor still there.
    std::vector<bool> waiting(round.size(), false);
    std::vector<MpiProcess::Clock::time_point> deadline(round.size());
    for (std::size_t i = 0; i < round.size(); ++i) {
      const int rank = static_cast<int>(i) + 1;
      if (lost_[static_cast<std::size_t>(rank)]) continue;
      policy::CheckpointWriter w;
      w.value("episode", static_cast<std::int64_t>(round[i].episode));
      w.value("step", round[i].step);
      w.value("stream_seed", round[i].stream_seed);
      w.value("pixels", static_cast<std::uint8_t>(round[i].pixels));
      learner.save_acting(w, "policy");
      const auto t0 = MpiProcess::Clock::now();
      const bool taken = mpi_.send(rank, MpiTags::work, w.payload(), options_.timeout_s);
      traffic_.send_s += pipeline::seconds_since(t0);
      ++traffic_.work_messages;
      traffic_.work_bytes += static_cast<std::int64_t>(w.payload().size());
      if (!taken) {
        lose(rank, "did not take episode " + std::to_string(round[i].episode) + "'s work in " + pipeline::format_duration(options_.timeout_s), report);
        continue;
      }
      waiting[i] = true;
      deadline[i] = MpiProcess::Clock::now() + MpiProcess::seconds(options_.timeout_s);
    }
    // The episodes of lost actors, here, while the others play.
    for (std::size_t i = 0; i < round.size(); ++i)
      if (!waiting[i]) played[i] = play_training_episode(session, config, round[i].episode, &actors[i]);
    // The actors' episodes as they come.
    const auto wait_start = MpiProcess::Clock::now();
    while (std::count(waiting.begin(), waiting.end(), true) > 0) {
      MpiProcess::Clock::time_point first_deadline = MpiProcess::Clock::time_point::max();
      for (std::size_t i = 0; i < round.size(); ++i)
        if (waiting[i]) first_deadline = std::min(first_deadline, deadline[i]);
      const auto m = mpi_.receive(MPI_ANY_SOURCE, first_deadline);
      if (!m) {  // the first deadline passed: that actor is lost, its episode played here
        for (std::size_t i = 0; i < round.size(); ++i) {
          if (!waiting[i] || deadline[i] > MpiProcess::Clock::now()) continue;
          waiting[i] = false;
          lose(static_cast<int>(i) + 1, "sent nothing in the " + pipeline::format_duration(options_.timeout_s) + " of --mpi-timeout after episode " +
                                             std::to_string(round[i].episode) + "'s work",
               report);
          played[i] = play_training_episode(session, config, round[i].episode, &actors[i]);
        }
        continue;
      }
      const std::size_t i = static_cast<std::size_t>(m->source - 1);
      if (m->source < 1 || i >= round.size() || !waiting[i]) continue;  // a lost actor's late word: dropped
      if (m->tag == MpiTags::failed)
        throw ExperimentError("actor rank " + std::to_string(m->source) + ", episode " + std::to_string(round[i].episode) + ": " + m->payload);
      if (m->tag != MpiTags::played) continue;
      ++traffic_.episode_messages;
      traffic_.episode_bytes += static_cast<std::int64_t>(m->payload.size());
      auto r = policy::CheckpointReader::from_payload(std::move(m->payload), "the message of actor rank " + std::to_string(m->source));
      const auto episode = r.value<std::int64_t>("episode");
      if (episode != round[i].episode)
        throw r.error("episode", "is " + std::to_string(episode) + ", the actor was sent episode " + std::to_string(round[i].episode));
      Played& p = played[i];
      p.start = train_start(config.seed, round[i].episode);
      p.play_s = r.value<double>("play_s");
      p.episode.emplace();
      read_episode(r, "episode", *p.episode);
      actors[i].load_episode(r, "actor");
      r.finish();
      waiting[i] = false;
    }
    traffic_.wait_s += pipeline::seconds_since(wait_start);
  }

 private:
  void lose(int rank, const std::string& why, RunProgress& report) {
    lost_[static_cast<std::size_t>(rank)] = true;
    report.message("hudor-train: actor rank " + std::to_string(rank) + " " + why + ": lost; the learner plays its episodes from now on (" +
                   std::to_string(lost()) + " of " + std::to_string(actors()) + " actors lost)\n");
  }

  MpiProcess& mpi_;
  MpiOptions options_;
  std::vector<bool> lost_;  // by rank
  Traffic traffic_;
};

/// train_in_rounds() on MPI ranks, the learner's side (rank 0), with player made before the
/// session: config.envs must be the number of actors.
template <class Env, class Judge>
TrainingOutcome train_mpi(TaskSession<Env, Judge>& session, const TrainingRequest& request, std::ostream& progress, MpiRoundPlayer& player) {
  if (request.config.envs != player.actors())
    throw ExperimentError("train_mpi: envs = " + std::to_string(request.config.envs) + ", the actors are " + std::to_string(player.actors()));
  return train_in_rounds(session, request, progress, player);
}

/// An actor rank (1 .. P-1) of a training on MPI: says hello, then plays every episode the learner
/// sends as the learner's policy would (ResidualPolicy::act_as) in session, and sends it back,
/// until the learner says stop. config: the run's settings, as the learner has them (the same
/// command line; identify() done on this session). Returns the number of episodes played. Throws
/// ExperimentError when the learner is silent for options.timeout_s; an episode that throws is
/// reported to the learner (which stops) and rethrown.
template <class Env, class Judge>
int serve_actor(TaskSession<Env, Judge>& session, const RunConfig& config, MpiProcess& mpi, const MpiOptions& options) {
  using Robot = typename Env::Robot;
  using Policy = pipeline::ResidualPolicyFor<Robot>;
  const std::string who = "actor rank " + std::to_string(mpi.rank());
  const auto policy_settings =
      Policy::actor_config(policy_config<Robot::num_tips>(session.description(), session.exploration_mask(), config, session.steps() - 1));
  Policy learner(policy_settings), actor(policy_settings);  // learner: the weights act_as() copies
  static_cast<void>(session.safety().camera_frame());       // the renderer, before the first episode
  if (!mpi.send(0, MpiTags::hello, internal::mpi_identity(session, config), options.timeout_s))
    throw ExperimentError(who + ": the learner (rank 0) did not take its hello in " + pipeline::format_duration(options.timeout_s));
  int played = 0;
  for (;;) {
    const auto m = mpi.receive(0, MpiProcess::Clock::now() + MpiProcess::seconds(options.patience_s()));
    if (!m)
      throw ExperimentError(who + ": no word from the learner (rank 0) in " + pipeline::format_duration(options.patience_s()) +
                            " (three times --mpi-timeout): stopping");
    if (m->tag == MpiTags::stop) return played;
    if (m->tag != MpiTags::work) continue;
    int episode = 0;
    try {
      auto r = policy::CheckpointReader::from_payload(std::move(m->payload), who + "'s work from the learner");
      episode = static_cast<int>(r.value<std::int64_t>("episode"));
      const auto step = r.value<std::int64_t>("step");
      const auto stream_seed = r.value<std::uint64_t>("stream_seed");
      const bool pixels = r.value<std::uint8_t>("pixels") != 0;
      learner.load_acting(r, "policy");
      r.finish();
      actor.act_as(learner, step, stream_seed);
      const PlayedEpisode<Robot> p = play_training_episode(session, config, episode, &actor);
      policy::CheckpointWriter w;
      w.value("episode", static_cast<std::int64_t>(episode));
      w.value("play_s", p.play_s);
      write_episode(w, "episode", *p.episode, pixels);
      actor.save_episode(w, "actor");
      if (!mpi.send(0, MpiTags::played, w.payload(), options.timeout_s))
        throw ExperimentError(who + ": the learner (rank 0) did not take episode " + std::to_string(episode) + " in " + pipeline::format_duration(options.timeout_s));
      ++played;
    } catch (const std::exception& e) {
      static_cast<void>(mpi.send(0, MpiTags::failed, std::string(e.what()), 5.0));
      throw;
    }
  }
}

}  // namespace hudor::experiment
