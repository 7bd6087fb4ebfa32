// hudor-train --mpi under mpirun on this machine (loopback; issue 27): 3 ranks, the learner and two
// actors, play the run of --envs 2 file for file; an actor killed mid-run is lost, the learner says
// so, plays its episodes and ends with the same run; a learner killed and resumed from its
// checkpoint ends as the run never stopped; the wrong number of ranks is refused. Paper sliding's
// fixture demonstration, 8 episodes with validations.

#include <signal.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <catch2/catch.hpp>

#include "app_test_support.hpp"
#include "hudor_test_support.hpp"
#include "process.hpp"

using namespace hudor::test::apps;

namespace {

constexpr int k_episodes = 8;

// mpirun as root needs its two variables (CI runs as root); harmless otherwise. Under
// scripts/test.sh --sanitize, LeakSanitizer is off in the ranks: OpenMPI's plugins keep memory past
// MPI_Finalize and are unloaded before LeakSanitizer looks, so no suppression can name them (their
// frames are "<unknown module>"). AddressSanitizer and UBSan stay on, and hudor-train's own code
// is leak-checked in every other test of it.
const std::vector<std::string> k_mpi_env = {"OMPI_ALLOW_RUN_AS_ROOT=1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1", "LSAN_OPTIONS=detect_leaks=0"};

std::string train_flags(const fs::path& out, int episodes) {
  return " --demo " + quoted(HUDOR_FIXTURE_DEMO) + " --out " + quoted(out) + " --episodes " + std::to_string(episodes) +
         " --explore-episodes 2 --validate-every 3 --validate-episodes 3 --seed 5 --grid 10 --quiet";
}

std::string mpirun(const std::string& extra) { return quoted(HUDOR_MPIRUN) + " --oversubscribe " + extra + " -np 3 " + quoted(HUDOR_TRAIN_EXE) + " --mpi"; }

// The run of --envs 2, made once.
const fs::path& reference_run() {
  static const fs::path out = [] {
    const fs::path scratch = scratch_dir("mpi_reference");
    const fs::path dir = scratch / "envs2";
    const Ending e = wait_for(spawn(quoted(HUDOR_TRAIN_EXE) + " --envs 2" + train_flags(dir, k_episodes), scratch, "envs2"));
    INFO(ended_how(e) << "; its stderr:\n" << e.err);
    REQUIRE(e.exit_code == 0);
    return dir;
  }();
  return out;
}

void check_same_run(const fs::path& run) {
  const fs::path& reference = reference_run();
  for (const char* file : {"checkpoint.bin", "best_checkpoint.bin", "best.json", "trajectories.csv", "validation.csv", "run.json", "reward.dat"}) {
    INFO(file);
    CHECK(first_difference(read_text(run / file), read_text(reference / file)) == "");
  }
  const auto rows = hudor::test::untimed_log_rows(run / "train_log.csv");
  CHECK(rows.size() == static_cast<std::size_t>(k_episodes + 1));
  const auto joined = [](const std::vector<std::string>& lines) {
    std::string text;
    for (const std::string& line : lines) text += line + "\n";
    return text;
  };
  CHECK(first_difference(joined(rows), joined(hudor::test::untimed_log_rows(reference / "train_log.csv"))) == "");
}

// The pid of MPI rank `rank` among the children of mpirun (its environment says which rank it is), or -1.
pid_t rank_pid(pid_t mpirun_pid, int rank) {
  const std::string wanted = "OMPI_COMM_WORLD_RANK=" + std::to_string(rank);
  for (const auto& entry : fs::directory_iterator("/proc")) {
    const std::string name = entry.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat(entry.path() / "stat");
    std::string line;
    if (!std::getline(stat, line) || line.rfind(')') == std::string::npos) continue;
    std::istringstream rest(line.substr(line.rfind(')') + 2));
    char state = 0;
    pid_t parent = 0;
    rest >> state >> parent;
    if (parent != mpirun_pid) continue;
    std::ifstream environ_file(entry.path() / "environ", std::ios::binary);
    std::string var;
    while (std::getline(environ_file, var, '\0'))
      if (var == wanted) return static_cast<pid_t>(std::stol(name));
  }
  return -1;
}

}  // namespace

TEST_CASE("hudor-train --mpi on 3 mpi ranks (a learner, two actors) is the run of --envs 2, file for file") {
  const fs::path scratch = scratch_dir("mpi_same");
  const fs::path run = scratch / "mpi";
  const Ending e = wait_for(spawn(mpirun("") + train_flags(run, k_episodes), scratch, "mpi", k_mpi_env));
  INFO(ended_how(e) << "; its stderr:\n" << e.err);
  REQUIRE(e.exit_code == 0);
  CHECK(read_text(run / "progress.log").find("2 actor ranks (MPI)") != std::string::npos);
  check_same_run(run);
}

TEST_CASE("an mpi actor killed mid-run is lost: the learner says so, plays its episodes, and the run ends as the run without the kill") {
  const fs::path scratch = scratch_dir("mpi_kill");
  const fs::path run = scratch / "mpi";
  const Child c = spawn(mpirun("--enable-recovery") + train_flags(run, k_episodes) + " --mpi-timeout 15", scratch, "mpi", k_mpi_env);
  // After the first round is learnt (2 rows and the header), rank 1 dies.
  REQUIRE(wait_until(c, [&] { return lines_of(run / "train_log.csv").size() >= 3; }));
  const pid_t actor = rank_pid(c.pid, 1);
  REQUIRE(actor > 0);
  REQUIRE(::kill(actor, SIGKILL) == 0);
  const Ending e = wait_for(c);
  INFO(ended_how(e) << "; its stderr:\n" << e.err);
  REQUIRE(e.exit_code == 0);
  const std::string progress = read_text(run / "progress.log");
  // Killed while it played (its episode never came) or between rounds (it never took the next work).
  const bool silent = progress.find("actor rank 1 sent nothing in the 15s of --mpi-timeout after episode ") != std::string::npos;
  const bool gone = progress.find("actor rank 1 did not take episode ") != std::string::npos && progress.find("'s work in 15s") != std::string::npos;
  CHECK((silent || gone));
  CHECK(progress.find("lost; the learner plays its episodes from now on (1 of 2 actors lost)") != std::string::npos);
  CHECK(progress.find("actor rank 2") == std::string::npos);  // the other actor stayed to the end
  check_same_run(run);
}

TEST_CASE("an mpi run whose learner is killed mid-run and resumed from its checkpoint ends as the run never stopped") {
  const fs::path scratch = scratch_dir("mpi_resume");
  const fs::path run = scratch / "mpi";
  const Child c = spawn(mpirun("") + train_flags(run, k_episodes), scratch, "killed", k_mpi_env);
  // After the first round is learnt, the learner (rank 0) dies; mpirun ends the job.
  REQUIRE(wait_until(c, [&] { return lines_of(run / "train_log.csv").size() >= 3; }));
  const pid_t learner = rank_pid(c.pid, 0);
  REQUIRE(learner > 0);
  REQUIRE(::kill(learner, SIGKILL) == 0);
  const Ending killed = wait_for(c);
  CHECK(killed.exit_code != 0);
  REQUIRE(lines_of(run / "train_log.csv").size() < static_cast<std::size_t>(k_episodes + 1));
  const Ending resumed = wait_for(spawn(mpirun("") + train_flags(run, k_episodes) + " --resume", scratch, "resumed", k_mpi_env));
  INFO(ended_how(resumed) << "; its stderr:\n" << resumed.err);
  REQUIRE(resumed.exit_code == 0);
  check_same_run(run);
}

TEST_CASE("hudor-train --mpi on fewer than 3 mpi ranks, or with --envs, is refused naming the option") {
  const fs::path scratch = scratch_dir("mpi_refused");
  const Ending two = wait_for(spawn(quoted(HUDOR_MPIRUN) + " --oversubscribe -np 2 " + quoted(HUDOR_TRAIN_EXE) + " --mpi" + train_flags(scratch / "two", 2),
                                    scratch, "two", k_mpi_env));
  CHECK(two.exit_code != 0);
  CHECK(two.err.find("--mpi: 2 ranks: needs at least 3 (the learner and two actors") != std::string::npos);
  CHECK(!fs::exists(scratch / "two" / "run.json"));
  const Ending both = wait_for(spawn(quoted(HUDOR_TRAIN_EXE) + " --mpi --envs 2" + train_flags(scratch / "both", 2), scratch, "both", k_mpi_env));
  CHECK(both.exit_code == 2);
  CHECK(both.err.find("--envs and --mpi") != std::string::npos);
  const Ending timeout = wait_for(spawn(quoted(HUDOR_TRAIN_EXE) + " --mpi-timeout 5" + train_flags(scratch / "timeout", 2), scratch, "timeout"));
  CHECK(timeout.exit_code == 2);
  CHECK(timeout.err.find("option --mpi-timeout: only with --mpi") != std::string::npos);
}
