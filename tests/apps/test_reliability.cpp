// The simulated learning apps as a hostile but fair user meets them (issue 14): files that are
// folders, outputs below regular files, folders that already hold a demonstration or an
// evaluation, runs that do not match, size arguments beyond their bounds, and signals. Each case
// names the defect it guards against. The demonstration is the fixture's (HUDOR_FIXTURE_DEMO, made
// once per ctest run by hudor-make-demo); tests that change it work on a copy.

#include <signal.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "app_test_support.hpp"
#include "hudor/retarget/demonstration.hpp"
#include "process.hpp"

using namespace hudor::test::apps;

namespace {

const std::string k_budget = " --explore-episodes 1 --seed 3 --grid 10 --quiet";

fs::path fixture_demo() {
  const fs::path demo = HUDOR_FIXTURE_DEMO;
  REQUIRE(fs::exists(demo / "demonstration.json"));
  return demo;
}

// A copy of the fixture's demonstration that a test may change.
fs::path copy_demo(const fs::path& scratch, const std::string& name = "demo") {
  const fs::path copy = scratch / name;
  fs::copy(fixture_demo(), copy, fs::copy_options::recursive);
  return copy;
}

std::string train(const fs::path& demo, const fs::path& out, int episodes) {
  return quoted(HUDOR_TRAIN_EXE) + " --demo " + quoted(demo) + " --out " + quoted(out) + " --episodes " + std::to_string(episodes) + k_budget;
}

void check_one_line_naming(const Run& r, int exit_code, const std::vector<std::string>& parts) {
  INFO("stdout: " << r.out << "stderr: " << r.err);
  CHECK(r.exit_code == exit_code);
  CHECK(one_line(r.err));
  for (const std::string& p : parts) CHECK(r.err.find(p) != std::string::npos);
}

}  // namespace

TEST_CASE("a demonstration file that is a folder is refused naming it, by replay and training alike, never with an abort") {
  const fs::path scratch = scratch_dir("file_is_folder");
  const fs::path demo = copy_demo(scratch);
  fs::remove(demo / "simulation.json");
  fs::create_directories(demo / "simulation.json");
  // Issue 14: std::ios_base::failure from reading a folder aborted both (exit 134).
  check_one_line_naming(run(quoted(HUDOR_REPLAY_EXE) + " --demo " + quoted(demo), scratch), 1, {"simulation.json", "directory"});
  fs::remove(demo / "simulation.json");
  fs::remove(demo / "calibration.json");
  fs::create_directories(demo / "calibration.json");
  check_one_line_naming(run(train(demo, scratch / "run", 1), scratch), 1, {"calibration.json", "directory"});
  fs::remove_all(scratch);
}

TEST_CASE("an output below a regular file is refused with one line by hudor-make-demo, hudor-train and hudor-eval") {
  const fs::path scratch = scratch_dir("below_file");
  std::ofstream(scratch / "plain") << "a file";
  const fs::path below = scratch / "plain" / "out";
  // Issue 14: std::filesystem_error aborted all three (exit 134).
  check_one_line_naming(run(quoted(HUDOR_MAKE_DEMO_EXE) + " --task paper_sliding --out " + quoted(below), scratch), 1, {"plain", "not a folder"});
  check_one_line_naming(run(train(fixture_demo(), below, 1), scratch), 1, {"plain", "not a folder"});
  check_one_line_naming(run(quoted(HUDOR_EVAL_EXE) + " --demo " + quoted(fixture_demo()) + " --methods replay --configs 1 --out " + quoted(below), scratch),
                        1, {"plain", "not a folder"});
  check_one_line_naming(run(quoted(HUDOR_EVAL_EXE) + " --demo " + quoted(fixture_demo()) + " --methods replay --configs 1 --json-out " +
                                quoted(below / "rows.jsonl"),
                            scratch),
                        1, {"plain", "not a folder"});
  fs::remove_all(scratch);
}

TEST_CASE("hudor-make-demo refuses a folder that holds files, and --force replaces it whole, with no stale frame") {
  const fs::path scratch = scratch_dir("make_demo_force");
  const fs::path demo = copy_demo(scratch);
  std::ofstream(demo / "frames" / "999999.png") << "a stale frame";  // as a longer earlier demonstration leaves
  std::ofstream(demo / "notes.txt") << "the user's notes";
  const std::string make = quoted(HUDOR_MAKE_DEMO_EXE) + " --task paper_sliding --seed 0 --out " + quoted(demo);
  // Issue 14: it wrote over the files and left the stale frames (the demonstration then did not load).
  check_one_line_naming(run(make, scratch), 1, {"--force", demo.string()});
  CHECK(read_text(demo / "notes.txt") == "the user's notes");
  const Run forced = run(make + " --force", scratch);
  INFO(forced.err);
  REQUIRE(forced.exit_code == 0);
  CHECK_FALSE(fs::exists(demo / "frames" / "999999.png"));
  CHECK_FALSE(fs::exists(demo / "notes.txt"));
  CHECK_NOTHROW(hudor::retarget::load_demonstration(demo));
  CHECK(entries(scratch).size() == 3);  // demo, stdout.txt, stderr.txt: no staging folder left
  fs::remove_all(scratch);
}

TEST_CASE("hudor-eval checks every run before it writes, and replaces an earlier evaluation only with --force") {
  const fs::path scratch = scratch_dir("eval_outputs");
  fs::create_directories(scratch / "eval");
  std::ofstream(scratch / "eval" / "eval.csv") << "the earlier evaluation\n";
  std::ofstream(scratch / "rows.jsonl") << "the earlier rows\n";
  const std::string eval = quoted(HUDOR_EVAL_EXE) + " --demo " + quoted(fixture_demo()) + " --grid 10 --configs 1 --out " + quoted(scratch / "eval") +
                           " --json-out " + quoted(scratch / "rows.jsonl");
  // A run that does not exist: refused before anything is written (issue 14: both files were emptied first).
  check_one_line_naming(run(eval + " --methods replay,hudor --runs " + quoted(scratch / "runs") + " --force", scratch), 1,
                        {(scratch / "runs" / "hudor" / "run.json").string()});
  CHECK(read_text(scratch / "eval" / "eval.csv") == "the earlier evaluation\n");
  CHECK(read_text(scratch / "rows.jsonl") == "the earlier rows\n");
  // Without --force an earlier evaluation is kept, with the reason.
  check_one_line_naming(run(eval + " --methods replay", scratch), 1, {"eval.csv", "--force"});
  CHECK(read_text(scratch / "eval" / "eval.csv") == "the earlier evaluation\n");
  const Run forced = run(eval + " --methods replay --force", scratch);
  INFO(forced.err);
  REQUIRE(forced.exit_code == 0);
  CHECK(lines_of(scratch / "eval" / "eval.csv").size() == 2);
  CHECK(nlohmann::json::parse(lines_of(scratch / "rows.jsonl").at(0)).at("method") == "replay");
  fs::remove_all(scratch);
}

TEST_CASE("hudor-eval prints a time estimate after its first episode") {
  const fs::path scratch = scratch_dir("eval_estimate");
  const Run r = run(quoted(HUDOR_EVAL_EXE) + " --demo " + quoted(fixture_demo()) + " --grid 10 --methods replay --configs 2", scratch);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.err.find("1 methods x 2 starts = 2 episodes") != std::string::npos);
  CHECK(r.err.find("the first episode took") != std::string::npos);
  CHECK(r.err.find("for all 2") != std::string::npos);
  fs::remove_all(scratch);
}

TEST_CASE("hudor-eval takes a run's reward from its run.json, not from its folder's name") {
  const fs::path scratch = scratch_dir("eval_reward_label");
  const Run trained = run(train(fixture_demo(), scratch / "runs" / "hudor", 1), scratch);
  INFO(trained.err);
  REQUIRE(trained.exit_code == 0);
  fs::copy(scratch / "runs" / "hudor", scratch / "runs" / "point_ot", fs::copy_options::recursive);
  // Issue 14: the HuDOR policy was evaluated and labelled as Point-OT.
  check_one_line_naming(run(quoted(HUDOR_EVAL_EXE) + " --demo " + quoted(fixture_demo()) + " --grid 10 --runs " + quoted(scratch / "runs") +
                                " --methods point_ot --configs 1",
                            scratch),
                        1, {"point_ot", "'reward' = 'hudor'"});
  fs::remove_all(scratch);
}

TEST_CASE("resuming with another demonstration is refused naming its hash, a moved copy of the same one resumes") {
  const fs::path scratch = scratch_dir("resume_demo");
  const fs::path demo = copy_demo(scratch, "demo_a");
  const Run first = run(train(demo, scratch / "run", 1), scratch);
  INFO(first.err);
  REQUIRE(first.exit_code == 0);
  CHECK(nlohmann::json::parse(read_text(scratch / "run" / "run.json")).at("demo_hash").get<std::string>().size() == 16);
  // Another demonstration: one fingertip coordinate changed by 10 um. Issue 14: it was accepted.
  const fs::path other = copy_demo(scratch, "demo_b");
  std::string fingertips = read_text(other / "fingertips.csv");
  const auto digit = fingertips.find_last_of("123456789");
  fingertips[digit] = fingertips[digit] == '9' ? '8' : static_cast<char>(fingertips[digit] + 1);
  std::ofstream(other / "fingertips.csv") << fingertips;
  check_one_line_naming(run(train(other, scratch / "run", 2) + " --resume", scratch), 1, {"run.json", "demo_hash"});
  // The same demonstration elsewhere: its hash is the same.
  fs::rename(demo, scratch / "moved");
  const Run resumed = run(train(scratch / "moved", scratch / "run", 2) + " --resume", scratch);
  INFO(resumed.err);
  CHECK(resumed.exit_code == 0);
  CHECK(lines_of(scratch / "run" / "train_log.csv").size() == 3);
  fs::remove_all(scratch);
}

TEST_CASE("size arguments beyond their bounds are refused before any work, the bound in the message") {
  const fs::path scratch = scratch_dir("bounds");
  // Issue 14: hudor-eval --configs 100000 ran for days without a word.
  check_one_line_naming(run(quoted(HUDOR_EVAL_EXE) + " --demo " + quoted(fixture_demo()) + " --methods replay --configs 100000", scratch), 2,
                        {"--configs '100000'", "[1, 1000]"});
  check_one_line_naming(run(train(fixture_demo(), scratch / "run", 100000), scratch), 2, {"--episodes '100000'", "[1, 10000]"});
  check_one_line_naming(run(quoted(HUDOR_TRAIN_EXE) + " --demo " + quoted(fixture_demo()) + " --out " + quoted(scratch / "run") + " --grid 30000",
                            scratch),
                        2, {"--grid '30000'", "[2, 500]"});
  CHECK_FALSE(fs::exists(scratch / "run"));
  fs::remove_all(scratch);
}

TEST_CASE("a task session that fails after compiling its scene leaves no scratch folder behind") {
  const fs::path scratch = scratch_dir("scratch_on_error");
  fs::create_directories(scratch / "tmp");
  fs::create_directories(scratch / "tasks");
  // A colour range that matches nothing: the human video's object is not found, after the scene is built.
  nlohmann::json task = nlohmann::json::parse(read_text(fs::path(HUDOR_SOURCE_DIR) / "tasks" / "paper_sliding.json"));
  task["object"]["mask_hsv"] = "90,250,250:91,255,255";
  std::ofstream(scratch / "tasks" / "paper_sliding.json") << task.dump(2);
  const Child c = spawn(train(fixture_demo(), scratch / "run", 1) + " --tasks " + quoted(scratch / "tasks"), scratch, "train",
                        {"TMPDIR=" + (scratch / "tmp").string()});
  const Ending e = wait_for(c);
  INFO(e.err);
  CHECK(e.exit_code == 1);
  CHECK(one_line(e.err));
  CHECK(entries(scratch / "tmp").empty());  // issue 14: hudor-train-<pid>/ was left in $TMPDIR
  fs::remove_all(scratch);
}

TEST_CASE("SIGTERM stops hudor-train after the running episode, its checkpoint and logs consistent, and --resume continues") {
  const fs::path scratch = scratch_dir("sigterm_train");
  fs::create_directories(scratch / "tmp");
  const fs::path out = scratch / "run";
  const Child c = spawn(train(fixture_demo(), out, 40), scratch, "train", {"TMPDIR=" + (scratch / "tmp").string()});
  REQUIRE(wait_until(c, [&] { return lines_of(out / "train_log.csv").size() >= 2; }));
  ::kill(c.pid, SIGTERM);
  const Ending e = wait_for(c, std::chrono::seconds(60));
  INFO(e.err);
  CHECK(e.exit_code == 143);
  CHECK(e.err.find("--resume") != std::string::npos);
  CHECK(entries(scratch / "tmp").empty());
  const std::size_t episodes = lines_of(out / "train_log.csv").size() - 1;
  CHECK(episodes < 40);
  // The checkpoint holds exactly the logged episodes: resuming to that count trains nothing more.
  const Run same = run(train(fixture_demo(), out, static_cast<int>(episodes)) + " --resume", scratch);
  INFO(same.err);
  CHECK(same.exit_code == 0);
  CHECK(same.out.find(": " + std::to_string(episodes) + " episodes") != std::string::npos);
  const Run more = run(train(fixture_demo(), out, static_cast<int>(episodes) + 1) + " --resume", scratch);
  CHECK(more.exit_code == 0);
  CHECK(lines_of(out / "train_log.csv").size() == episodes + 2);
  fs::remove_all(scratch);
}

TEST_CASE("SIGTERM stops hudor-eval between two episodes and it writes nothing") {
  const fs::path scratch = scratch_dir("sigterm_eval");
  fs::create_directories(scratch / "tmp");
  const Child c = spawn(quoted(HUDOR_EVAL_EXE) + " --demo " + quoted(fixture_demo()) + " --grid 10 --methods replay --configs 200 --out " +
                            quoted(scratch / "eval"),
                        scratch, "eval", {"TMPDIR=" + (scratch / "tmp").string()});
  REQUIRE(wait_until(c, [&] { return read_text(scratch / "eval.err").find("configuration 1/200") != std::string::npos; }));
  ::kill(c.pid, SIGTERM);
  const Ending e = wait_for(c, std::chrono::seconds(60));
  INFO(e.err);
  CHECK(e.exit_code == 143);
  CHECK(e.err.find("nothing written") != std::string::npos);
  CHECK_FALSE(fs::exists(scratch / "eval" / "eval.csv"));
  CHECK(entries(scratch / "tmp").empty());
  fs::remove_all(scratch);
}

TEST_CASE("SIGINT ends hudor-replay with its scratch folder removed") {
  const fs::path scratch = scratch_dir("sigint_replay");
  fs::create_directories(scratch / "tmp");
  const Child c = spawn(quoted(HUDOR_REPLAY_EXE) + " --demo " + quoted(fixture_demo()), scratch, "replay", {"TMPDIR=" + (scratch / "tmp").string()});
  // Once its scene is compiled in the scratch folder.
  REQUIRE(wait_until(c, [&] {
    for (const std::string& name : entries(scratch / "tmp"))
      if (fs::exists(scratch / "tmp" / name / "scene" / "scene.xml")) return true;
    return false;
  }));
  ::kill(c.pid, SIGINT);
  const Ending e = wait_for(c, std::chrono::seconds(60));
  CHECK((e.exit_code == 130 || e.exit_code == 0));  // 0: it had finished
  CHECK(entries(scratch / "tmp").empty());  // issue 14: hudor-replay-<pid>/ was left behind
  fs::remove_all(scratch);
}

TEST_CASE("hudor-replay passes the task's workspace box: fingertip targets far under the table are refused") {
  const fs::path scratch = scratch_dir("replay_workspace");
  const fs::path demo = copy_demo(scratch);
  // The headset calibrated 10 cm too high: every fingertip target lies 10 cm lower, under the table.
  nlohmann::json calibration = nlohmann::json::parse(read_text(demo / "calibration.json"));
  calibration["transforms"]["H_OW"]["translation_m"][2] = calibration["transforms"]["H_OW"]["translation_m"][2].get<double>() - 0.10;
  std::ofstream(demo / "calibration.json") << calibration.dump(2);
  const Run r = run(quoted(HUDOR_REPLAY_EXE) + " --demo " + quoted(demo) + " --json", scratch);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  // Issue 14: hudor-replay had no workspace box, so such commands went to the robot.
  CHECK(nlohmann::json::parse(r.out).at("refused_commands").get<long>() > 0);
  CHECK(r.err.find("workspace") != std::string::npos);
  fs::remove_all(scratch);
}
