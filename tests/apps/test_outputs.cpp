// What the apps may write, and where (issue 26): nothing of a user's is deleted or replaced (files
// named like temporaries beside and inside every output folder stay byte for byte), no shell ever
// sees a path, an input is never an output, an existing output is replaced only when the user
// asked, one writer per run folder, and a full disk is an error naming the file that leaves the
// previous outputs as they were. The demonstration is the fixture's (HUDOR_FIXTURE_DEMO).

#include <signal.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "app_test_support.hpp"
#include "process.hpp"

using namespace hudor::test::apps;

namespace {

const std::vector<std::string> k_budget{"--explore-episodes", "1", "--seed", "3", "--grid", "10", "--quiet"};

fs::path fixture_demo() {
  const fs::path demo = HUDOR_FIXTURE_DEMO;
  REQUIRE(fs::exists(demo / "demonstration.json"));
  return demo;
}

std::vector<std::string> train_args(const fs::path& demo, const fs::path& out, int episodes) {
  std::vector<std::string> a{HUDOR_TRAIN_EXE, "--demo", demo.string(), "--out", out.string(), "--episodes", std::to_string(episodes)};
  a.insert(a.end(), k_budget.begin(), k_budget.end());
  return a;
}

std::vector<std::string> codegen_args(const fs::path& out) {
  return {HUDOR_CODEGEN_EXE, "--urdf", (fs::path(HUDOR_SOURCE_DIR) / "robots" / "jaco_allegro.urdf").string(), "--tips",
          "index_tip,middle_tip,ring_tip,thumb_tip", "--name", "JacoAllegro", "--out", out.string()};
}

// The paper-sliding task's colour prompt (tasks/paper_sliding.json's object.mask_hsv).
std::string paper_hsv() {
  return nlohmann::json::parse(read_text(fs::path(HUDOR_SOURCE_DIR) / "tasks" / "paper_sliding.json"))["object"]["mask_hsv"].get<std::string>();
}

// A short video of the fixture demonstration's first frames (MPEG-4, 5 fps).
fs::path demo_video(const fs::path& dir) {
  fs::create_directories(dir);
  const fs::path file = dir / "paper.mp4";
  const cv::Mat first = cv::imread((fixture_demo() / "frames" / "000000.png").string());
  REQUIRE_FALSE(first.empty());
  cv::VideoWriter writer(file.string(), cv::VideoWriter::fourcc('m', 'p', '4', 'v'), 5.0, first.size(), true);
  REQUIRE(writer.isOpened());
  for (int k = 0; k < 8; ++k) writer.write(cv::imread((fixture_demo() / "frames" / (std::string(5, '0') + std::to_string(k) + ".png")).string()));
  return file;
}

void check_ok(const Run& r, const std::string& what) {
  INFO(what << ": stdout " << r.out << "stderr " << r.err);
  CHECK(r.exit_code == 0);
}

void check_refused(const Run& r, int exit_code, const std::vector<std::string>& parts) {
  INFO("stdout: " << r.out << "stderr: " << r.err);
  CHECK(r.exit_code == exit_code);
  CHECK(one_line(r.err));
  for (const std::string& p : parts) CHECK(r.err.find(p) != std::string::npos);
}

// The temporary folders (TemporaryFolder: <name>.hudor-<app>.<16 hex>.tmp) in dir.
std::vector<std::string> temporaries_in(const fs::path& dir) {
  std::vector<std::string> found;
  for (const std::string& name : entries(dir))
    if (name.find(".hudor") != std::string::npos && name.ends_with(".tmp") && name.find("0123456789abcdef") == std::string::npos) found.push_back(name);
  return found;
}

std::string last_line(const std::string& text) {
  const std::string trimmed = text.substr(0, text.find_last_not_of('\n') + 1);
  return trimmed.substr(trimmed.find_last_of('\n') + 1);
}

bool whole_png(const fs::path& file) {
  const std::string bytes = read_text(file);
  return bytes.starts_with("\x89PNG") && bytes.size() > 12 && bytes.compare(bytes.size() - 8, 4, "IEND") == 0;
}

}  // namespace

TEST_CASE("every app leaves a user's files named *.tmp-* beside and inside its outputs byte for byte as they were") {
  const fs::path scratch = scratch_dir("user_files");
  const fs::path out = scratch / "out";
  UserFiles user;
  // Issue 26: hudor-make-demo and hudor-train removed, recursively, any name holding .tmp-<number>-
  // whose number was no running process's: photos.tmp-2023-trip/ and report.tmp-2024-05.txt went.
  user.plant(out / "codegen");
  check_ok(run_argv(codegen_args(out / "codegen" / "jaco_allegro.hpp"), scratch), "hudor-codegen");
  user.plant(out / "retarget");
  const Run retarget = run_argv({HUDOR_RETARGET_EXE, "--demo", fixture_demo().string(), "--calibration", (fixture_demo() / "calibration.json").string(),
                                 "--out", (out / "retarget" / "trajectory.csv").string()},
                                scratch);
  INFO(retarget.err);
  CHECK((retarget.exit_code == 0 || retarget.exit_code == 3));
  const fs::path video = demo_video(scratch / "video");
  user.plant(out / "track");
  const fs::path tracks = out / "track" / "paper.npy";
  check_ok(run_argv({HUDOR_TRACK_EXE, "--video", video.string(), "--hsv", paper_hsv(), "--grid", "10", "--out", tracks.string(), "--overlay",
                     (out / "track" / "overlay.mp4").string(), "--contact-sheet", (out / "track" / "sheet.png").string()},
                    scratch),
           "hudor-track");
  check_ok(run_argv({HUDOR_REWARD_EXE, "--human", tracks.string(), "--robot", tracks.string(), "--json"}, scratch), "hudor-reward");
  user.plant(out / "demos");
  const std::vector<std::string> make{HUDOR_MAKE_DEMO_EXE, "--task", "paper_sliding", "--out", (out / "demos" / "paper").string()};
  check_ok(run_argv(make, scratch), "hudor-make-demo");
  std::vector<std::string> again(make);
  again.push_back("--force");
  check_ok(run_argv(again, scratch), "hudor-make-demo --force");
  check_ok(run_argv({HUDOR_REPLAY_EXE, "--demo", (out / "demos" / "paper").string(), "--grid", "10", "--json"}, scratch), "hudor-replay");
  check_ok(run_argv({HUDOR_GAP_EXE, "--demo", fixture_demo().string(), "--levels", "2", "--grid", "10", "--json"}, scratch), "hudor-gap");
  user.plant(out / "runs");
  user.plant(out / "runs" / "hudor");
  check_ok(run_argv(train_args(fixture_demo(), out / "runs" / "hudor", 1), scratch), "hudor-train");
  std::vector<std::string> resume = train_args(fixture_demo(), out / "runs" / "hudor", 2);
  resume.push_back("--resume");
  check_ok(run_argv(resume, scratch), "hudor-train --resume");
  user.plant(out / "eval");
  check_ok(run_argv({HUDOR_EVAL_EXE, "--demo", fixture_demo().string(), "--runs", (out / "runs").string(), "--methods", "replay,hudor", "--configs", "1",
                     "--grid", "10", "--out", (out / "eval").string(), "--json-out", (out / "eval" / "rows.jsonl").string()},
                    scratch),
           "hudor-eval");
  user.check();
  for (const char* dir : {"codegen", "retarget", "track", "demos", "runs", "runs/hudor", "eval"}) {
    INFO(dir);
    CHECK(temporaries_in(out / dir).empty());
    CHECK_FALSE(fs::exists(out / dir / "hudor.lock"));
  }
  fs::remove_all(scratch);
}

TEST_CASE("hudor-train draws its plots in an --out holding $(), backquotes, quotes, spaces and a newline, and runs nothing else") {
  const fs::path scratch = scratch_dir("shell_out");
  const std::string odd = "run $(touch INJECTED) `touch INJECTED2` 'single' \"double\" ; touch INJECTED3\nsecond line";
  const fs::path out = scratch / odd;
  // Issue 26: the plots ran gnuplot through std::system with only " and \ escaped: the shell ran
  // $(...), and gnuplot ran backquotes inside its double-quoted strings.
  RunOptions in_scratch;
  in_scratch.cwd = scratch;  // where a shell would have made its files
  const Run r = run_argv(train_args(fixture_demo(), out, 1), scratch, in_scratch);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  for (const char* plot : {"reward.png", "measure.png", "trajectory.png"}) {
    INFO(plot);
    CHECK(whole_png(out / plot));
  }
  auto names = entries(scratch);
  std::sort(names.begin(), names.end());
  CHECK(names == std::vector<std::string>{odd, "stderr.txt", "stdout.txt"});  // no INJECTED*, no temporary
  for (const char* injected : {"INJECTED", "INJECTED2", "INJECTED3"}) CHECK_FALSE(fs::exists(out / injected));
  // The kept scripts redraw the plots from their own folder, naming no path of this machine.
  CHECK(read_text(out / "reward.gp").find(scratch.string()) == std::string::npos);
  fs::remove_all(scratch);
}

TEST_CASE("an output that is an input of the same command is refused, and an existing output is replaced only with --force") {
  const fs::path scratch = scratch_dir("outputs_inputs");
  const fs::path demo = scratch / "demo";
  fs::copy(fixture_demo(), demo, fs::copy_options::recursive);
  const std::string fingertips = read_text(demo / "fingertips.csv");
  // Issue 26: hudor-retarget --out DEMO/fingertips.csv replaced the demonstration's own input.
  check_refused(run_argv({HUDOR_RETARGET_EXE, "--demo", demo.string(), "--calibration", (demo / "calibration.json").string(), "--out",
                          (demo / "fingertips.csv").string(), "--force"},
                         scratch),
                1, {"--out '" + (demo / "fingertips.csv").string() + "'", "is a file of --demo"});
  CHECK(read_text(demo / "fingertips.csv") == fingertips);
  // Issue 26: hudor-track --overlay V.mp4 with --video V.mp4 replaced the video.
  const fs::path video = demo_video(scratch / "video");
  const std::string video_bytes = read_text(video);
  const std::vector<std::string> track{HUDOR_TRACK_EXE, "--video", video.string(), "--hsv", paper_hsv(), "--grid", "10", "--out",
                                       (scratch / "t.npy").string()};
  std::vector<std::string> overlay_is_video(track);
  overlay_is_video.insert(overlay_is_video.end(), {"--overlay", video.string(), "--force"});
  check_refused(run_argv(overlay_is_video, scratch), 1, {"--overlay '" + video.string() + "' is --video"});
  CHECK(read_text(video) == video_bytes);
  // An existing tracks pair is kept without --force, replaced with it.
  check_ok(run_argv(track, scratch), "hudor-track");
  const std::string first_tracks = read_text(scratch / "t.npy");
  check_refused(run_argv(track, scratch), 1, {"--out '" + (scratch / "t.npy").string() + "' exists", "--force"});
  CHECK(read_text(scratch / "t.npy") == first_tracks);
  std::vector<std::string> forced(track);
  forced.push_back("--force");
  check_ok(run_argv(forced, scratch), "hudor-track --force");
  // hudor-codegen: a hand-written header is kept without --force; its own output, which its
  // header line proves, is regenerated; the URDF itself is never the output.
  std::ofstream(scratch / "mine.hpp") << "// my own header\n";
  check_refused(run_argv(codegen_args(scratch / "mine.hpp"), scratch), 1, {"mine.hpp", "not generated by hudor-codegen", "--force"});
  CHECK(read_text(scratch / "mine.hpp") == "// my own header\n");
  check_ok(run_argv(codegen_args(scratch / "generated.hpp"), scratch), "hudor-codegen");
  check_ok(run_argv(codegen_args(scratch / "generated.hpp"), scratch), "hudor-codegen over its own output");
  fs::copy_file(fs::path(HUDOR_SOURCE_DIR) / "robots" / "jaco_allegro.urdf", scratch / "robot.urdf");
  std::vector<std::string> over_urdf = codegen_args(scratch / "robot.urdf");
  over_urdf[2] = (scratch / "robot.urdf").string();
  over_urdf.push_back("--force");
  check_refused(run_argv(over_urdf, scratch), 1, {"--out '" + (scratch / "robot.urdf").string() + "' is --urdf"});
  // hudor-eval: the JSON rows onto a run's checkpoint, before any episode.
  check_refused(run_argv({HUDOR_EVAL_EXE, "--demo", demo.string(), "--methods", "replay", "--configs", "1", "--json-out",
                          (demo / "simulation.json").string(), "--force"},
                         scratch),
                1, {"--json-out", "is a file of --demo"});
  fs::remove_all(scratch);
}

TEST_CASE("a symbolic link named as an output is followed, never replaced") {
  const fs::path scratch = scratch_dir("symlink_out");
  fs::create_directories(scratch / "real");
  fs::create_directory_symlink("real", scratch / "link");
  // Issue 26: hudor-make-demo replaced the symbolic link --out with a folder.
  check_ok(run_argv({HUDOR_MAKE_DEMO_EXE, "--task", "paper_sliding", "--out", (scratch / "link").string()}, scratch), "hudor-make-demo");
  CHECK(fs::is_symlink(scratch / "link"));
  CHECK(fs::exists(scratch / "real" / "demonstration.json"));
  fs::remove_all(scratch);
}

TEST_CASE("one writer per folder: a second hudor-train, hudor-eval or hudor-make-demo on a folder in use is refused naming the first's pid") {
  const fs::path scratch = scratch_dir("one_writer");
  const auto held = [](const fs::path& dir) { return read_text(dir / "hudor.lock").find("\npid ") != std::string::npos; };
  // Issue 26: two trainings on one --out both exited 0; the folder held one run.
  const fs::path run = scratch / "run";
  std::string first_train;
  for (const std::string& a : train_args(fixture_demo(), run, 200)) first_train += quoted(fs::path(a)) + " ";
  const Child trainer = spawn(first_train, scratch, "train");
  REQUIRE(wait_until(trainer, [&] { return held(run); }));
  check_refused(run_argv(train_args(fixture_demo(), run, 1), scratch), 1,
                {"--out '" + run.string() + "' is in use by hudor-train (pid " + std::to_string(trainer.pid) + ")"});
  REQUIRE(wait_until(trainer, [&] { return fs::exists(run / "run.json"); }));
  ::kill(trainer.pid, SIGKILL);  // the kernel drops its lock; the next writer takes the folder over
  static_cast<void>(wait_for(trainer));
  std::vector<std::string> resume = train_args(fixture_demo(), run, 1);
  resume.push_back("--resume");
  check_ok(run_argv(resume, scratch), "hudor-train --resume after the first was killed");
  CHECK_FALSE(fs::exists(run / "hudor.lock"));

  const fs::path eval = scratch / "eval";
  const std::string eval_args = quoted(HUDOR_EVAL_EXE) + " --demo " + quoted(fixture_demo()) + " --methods replay --grid 10 --out " + quoted(eval);
  const Child evaluator = spawn(eval_args + " --configs 200", scratch, "eval");
  REQUIRE(wait_until(evaluator, [&] { return held(eval); }));
  check_refused(run_argv({HUDOR_EVAL_EXE, "--demo", fixture_demo().string(), "--methods", "replay", "--configs", "1", "--out", eval.string()}, scratch), 1,
                {"--out '" + eval.string() + "' is in use by hudor-eval (pid " + std::to_string(evaluator.pid) + ")"});
  ::kill(evaluator.pid, SIGTERM);
  const Ending stopped = wait_for(evaluator);
  INFO(stopped.err << " (signal " << stopped.signal << ")");
  CHECK(stopped.exit_code == 143);

  const fs::path demo = scratch / "demo";
  const Child maker = spawn(quoted(HUDOR_MAKE_DEMO_EXE) + " --task paper_sliding --out " + quoted(demo), scratch, "make");
  REQUIRE(wait_until(maker, [&] { return held(demo); }));
  check_refused(run_argv({HUDOR_MAKE_DEMO_EXE, "--task", "paper_sliding", "--out", demo.string(), "--force"}, scratch), 1,
                {"--out '" + demo.string() + "' is in use by hudor-make-demo (pid " + std::to_string(maker.pid) + ")"});
  const Ending made = wait_for(maker);
  INFO(made.err);
  CHECK(made.exit_code == 0);
  CHECK(fs::exists(demo / "demonstration.json"));
  CHECK_FALSE(fs::exists(demo / "hudor.lock"));
  fs::remove_all(scratch);
}

TEST_CASE("a full disk is an error naming the file: codegen, make-demo, train and eval under a file-size limit keep their previous outputs") {
  const fs::path scratch = scratch_dir("full_disk");
  fs::create_directories(scratch / "tmp");
  const RunOptions limited{.cwd = {}, .file_size_bytes = 16 * 1024, .env = {"TMPDIR=" + (scratch / "tmp").string()}};
  const auto check_failed_write = [&](const Run& r, const std::vector<std::string>& names) {
    // Issue 26: SIGXFSZ killed them with no message (exit 153), temporaries left behind.
    INFO("stdout: " << r.out << "stderr: " << r.err);
    CHECK(r.exit_code == 1);
    const std::string last = last_line(r.err);  // after hudor-train's progress lines
    CHECK(last.starts_with("hudor-"));
    bool named = false;
    for (const std::string& n : names) named = named || last.find(n) != std::string::npos;
    CHECK(named);
    CHECK(last.find("File too large") != std::string::npos);
    CHECK(entries(scratch / "tmp").empty());
  };
  // hudor-codegen: the JACO + Allegro header is far beyond 16 KiB.
  const fs::path header = scratch / "codegen" / "jaco_allegro.hpp";
  fs::create_directories(header.parent_path());
  check_ok(run_argv(codegen_args(header), scratch), "hudor-codegen");
  const std::string old_header = read_text(header);
  std::ofstream(header, std::ios::app) << "// the previous header, edited\n";
  std::vector<std::string> forced = codegen_args(header);
  forced.push_back("--force");
  check_failed_write(run_argv(forced, scratch, limited), {"jaco_allegro.hpp"});
  CHECK(read_text(header) == old_header + "// the previous header, edited\n");
  CHECK(entries(header.parent_path()).size() == 1);
  // hudor-make-demo: its frames and logs are beyond 16 KiB; the earlier demonstration stays whole.
  const fs::path demo = scratch / "demos" / "paper";
  check_ok(run_argv({HUDOR_MAKE_DEMO_EXE, "--task", "paper_sliding", "--out", demo.string()}, scratch), "hudor-make-demo");
  const std::string fingertips = read_text(demo / "fingertips.csv");
  check_failed_write(run_argv({HUDOR_MAKE_DEMO_EXE, "--task", "paper_sliding", "--seed", "1", "--out", demo.string(), "--force"}, scratch, limited),
                     {".csv", ".png", ".json", ".xml", ".urdf"});
  CHECK(read_text(demo / "fingertips.csv") == fingertips);
  CHECK(entries(scratch / "demos") == std::vector<std::string>{"paper"});
  // hudor-train: one episode, then the resume's checkpoint does not fit; the checkpoint stays the first's.
  const fs::path run = scratch / "run";
  check_ok(run_argv(train_args(fixture_demo(), run, 1), scratch), "hudor-train");
  const std::string checkpoint = read_text(run / "checkpoint.bin");
  REQUIRE(checkpoint.size() > 64 * 1024);
  std::vector<std::string> resume = train_args(fixture_demo(), run, 2);
  resume.push_back("--resume");
  RunOptions train_limit = limited;
  train_limit.file_size_bytes = 64 * 1024;  // the scene's files and the logs fit, the checkpoint does not
  check_failed_write(run_argv(resume, scratch, train_limit), {"checkpoint.bin"});
  CHECK(read_text(run / "checkpoint.bin") == checkpoint);
  CHECK(temporaries_in(run).empty());
  check_ok(run_argv(resume, scratch), "hudor-train --resume without the limit");
  // hudor-eval: steps.csv (about 5 KB a start) does not fit; eval.csv, steps.csv and the rows stay the
  // earlier evaluation's. The limit lets the scene's robot.urdf (21 KB) be written.
  const fs::path eval = scratch / "eval";
  const std::vector<std::string> evaluate{HUDOR_EVAL_EXE, "--demo", fixture_demo().string(), "--methods", "replay", "--starts", "dev", "--configs", "5", "--grid", "10",
                                          "--out", eval.string(), "--json-out", (scratch / "rows.jsonl").string(), "--force"};
  check_ok(run_argv(evaluate, scratch), "hudor-eval");
  const std::string eval_csv = read_text(eval / "eval.csv"), steps_csv = read_text(eval / "steps.csv"), rows = read_text(scratch / "rows.jsonl");
  RunOptions eval_limit = limited;
  eval_limit.file_size_bytes = 22 * 1024;
  REQUIRE(steps_csv.size() > *eval_limit.file_size_bytes);
  check_failed_write(run_argv(evaluate, scratch, eval_limit), {"steps.csv"});
  CHECK(read_text(eval / "eval.csv") == eval_csv);
  CHECK(read_text(eval / "steps.csv") == steps_csv);
  CHECK(read_text(scratch / "rows.jsonl") == rows);
  CHECK(temporaries_in(eval).empty());
  fs::remove_all(scratch);
}
