// The simulated learning apps as a hostile but fair user meets them (issues 14 and 26): files that
// are folders, FIFOs or devices, outputs below regular files, folders that already hold a
// demonstration or an evaluation, runs and checkpoints that do not match, flags and task-file
// numbers beyond their bounds, checks that must come before the work, messages that must name the
// file, the field and the value, and signals. Each case names the defect it guards against. The demonstration is the fixture's (HUDOR_FIXTURE_DEMO, made
// once per ctest run by hudor-make-demo); tests that change it work on a copy.

#include <signal.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/videoio.hpp>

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

// Issue 26: the second pass, as a hostile or careless user would try the apps.

namespace {

// A copy of the task files with one field of paper_sliding.json changed.
fs::path tasks_with(const fs::path& scratch, const std::string& section, const std::string& field, const nlohmann::json& value) {
  const fs::path dir = scratch / "tasks";
  fs::create_directories(dir);
  for (const auto& e : fs::directory_iterator(fs::path(HUDOR_SOURCE_DIR) / "tasks"))
    if (e.is_regular_file()) fs::copy_file(e.path(), dir / e.path().filename(), fs::copy_options::overwrite_existing);  // not tasks/new_objects/
  nlohmann::json task = nlohmann::json::parse(read_text(dir / "paper_sliding.json"));
  task[section][field] = value;
  std::ofstream(dir / "paper_sliding.json") << task.dump(2);
  return dir;
}

std::string make_demo_command(const fs::path& out, const std::string& extra = "") {
  return quoted(HUDOR_MAKE_DEMO_EXE) + " --task paper_sliding --out " + quoted(out) + extra;
}

}  // namespace

TEST_CASE("a checkpoint of another task is refused by --resume and by hudor-eval, naming the field") {
  const fs::path scratch = scratch_dir("foreign_checkpoint");
  const Run bread_demo = run(quoted(HUDOR_MAKE_DEMO_EXE) + " --task bread_picking --out " + quoted(scratch / "bread"), scratch);
  INFO(bread_demo.err);
  REQUIRE(bread_demo.exit_code == 0);
  // The bread is small in the image: a grid of 30 puts enough query points on it.
  const Run bread = run(quoted(HUDOR_TRAIN_EXE) + " --demo " + quoted(scratch / "bread") + " --out " + quoted(scratch / "bread_run") +
                            " --episodes 1 --explore-episodes 1 --grid 30 --quiet",
                        scratch);
  INFO(bread.err);
  REQUIRE(bread.exit_code == 0);
  const fs::path paper = scratch / "runs" / "hudor";
  const Run trained = run(train(fixture_demo(), paper, 1), scratch);
  INFO(trained.err);
  REQUIRE(trained.exit_code == 0);
  // Issue 26: bread's checkpoint.bin in a paper-sliding run was resumed and evaluated with exit 0.
  for (const char* file : {"checkpoint.bin", "best_checkpoint.bin"})
    fs::copy_file(scratch / "bread_run" / file, paper / file, fs::copy_options::overwrite_existing);
  check_one_line_naming(run(train(fixture_demo(), paper, 2) + " --resume", scratch), 1,
                        {(paper / "checkpoint.bin").string(), "field 'trainer.task' = 'bread_picking'", "paper_sliding"});
  check_one_line_naming(run(quoted(HUDOR_EVAL_EXE) + " --demo " + quoted(fixture_demo()) + " --grid 10 --runs " + quoted(scratch / "runs") +
                                " --methods hudor --configs 1",
                            scratch),
                        1, {(paper / "best_checkpoint.bin").string(), "field 'trainer.task' = 'bread_picking'"});
  fs::remove_all(scratch);
}

TEST_CASE("an empty or repeated method list and numeric flags beyond their documented ranges are refused before any work") {
  const fs::path scratch = scratch_dir("flag_bounds");
  const std::string eval = quoted(HUDOR_EVAL_EXE) + " --demo " + quoted(fixture_demo()) + " --configs 1";
  // Issue 26: hudor-eval --methods "" exited 0 having done nothing.
  check_one_line_naming(run(eval + " --methods ''", scratch), 2, {"--methods ''", "names no method"});
  check_one_line_naming(run(eval + " --methods replay,,replay", scratch), 2, {"--methods 'replay,,replay'", "method 2 is empty"});
  check_one_line_naming(run(eval + " --methods replay,replay", scratch), 2, {"'replay' is given twice"});
  check_one_line_naming(run(eval + " --methods replay --area-scale 1e9", scratch), 2, {"--area-scale '1e9'", "at most 3"});
  // Issue 26: --depth-bias-mm 1e300 was accepted.
  check_one_line_naming(run(make_demo_command(scratch / "demo", " --depth-bias-mm 1e300"), scratch), 2, {"--depth-bias-mm '1e300'", "at most 100"});
  CHECK_FALSE(fs::exists(scratch / "demo"));
  fs::remove_all(scratch);
}

TEST_CASE("a task file's numbers beyond their documented ranges are refused on load naming the file, the field and the value") {
  const fs::path scratch = scratch_dir("task_bounds");
  const fs::path task_file = scratch / "tasks" / "paper_sliding.json";
  // Issue 26: residual_limit_m 1e308 and duration_s 1e308 (which ran forever) were accepted, and
  // duration_s -5 was reported as "FingertipKeyframes: time -5 does not increase".
  const std::vector<std::tuple<std::string, std::string, nlohmann::json, std::string>> cases{
      {"exploration", "residual_limit_m", 1e308, "field 'exploration.residual_limit_m' = 1e+308 is not in (0, 0.1] m"},
      {"demonstration", "duration_s", 1e308, "field 'demonstration.duration_s' = 1e+308 is not in (0, 3600] s"},
      {"demonstration", "duration_s", -5, "field 'demonstration.duration_s' = -5 is not in (0, 3600] s"},
      {"object", "surface_height_m", 3.0, "field 'object.surface_height_m' = 3 is not in [0, 0.5] m"}};
  for (const auto& [section, field, value, message] : cases) {
    INFO(section << "." << field << " = " << value.dump());
    const fs::path tasks = tasks_with(scratch, section, field, value);
    check_one_line_naming(run(make_demo_command(scratch / "demo", " --tasks " + quoted(tasks)), scratch), 1, {task_file.string(), message});
  }
  // Issue 26: a huge start area was blamed on the object's colour mask (mask_hsv).
  nlohmann::json area = nlohmann::json::parse(read_text(fs::path(HUDOR_SOURCE_DIR) / "tasks" / "paper_sliding.json"))["initial_object_area"];
  area["size_cm"] = {1e6, 15};
  const Run huge = run(quoted(HUDOR_REPLAY_EXE) + " --demo " + quoted(fixture_demo()) + " --grid 10 --tasks " + quoted(tasks_with(scratch, "initial_object_area", "size_cm", area["size_cm"])), scratch);
  check_one_line_naming(huge, 1, {task_file.string(), "field 'initial_object_area.size_cm[0]' = 1e+06 is not in [0, 50] cm"});
  CHECK(huge.err.find("mask_hsv") == std::string::npos);
  fs::remove_all(scratch);
}

TEST_CASE("every output, input and the demonstration's simulation.json are checked before the first episode or frame") {
  const fs::path scratch = scratch_dir("checks_first");
  // Issue 26: hudor-eval found that it could not write --json-out (or --out) only after every episode.
  const std::string eval = quoted(HUDOR_EVAL_EXE) + " --demo " + quoted(fixture_demo()) + " --grid 10 --methods replay --configs 3";
  const Run json_out = run(eval + " --json-out " + quoted(scratch / "missing" / "rows.jsonl"), scratch);
  check_one_line_naming(json_out, 1, {"--json-out", (scratch / "missing").string()});
  CHECK(json_out.err.find("episodes") == std::string::npos);  // no episode was played
  const Run out = run(eval + " --out /proc/hudor-eval-out", scratch);
  check_one_line_naming(out, 1, {"--out '/proc/hudor-eval-out'"});
  CHECK(out.err.find("episodes") == std::string::npos);
  // Issue 26: hudor-train read simulation.json's measure only after the whole training.
  const fs::path demo = copy_demo(scratch);
  nlohmann::json simulation = nlohmann::json::parse(read_text(demo / "simulation.json"));
  simulation.erase("measure");
  std::ofstream(demo / "simulation.json") << simulation.dump();
  const Run trained = run(train(demo, scratch / "run", 3), scratch);
  check_one_line_naming(trained, 1, {(demo / "simulation.json").string(), "'measure'"});
  CHECK(trained.err.find("episode 1") == std::string::npos);
  CHECK_FALSE(fs::exists(scratch / "run" / "train_log.csv"));
  // Issue 26: hudor-make-demo --out D/ simulated the whole demonstration, then failed and left an empty D.
  const Run slash = run(make_demo_command(fs::path((scratch / "slash").string() + "/")), scratch);
  INFO(slash.err);
  CHECK(slash.exit_code == 0);
  CHECK_NOTHROW(hudor::retarget::load_demonstration(scratch / "slash"));
  fs::remove_all(scratch);
}

TEST_CASE("messages name the file, the field and the value: a frame of another size, a truncated PNG, a FIFO or a device as a URDF, MuJoCo's text on one line") {
  const fs::path scratch = scratch_dir("messages");
  const fs::path demo = copy_demo(scratch);
  const std::string replay = quoted(HUDOR_REPLAY_EXE) + " --grid 10 --demo ";
  // Issue 26: a frame of another size named no file.
  const std::string frame3 = read_text(demo / "frames" / "000003.png");
  // A 2x2 grey PNG (written with Python's zlib).
  const unsigned char small[] = {0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48, 0x44, 0x52, 0x00, 0x00, 0x00, 0x02, 0x00, 0x00, 0x00, 0x02, 0x08, 0x02, 0x00, 0x00, 0x00, 0xfd, 0xd4, 0x9a, 0x73, 0x00, 0x00, 0x00, 0x0e, 0x49, 0x44, 0x41, 0x54, 0x78, 0xda, 0x63, 0x88, 0x02, 0x03, 0x06, 0x08, 0x05, 0x00, 0x1d, 0x96, 0x04, 0x39, 0xaf, 0xfe, 0x8c, 0x77, 0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 0xae, 0x42, 0x60, 0x82};
  std::ofstream(demo / "frames" / "000003.png", std::ios::binary).write(reinterpret_cast<const char*>(small), sizeof small);
  check_one_line_naming(run(replay + quoted(demo), scratch), 1, {(demo / "frames" / "000003.png").string(), "2x2 px", "camera.json"});
  std::ofstream(demo / "frames" / "000003.png", std::ios::binary) << frame3;
  // Issue 26: a truncated PNG printed libpng's own line before the message.
  const std::string frame2 = read_text(demo / "frames" / "000002.png");
  std::ofstream(demo / "frames" / "000002.png", std::ios::binary) << frame2.substr(0, frame2.size() / 2);
  const Run truncated = run(replay + quoted(demo), scratch);
  check_one_line_naming(truncated, 1, {(demo / "frames" / "000002.png").string(), "truncated"});
  CHECK(truncated.err.find("libpng") == std::string::npos);
  // Issue 26: a FIFO or /dev/null as a URDF was "no such file".
  REQUIRE(::mkfifo((scratch / "robot.urdf").c_str(), 0600) == 0);
  const std::string codegen = quoted(HUDOR_CODEGEN_EXE) + " --tips a --name A --out " + quoted(scratch / "a.hpp") + " --urdf ";
  check_one_line_naming(run(codegen + quoted(scratch / "robot.urdf"), scratch), 1, {(scratch / "robot.urdf").string(), "FIFO"});
  check_one_line_naming(run(codegen + "/dev/null", scratch), 1, {"/dev/null", "character device"});
  check_one_line_naming(run(replay + quoted(fixture_demo()) + " --robot /dev/null", scratch), 1, {"/dev/null", "character device"});
  // Issue 26: MuJoCo's multi-line error reached the user with a literal \x0a, naming a scratch file.
  const fs::path arm = fs::path(HUDOR_SOURCE_DIR) / "robots" / "kinova_j2n6s300.urdf";
  const Run other_robot = run(replay + quoted(fixture_demo()) + " --robot " + quoted(arm), scratch);
  check_one_line_naming(other_robot, 1, {arm.string(), "MuJoCo cannot compile"});
  CHECK(other_robot.err.find("\\x0a") == std::string::npos);
  fs::remove_all(scratch);
}

TEST_CASE("hudor-track checks its outputs' kinds before it tracks, and replaces none of them when one is refused") {
  const fs::path scratch = scratch_dir("track_first");
  // Issue 26: --contact-sheet's extension was checked after the tracks were replaced.
  const fs::path video = scratch / "clip.avi";
  {
    cv::VideoWriter writer(video.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 5.0, {64, 48}, true);
    REQUIRE(writer.isOpened());
    for (int k = 0; k < 4; ++k) writer.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar(200, 40 + 10 * k, 40)));
  }
  check_one_line_naming(run(quoted(HUDOR_TRACK_EXE) + " --video " + quoted(video) + " --hsv 100,120,80:125,255,255 --out " + quoted(scratch / "t.npy") +
                                " --contact-sheet " + quoted(scratch / "sheet.xyz"),
                            scratch),
                        1, {"--contact-sheet '" + (scratch / "sheet.xyz").string() + "'", "'.xyz'"});
  CHECK_FALSE(fs::exists(scratch / "t.npy"));
  fs::remove_all(scratch);
}
