// scripts/pipeline.sh's hudor_run_task, with stand-ins for the apps that record how they were
// called: a second call keeps what the first wrote, renamed aside (issue 14: it deleted the task's
// folder on every call), a failed training fails the call, and trainings that all succeed never
// fail it (wait -n missed a training that ended before it was called: 3 of 40 calls with these
// stand-ins failed).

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
                                       {"--tasks 'paper_sliding paper'", "task 'paper'"},
                                       {"--held-tasks cards", "task 'cards'"},
                                       {"--seeds '0 -1'", "seed '-1'"},
                                       {"--unknown", "unknown argument '--unknown'"}}) {
    const auto [code, text] = results(args);
    INFO(args << ": " << text);
    CHECK(code == 2);
    CHECK_THAT(text, Catch::Contains(expected));
  }
  fs::remove_all(scratch);
}
