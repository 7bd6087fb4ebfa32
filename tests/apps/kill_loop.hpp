#pragma once
// The kill loop of the kill tests (hudor-train, issue 14; hudor-bc-train, issue 29): an app is
// killed with SIGKILL at random instants, again and again, each time resumed with --resume (or
// started again when the kill came before its run.json), until it has been killed min_kills times;
// the run after that goes to its end unkilled.
//
// The instants are drawn from a fixed seed over [0.02 s, window_s]. A kill that finds no more rows
// in the run's log than the kill before it widens the window by a quarter (up to four times its
// start; back to its start after a run that ended by itself): on a busy machine the start-up alone can outlast the window measured on a quiet one, and
// the kills must still reach the run's later work.

#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <functional>
#include <iostream>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <catch2/catch.hpp>

#include "app_test_support.hpp"
#include "hudor/core/files.hpp"
#include "process.hpp"

namespace hudor::test::apps {

struct KillLoop {
  int kills = 0;
  int cycles = 0;
  std::vector<std::size_t> rows_at_kill;  ///< the log's rows (header excluded) when each kill came
  double window_s = 0;                    ///< the window at the end
};

/// command(resume) is the app's command line (arguments quoted). The run folder is `folder`; its
/// run.json says whether to resume, its log (one row per unit of work, a header line first) where
/// the kills landed.
inline KillLoop kill_and_resume(const std::function<std::string(bool)>& command, const fs::path& scratch, const fs::path& folder,
                                const std::string& log, double window_s, int min_kills, std::uint64_t seed) {
  KillLoop loop;
  loop.window_s = window_s;
  std::mt19937_64 rng(seed);
  bool finished = false;  // the last run ended by itself
  while (loop.kills < min_kills || !finished) {
    REQUIRE(++loop.cycles < 400);
    const bool resume = fs::exists(folder / "run.json");
    const Child c = spawn(command(resume), scratch, "killed");
    const bool kill = loop.kills < min_kills;
    const auto deadline = std::chrono::steady_clock::now() +
                          std::chrono::duration<double>(std::uniform_real_distribution<double>(0.02, loop.window_s)(rng));
    while (kill && running(c) && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    if (kill && running(c)) {
      ::kill(c.pid, SIGKILL);
      const Ending e = wait_for(c);
      if (e.signal != SIGKILL) {  // it ended by itself just as the kill came (a busy machine): a finished run
        INFO("cycle " << loop.cycles << ": ended as it was killed: " << e.err);
        REQUIRE(e.exit_code == 0);
        finished = true;
        loop.window_s = window_s;
        continue;
      }
      ++loop.kills;
      finished = false;  // the run must be resumed to its end after the last kill
      const auto lines = lines_of(folder / log).size();
      const std::size_t rows = lines > 0 ? lines - 1 : 0;
      if (!loop.rows_at_kill.empty() && rows <= loop.rows_at_kill.back()) loop.window_s = std::min(1.25 * loop.window_s, 4 * window_s);
      loop.rows_at_kill.push_back(rows);
    } else {
      const Ending e = wait_for(c);
      INFO("cycle " << loop.cycles << (resume ? " (resumed)" : "") << ": " << e.err);
      REQUIRE(e.exit_code == 0);  // every resume after a kill works
      finished = true;
      loop.window_s = window_s;  // a finished run logs no more: no reason to widen
    }
  }
  return loop;
}

/// The entries of a run folder after a kill loop, sorted, without the temporaries a kill left
/// between their mkdir and their marker's text (an empty folder, or one holding only an empty
/// marker): remove_stale_temporaries takes those only once they are 60 s old, since a live owner
/// may still be making one (core/files.hpp). Any other temporary stays in the list.
inline std::vector<std::string> settled_entries(const fs::path& dir) {
  std::vector<std::string> names;
  for (const std::string& name : entries(dir)) {
    const fs::path p = dir / name;
    std::error_code ec;
    if (hudor::internal::temporary_folder_name(name) && fs::is_directory(p, ec)) {
      const auto inside = entries(p);
      const fs::path marker = p / hudor::internal::k_temporary_marker_file;
      if (inside.empty() || (inside.size() == 1 && inside.front() == marker.filename().string() && fs::file_size(marker, ec) == 0 && !ec)) {
        std::cout << "settled_entries: " << name << " left by a kill as it was being made (" << (inside.empty() ? "empty" : "an empty marker") << ")\n";
        continue;
      }
    }
    names.push_back(name);
  }
  std::sort(names.begin(), names.end());
  return names;
}

/// Replaces every occurrence of from by to (the plot scripts name their own folder).
inline std::string replaced(std::string text, const std::string& from, const std::string& to) {
  for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size())) text.replace(at, from.size(), to);
  return text;
}

}  // namespace hudor::test::apps
