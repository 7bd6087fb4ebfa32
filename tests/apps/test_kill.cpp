// The kill test (issue 14): hudor-train is killed with SIGKILL at random instants, again and again,
// each time resumed with --resume (or started again when the kill came before its run.json), until
// it has been killed at least 30 times and has finished. Its folder must then equal that of a run
// never interrupted: the checkpoints (the last and the kept best), the trajectory and validation logs byte for byte, the training log in every
// column but the timings, the plots' data, and no file more or less (no temporary left behind).
// The instants are drawn from a fixed seed over half the uninterrupted run's duration, so kills
// land in the start-up, in episodes, in log and checkpoint writes and in the plots.

#include <signal.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <catch2/catch.hpp>

#include "app_test_support.hpp"
#include "process.hpp"

using namespace hudor::test::apps;

namespace {

constexpr int k_episodes = 8;
constexpr int k_min_kills = 30;

std::string train(const fs::path& out) {
  return quoted(HUDOR_TRAIN_EXE) + " --demo " + quoted(HUDOR_FIXTURE_DEMO) + " --out " + quoted(out) + " --episodes " +
         std::to_string(k_episodes) + " --explore-episodes 2 --validate-every 3 --validate-episodes 1 --seed 5 --grid 10 --quiet";
}

std::vector<std::string> cells(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream s(line);
  for (std::string c; std::getline(s, c, ',');) out.push_back(c);
  return out;
}

// Replaces every occurrence of from by to (the plot scripts name their own folder).
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size())) text.replace(at, from.size(), to);
  return text;
}

}  // namespace

TEST_CASE("a training run killed at random instants at least 30 times and resumed each time ends as an uninterrupted run") {
  const fs::path scratch = scratch_dir("kill");
  const fs::path straight = scratch / "straight", killed = scratch / "killed";

  const auto t0 = std::chrono::steady_clock::now();
  const Ending reference = wait_for(spawn(train(straight), scratch, "straight"));
  const double straight_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  INFO(reference.err);
  REQUIRE(reference.exit_code == 0);

  std::mt19937_64 rng(14);
  std::uniform_real_distribution<double> instant_s(0.02, 0.5 * straight_s);
  int kills = 0, cycles = 0;
  bool finished = false;  // the last run ended by itself
  std::vector<std::size_t> logged_at_kill;  // log rows when each kill came (where the kills landed)
  while (kills < k_min_kills || !finished) {
    REQUIRE(++cycles < 400);
    const bool resume = fs::exists(killed / "run.json");
    const Child c = spawn(train(killed) + (resume ? " --resume" : ""), scratch, "killed");
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(instant_s(rng));
    while (running(c) && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    if (running(c)) {
      ::kill(c.pid, SIGKILL);
      const Ending e = wait_for(c);
      if (e.signal != SIGKILL) {  // it ended by itself just as the kill came (a busy machine): a finished run
        INFO("cycle " << cycles << ": ended as it was killed: " << e.err);
        REQUIRE(e.exit_code == 0);
        finished = true;
        continue;
      }
      ++kills;
      finished = false;  // the run must be resumed to its end after the last kill
      const auto rows = lines_of(killed / "train_log.csv").size();
      logged_at_kill.push_back(rows > 0 ? rows - 1 : 0);
    } else {
      const Ending e = wait_for(c);
      INFO("cycle " << cycles << (resume ? " (resumed)" : "") << ": " << e.err);
      REQUIRE(e.exit_code == 0);  // every resume after a kill works
      finished = true;
    }
  }
  std::ostringstream where;
  for (const std::size_t n : logged_at_kill) where << n << ' ';
  std::cout << "kill test: " << kills << " kills in " << cycles << " runs (uninterrupted: " << straight_s << " s); episodes logged at each kill: "
            << where.str() << "\n";
  CHECK(std::set<std::size_t>(logged_at_kill.begin(), logged_at_kill.end()).size() >= 3);  // kills spread over the run

  // The same files, no temporary left.
  auto names = entries(killed), reference_names = entries(straight);
  std::sort(names.begin(), names.end());
  std::sort(reference_names.begin(), reference_names.end());
  CHECK(names == reference_names);
  for (const char* file : {"checkpoint.bin", "best_checkpoint.bin", "best.json", "trajectories.csv", "validation.csv", "run.json", "reward.dat", "measure.dat", "trajectory.dat"}) {
    INFO(file);
    CHECK(read_text(killed / file) == read_text(straight / file));
  }
  for (const char* script : {"reward.gp", "measure.gp", "trajectory.gp"}) {
    INFO(script);
    CHECK(replaced(read_text(killed / script), killed.string(), straight.string()) == read_text(straight / script));
  }
  // The training log: every column but the timings (physics_s .. episode_s).
  const auto a = lines_of(straight / "train_log.csv"), b = lines_of(killed / "train_log.csv");
  REQUIRE(a.size() == k_episodes + 1);
  REQUIRE(b.size() == a.size());
  CHECK(b[0] == a[0]);
  for (std::size_t row = 1; row < a.size(); ++row) {
    const auto x = cells(a[row]), y = cells(b[row]);
    REQUIRE(y.size() == x.size());
    for (const std::size_t column : {0, 1, 2, 3, 4, 5, 6, 7, 16, 17, 18}) {
      INFO("row " << row << ", column " << cells(a[0])[column]);
      CHECK(y[column] == x[column]);
    }
  }
  fs::remove_all(scratch);
}
