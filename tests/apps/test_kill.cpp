// The kill test (issue 14): hudor-train is killed with SIGKILL at random instants, again and again,
// each time resumed with --resume (or started again when the kill came before its run.json), until
// it has been killed 30 times and has then finished (tests/apps/kill_loop.hpp). Its folder must
// then equal that of a run never interrupted: the checkpoints (the last and the kept best), the
// trajectory and validation logs byte for byte, the training log in every column but the timings,
// the plots' data, and no file more or less (no temporary left behind). The instants are drawn
// from a fixed seed over half the uninterrupted run's duration (widened when the kills stop
// finding progress), so kills land in the start-up, in episodes, in log and checkpoint writes and
// in the plots.

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "app_test_support.hpp"
#include "kill_loop.hpp"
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

}  // namespace

TEST_CASE("a training run killed at random instants at least 30 times and resumed each time ends as an uninterrupted run") {
  const fs::path scratch = scratch_dir("kill");
  const fs::path straight = scratch / "straight", killed = scratch / "killed";

  const auto t0 = std::chrono::steady_clock::now();
  const Ending reference = wait_for(spawn(train(straight), scratch, "straight"));
  const double straight_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  INFO(reference.err);
  REQUIRE(reference.exit_code == 0);

  const KillLoop loop = kill_and_resume([&](bool resume) { return train(killed) + (resume ? " --resume" : ""); }, scratch, killed, "train_log.csv",
                                        0.5 * straight_s, k_min_kills, 14);
  const std::vector<std::size_t>& logged_at_kill = loop.rows_at_kill;
  std::ostringstream where;
  for (const std::size_t n : logged_at_kill) where << n << ' ';
  std::cout << "kill test: " << loop.kills << " kills in " << loop.cycles << " runs (uninterrupted: " << straight_s << " s, window at the end "
            << loop.window_s << " s); episodes logged at each kill: " << where.str() << "\n";
  CHECK(std::set<std::size_t>(logged_at_kill.begin(), logged_at_kill.end()).size() >= 3);  // kills spread over the run

  // The same files, no temporary left.
  CHECK(settled_entries(killed) == settled_entries(straight));
  for (const char* file : {"checkpoint.bin", "best_checkpoint.bin", "best.json", "trajectories.csv", "validation.csv", "run.json", "reward.dat", "measure.dat", "trajectory.dat"}) {
    INFO(file);
    CHECK(first_difference(read_text(killed / file), read_text(straight / file)) == "");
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
