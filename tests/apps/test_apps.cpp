// The example apps end to end: a simulated paper-sliding demonstration (hudor-make-demo) replayed
// open loop (hudor-replay --json), and the apps' refusal of bad arguments.

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "app_test_support.hpp"

using namespace hudor::test::apps;

TEST_CASE("replay of a simulated paper-sliding demonstration reports the task's measure as one JSON object") {
  const fs::path scratch = scratch_dir("replay");
  const fs::path demo = make_demo(scratch);
  const Run r = run(quoted(HUDOR_REPLAY_EXE) + " --demo " + quoted(demo) + " --json", scratch);
  INFO("stdout: " << r.out << "stderr: " << r.err);
  REQUIRE(r.exit_code == 0);
  REQUIRE(one_line(r.out));
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const nlohmann::json task = nlohmann::json::parse(read_text(fs::path(HUDOR_SOURCE_DIR) / "tasks" / "paper_sliding.json"));
  CHECK(task.at("success").at("unit") == "cm");
  CHECK(j.at("task") == "paper_sliding");
  CHECK(j.at("method") == "replay");
  const double measure = j.at("measure").get<double>();
  REQUIRE(std::isfinite(measure));
  // The sheet's displacement (cm) cannot exceed the table; success is the task file's threshold.
  CHECK(std::abs(measure) < 100.0);
  CHECK(j.at("success").get<bool>() == (measure >= task.at("success").at("threshold").get<double>()));
  const long frames = j.at("frames").get<long>();
  CHECK(frames > 0);
  const long ik_failures = j.at("ik_failures").get<long>();
  CHECK(ik_failures >= 0);
  CHECK(ik_failures <= frames);
  // The replay's IK keeps the hand's links (but the fingertips' bodies) off the table: at worst
  // grazing the 2 mm sheet where the velocity limits hold the IK short (docs/sim_tasks_gap.md).
  CHECK(j.at("min_link_table_clearance_m").get<double>() > -0.002);
  // Every refused command is reported on stderr, one line each.
  const long refused = j.at("refused_commands").get<long>();
  long refusal_lines = 0;
  for (std::size_t at = r.err.find("refused command"); at != std::string::npos; at = r.err.find("refused command", at + 1)) ++refusal_lines;
  CHECK(refused >= 0);
  CHECK(refusal_lines == refused);
  fs::remove_all(scratch);
}

TEST_CASE("hudor-replay starts from the recorded object pose, else from the seed as hudor-make-demo draws it") {
  const fs::path scratch = scratch_dir("seed_ignored");
  const fs::path demo = make_demo(scratch);
  const Run a = run(quoted(HUDOR_REPLAY_EXE) + " --demo " + quoted(demo) + " --json --seed 0", scratch);
  const Run b = run(quoted(HUDOR_REPLAY_EXE) + " --demo " + quoted(demo) + " --json --seed 7", scratch);
  INFO("stderr: " << a.err << b.err);
  REQUIRE(a.exit_code == 0);
  REQUIRE(b.exit_code == 0);
  // simulation.json holds the start, so the seed is unused and the open-loop replay repeats exactly.
  const double measure = nlohmann::json::parse(a.out).at("measure").get<double>();
  CHECK(nlohmann::json::parse(b.out).at("measure").get<double>() == measure);
  // Without it the seed draws the start as hudor-make-demo did: the demonstration's seed, the same start.
  fs::remove(demo / "simulation.json");
  const Run c = run(quoted(HUDOR_REPLAY_EXE) + " --demo " + quoted(demo) + " --json --seed 0", scratch);
  INFO("stderr: " << c.err);
  REQUIRE(c.exit_code == 0);
  CHECK(nlohmann::json::parse(c.out).at("measure").get<double>() == measure);
  fs::remove_all(scratch);
}

TEST_CASE("hudor-replay without --demo exits non-zero naming --demo") {
  const fs::path scratch = scratch_dir("no_demo");
  const Run r = run(quoted(HUDOR_REPLAY_EXE) + " --json", scratch);
  CHECK(r.exit_code != 0);
  CHECK(one_line(r.err));
  CHECK(r.err.find("--demo") != std::string::npos);
  CHECK(r.out.empty());
  fs::remove_all(scratch);
}

TEST_CASE("hudor-replay with a nonexistent demonstration folder exits non-zero naming it") {
  const fs::path scratch = scratch_dir("missing_dir");
  const fs::path missing = scratch / "no_such_demo";
  const Run r = run(quoted(HUDOR_REPLAY_EXE) + " --demo " + quoted(missing), scratch);
  CHECK(r.exit_code != 0);
  CHECK(one_line(r.err));
  CHECK(r.err.find(missing.string()) != std::string::npos);
  CHECK(r.out.empty());
  fs::remove_all(scratch);
}

TEST_CASE("hudor-replay with a folder that is no demonstration exits non-zero naming the missing file") {
  const fs::path scratch = scratch_dir("not_a_demo");
  const fs::path empty = scratch / "empty";
  fs::create_directories(empty);
  const Run r = run(quoted(HUDOR_REPLAY_EXE) + " --demo " + quoted(empty), scratch);
  CHECK(r.exit_code != 0);
  CHECK(one_line(r.err));
  CHECK(r.err.find("demonstration.json") != std::string::npos);
  fs::remove_all(scratch);
}

TEST_CASE("hudor-replay with an unknown task exits non-zero naming the task") {
  const fs::path scratch = scratch_dir("unknown_task");
  const fs::path demo = make_demo(scratch);
  const Run r = run(quoted(HUDOR_REPLAY_EXE) + " --demo " + quoted(demo) + " --task folding_laundry", scratch);
  CHECK(r.exit_code != 0);
  CHECK(one_line(r.err));
  CHECK(r.err.find("folding_laundry") != std::string::npos);
  CHECK(r.out.empty());
  fs::remove_all(scratch);
}

TEST_CASE("hudor-replay with a malformed seed exits non-zero naming the value") {
  const fs::path scratch = scratch_dir("bad_seed");
  const Run r = run(quoted(HUDOR_REPLAY_EXE) + " --demo " + quoted(scratch) + " --seed 1.5", scratch);
  CHECK(r.exit_code != 0);
  CHECK(one_line(r.err));
  CHECK(r.err.find("1.5") != std::string::npos);
  fs::remove_all(scratch);
}

TEST_CASE("hudor-make-demo refuses a negative seed or depth bias, a repeated option and a missing --out with one line each") {
  const fs::path scratch = scratch_dir("make_demo_args");
  for (const std::string& args : {std::string(" --task paper_sliding --out x --seed -1"), std::string(" --task paper_sliding --task card_sliding --out x"),
                                  std::string(" --task paper_sliding"), std::string(" --task paper_sliding --out x --depth-bias-mm -2"),
                                  std::string(" --task paper_sliding --out x --depth-bias-mm nan")}) {
    const Run r = run(quoted(HUDOR_MAKE_DEMO_EXE) + args, scratch);
    INFO(args << " -> " << r.err);
    CHECK(r.exit_code == 2);
    CHECK(one_line(r.err));
    CHECK(r.out.empty());
  }
  CHECK(!fs::exists(scratch / "x"));
  fs::remove_all(scratch);
}

TEST_CASE("hudor-replay with a malformed simulation.json exits non-zero naming the file and the field") {
  const fs::path scratch = scratch_dir("bad_simulation");
  const fs::path demo = make_demo(scratch);
  std::ofstream(demo / "simulation.json") << R"({"initial_objects": [{"body": "paper"}]})";
  const Run r = run(quoted(HUDOR_REPLAY_EXE) + " --demo " + quoted(demo), scratch);
  CHECK(r.exit_code != 0);
  CHECK(one_line(r.err));
  CHECK(r.err.find("simulation.json") != std::string::npos);
  CHECK(r.err.find("pose_world") != std::string::npos);
  CHECK(r.out.empty());
  fs::remove_all(scratch);
}
