// scripts/pipeline.sh's hudor_run_task, with stand-ins for the apps that record how they were
// called: a second call keeps what the first wrote, renamed aside (issue 14: it deleted the task's
// folder on every call), a failed training fails the call, and trainings that all succeed never
// fail it (wait -n missed a training that ended before it was called: 3 of 40 calls with these
// stand-ins failed), and runs side by side each have one whole status line (issue 27).

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>

#include <catch2/catch.hpp>

#include "hudor_test_support.hpp"

namespace fs = std::filesystem;

namespace {

std::string read_text(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A stand-in app: appends its name and arguments to calls.log and makes the outputs the next step reads.
void stand_in(const fs::path& build, const std::string& folder, const std::string& name, const std::string& body) {
  fs::create_directories(build / "examples" / folder);
  const fs::path exe = build / "examples" / folder / name;
  std::ofstream(exe) << "#!/bin/sh\necho \"" << name << " $*\" >> \"$CALLS\"\n" << body << "\n";
  fs::permissions(exe, fs::perms::owner_all);
}

int run_task(const fs::path& scratch, const fs::path& build, const std::string& seed) {
  const std::string script = (fs::path(HUDOR_SOURCE_DIR) / "scripts" / "pipeline.sh").string();
  const std::string command = "CALLS='" + (scratch / "calls.log").string() + "' bash -c 'set -euo pipefail; build=\"" + build.string() +
                              "\"; source \"" + script + "\"; hudor_run_task paper_sliding \"" + (scratch / "out").string() + "\" " + seed +
                              " 3 2 2' > '" + (scratch / "script.out").string() + "' 2>&1";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

}  // namespace

TEST_CASE("pipeline.sh called again keeps the earlier run's folder, renamed aside, and runs anew") {
  const fs::path scratch = hudor::test::process_scratch_dir("hudor_test_pipeline_script"), build = scratch / "build";
  stand_in(build, "hudor_make_demo", "hudor-make-demo", R"(while [ $# -gt 0 ]; do [ "$1" = --out ] && mkdir -p "$2" && touch "$2/demonstration.json"; shift; done)");
  stand_in(build, "hudor_replay", "hudor-replay", "");
  stand_in(build, "hudor_train", "hudor-train", R"(while [ $# -gt 0 ]; do [ "$1" = --out ] && mkdir -p "$2" && touch "$2/run.json"; shift; done)");
  stand_in(build, "hudor_eval", "hudor-eval", "");

  REQUIRE(run_task(scratch, build, "0") == 0);
  std::ofstream(scratch / "out" / "paper_sliding" / "runs" / "hudor" / "checkpoint.bin") << "60 episodes of work";
  INFO(read_text(scratch / "script.out"));
  REQUIRE(run_task(scratch, build, "0") == 0);
  const std::string calls = read_text(scratch / "calls.log");
  INFO(calls);
  CHECK(count(calls, "hudor-make-demo") == 2);
  CHECK(count(calls, "hudor-train") == 6);
  CHECK(count(calls, "hudor-eval") == 2);
  // The first call's work is still there, in a folder beside the new one that the script names.
  int kept = 0;
  for (const auto& entry : fs::directory_iterator(scratch / "out")) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("paper_sliding.", 0) != 0) continue;
    ++kept;
    CHECK(read_text(entry.path() / "runs" / "hudor" / "checkpoint.bin") == "60 episodes of work");
    CHECK_THAT(read_text(scratch / "script.out"), Catch::Contains("kept as") && Catch::Contains(name));
  }
  CHECK(kept == 1);
  CHECK_FALSE(fs::exists(scratch / "out" / "paper_sliding" / "runs" / "hudor" / "checkpoint.bin"));
  fs::remove_all(scratch);
}

TEST_CASE("pipeline.sh fails when one of the trainings fails, and evaluates nothing") {
  const fs::path scratch = hudor::test::process_scratch_dir("hudor_test_pipeline_script_failure"), build = scratch / "build";
  stand_in(build, "hudor_make_demo", "hudor-make-demo", "");
  stand_in(build, "hudor_replay", "hudor-replay", "");
  stand_in(build, "hudor_train", "hudor-train", R"(case "$*" in *point_ot*) exit 1;; esac)");
  stand_in(build, "hudor_eval", "hudor-eval", "");
  CHECK(run_task(scratch, build, "0") == 1);
  const std::string calls = read_text(scratch / "calls.log");
  INFO(calls << read_text(scratch / "script.out"));
  CHECK(count(calls, "hudor-train") == 3);
  CHECK(count(calls, "hudor-eval") == 0);
  CHECK_THAT(read_text(scratch / "script.out"), Catch::Contains("a training run of paper_sliding failed"));
  fs::remove_all(scratch);
}

TEST_CASE("pipeline.sh never reports a failed training when every training succeeded") {
  const fs::path scratch = hudor::test::process_scratch_dir("hudor_test_pipeline_script_success"), build = scratch / "build";
  for (const auto& [folder, name] : {std::pair<std::string, std::string>{"hudor_make_demo", "hudor-make-demo"}, {"hudor_replay", "hudor-replay"},
                                     {"hudor_train", "hudor-train"}, {"hudor_eval", "hudor-eval"}})
    stand_in(build, folder, name, "");
  for (int call = 0; call < 15; ++call) {
    INFO("call " << call << ": " << read_text(scratch / "script.out"));
    REQUIRE(run_task(scratch, build, "0") == 0);
  }
  CHECK(count(read_text(scratch / "calls.log"), "hudor-eval") == 15);
  fs::remove_all(scratch);
}

namespace {

// Stand-ins whose training writes four status lines to stderr, half a second apart (hudor-train
// off a terminal), so that two run side by side for about two seconds.
void status_stand_ins(const fs::path& build) {
  stand_in(build, "hudor_make_demo", "hudor-make-demo", "");
  stand_in(build, "hudor_replay", "hudor-replay", "");
  stand_in(build, "hudor_train", "hudor-train", R"(while [ $# -gt 0 ]; do [ "$1" = --reward ] && r="$2"; shift; done
for e in 1 2 3 4; do echo "hudor-train [paper_sliding/$r] episode $e/4  success 0 of the last $e" >&2; sleep 0.5; done
echo "hudor-train: paper_sliding/$r: 4 episodes")");
  stand_in(build, "hudor_eval", "hudor-eval", "");
}

}  // namespace

TEST_CASE("pipeline.sh shows one whole status line per run side by side, and each run's output in its own file") {
  const fs::path scratch = hudor::test::process_scratch_dir("hudor_test_pipeline_script_status"), build = scratch / "build";
  status_stand_ins(build);
  REQUIRE(run_task(scratch, build, "0") == 0);
  const std::string out = read_text(scratch / "script.out");
  INFO(out);
  // Off a terminal: plain lines, each the script's own or one run's whole line; each run's last line once.
  std::istringstream lines(out);
  for (std::string line; std::getline(lines, line);) {
    INFO(line);
    CHECK((line.rfind("==", 0) == 0 || line.rfind("   (", 0) == 0 || line.rfind("hudor-train", 0) == 0));
    CHECK(line.find('\x1b') == std::string::npos);
    CHECK(count(line, "hudor-train") <= 1);
  }
  for (const char* reward : {"hudor", "point_ot", "image_ot"}) {
    CHECK(count(out, std::string("hudor-train: paper_sliding/") + reward + ": 4 episodes") == 1);
    const std::string own = read_text(scratch / "out" / "paper_sliding" / "runs" / (std::string(reward) + ".out"));
    CHECK(count(own, std::string("[paper_sliding/") + reward + "] episode") == 4);
  }

  // On a terminal (script(1) gives the script one): the block redrawn in place, the same last lines.
  const std::string script = (fs::path(HUDOR_SOURCE_DIR) / "scripts" / "pipeline.sh").string();
  std::ofstream(scratch / "tty.sh") << "set -euo pipefail\nbuild='" << build.string() << "'\nsource '" << script
                                    << "'\nhudor_run_task paper_sliding '" << (scratch / "tty").string() << "' 0 3 2 2\n";
  const std::string command = "CALLS='" + (scratch / "calls.log").string() + "' script -qec \"bash '" + (scratch / "tty.sh").string() +
                              "'\" /dev/null > '" + (scratch / "tty.out").string() + "' 2>&1";
  const int status = std::system(command.c_str());
  REQUIRE(WIFEXITED(status));
  const std::string tty = read_text(scratch / "tty.out");
  INFO(tty);
  CHECK(WEXITSTATUS(status) == 0);
  CHECK(tty.find("\x1b[J") != std::string::npos);  // the block erased before it is drawn anew
  CHECK((tty.find("\x1b[1A") != std::string::npos || tty.find("\x1b[2A") != std::string::npos));  // and the cursor moved up to it
  for (const char* reward : {"hudor", "point_ot", "image_ot"})  // (also drawn in the block if it came before the run's exit)
    CHECK(count(tty, std::string("hudor-train: paper_sliding/") + reward + ": 4 episodes") >= 1);
  fs::remove_all(scratch);
}

TEST_CASE("results.sh checks its arguments before it installs, builds or runs anything") {
  const fs::path scratch = hudor::test::process_scratch_dir("hudor_test_results_script");
  const std::string script = (fs::path(HUDOR_SOURCE_DIR) / "scripts" / "results.sh").string();
  const auto results = [&](const std::string& args) {
    const std::string command = "HUDOR_RESULTS_CHECK_ONLY=1 bash '" + script + "' " + args + " > '" + (scratch / "out.txt").string() + "' 2>&1";
    const int status = std::system(command.c_str());
    return std::make_pair(WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_text(scratch / "out.txt"));
  };
  const auto [ok, ok_text] = results("--seeds '0 1 2' --training-seeds '1 2' --held-tasks card_sliding --configs 30");
  INFO(ok_text);
  CHECK(ok == 0);
  CHECK_THAT(ok_text, Catch::Contains("arguments valid"));
  for (const auto& [args, expected] : {std::pair<std::string, std::string>{"--episodes 0", "--episodes '0'"},
                                       {"--configs x", "--configs 'x'"},
                                       {"--envs 0", "--envs '0'"},
                                       {"--tasks 'paper_sliding paper'", "task 'paper'"},
                                       {"--held-tasks cards", "task 'cards'"},
                                       {"--seeds '0 -1'", "seed '-1'"},
                                       {"--hudor-base replay", "--hudor-base 'replay'"},
                                       {"--unknown", "unknown argument '--unknown'"}}) {
    const auto [code, text] = results(args);
    INFO(args << ": " << text);
    CHECK(code == 2);
    CHECK_THAT(text, Catch::Contains(expected));
  }
  fs::remove_all(scratch);
}
