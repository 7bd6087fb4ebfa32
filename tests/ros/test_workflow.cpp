// The robot apps (hudor-train and hudor-eval --env ros, the operator being hudor-sim-robot's own
// judge on the operator topics) against hudor-sim-robot, the simulator behind the drivers' topics,
// on a ROS master on loopback, with the hudor_demo fixture's demonstration and its calibration:
// the replay through ROS against the direct simulation of the same start, a training run killed
// mid-episode resuming with logs consistent with its checkpoint while the arm's stream stops, and a
// silenced topic stopping the episode naming the topic; and the whole workflow from an empty folder:
// hudor-calibrate --live from the node's rendered marker frames, hudor-record-demo from its scripted
// human, hudor-retarget, hudor-train --env ros and hudor-eval --env ros on what they wrote.

#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "hudor/retarget/calibration.hpp"
#include "hudor/retarget/demonstration.hpp"
#include "process.hpp"
#include "ros_test_support.hpp"

namespace {

namespace fs = std::filesystem;
namespace ap = hudor::test::apps;
namespace hr = hudor::ros;
using ap::quoted;

const std::string k_task = "paper_sliding";

std::string exe(const char* path) { return quoted(path); }

// The node, started and ready (its "ready" line on stderr), stopped with SIGTERM at the end.
struct SimRobotProcess {
  SimRobotProcess(const fs::path& scratch, const std::string& extra = "") {
    child = ap::spawn(exe(HUDOR_SIM_ROBOT_EXE) + " --task " + k_task + " --seed 0 " + extra, scratch, "sim_robot");
    const bool ready = ap::wait_until(child, [&] { return ap::read_text(child.err).find(" ready: ") != std::string::npos; },
                                      std::chrono::seconds(240));
    INFO(ap::read_text(child.err));
    REQUIRE(ready);
  }
  ~SimRobotProcess() {
    if (ap::running(child)) {
      ::kill(child.pid, SIGTERM);
      static_cast<void>(ap::wait_for(child, std::chrono::seconds(30)));
    }
  }
  [[nodiscard]] std::string log() const { return ap::read_text(child.err); }
  [[nodiscard]] int count(const std::string& what) const {
    const std::string text = log();
    int n = 0;
    for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
    return n;
  }
  ap::Child child;
};

// Runs an app to its end; its output in scratch/<tag>.out/.err.
ap::Ending run_app(const std::string& command_line, const fs::path& scratch, const std::string& tag, int timeout_s = 240) {
  const ap::Child c = ap::spawn(command_line, scratch, tag);
  return ap::wait_for(c, std::chrono::seconds(timeout_s));
}

std::vector<nlohmann::json> json_lines(const std::string& text) {
  std::vector<nlohmann::json> rows;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (!line.empty() && line.front() == '{') rows.push_back(nlohmann::json::parse(line));
  return rows;
}

// steps.csv's measured fingertips (robot base frame) of one method's configuration 0, step by step.
std::vector<std::vector<double>> measured_tips(const fs::path& steps_csv, const std::string& method) {
  const std::vector<std::string> lines = ap::lines_of(steps_csv);
  REQUIRE(!lines.empty());
  std::vector<std::string> header;
  {
    std::stringstream h(lines.front());
    for (std::string cell; std::getline(h, cell, ',');) header.push_back(cell);
  }
  std::vector<std::vector<double>> out;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    std::stringstream row(lines[i]);
    std::vector<std::string> cells;
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
    if (cells.size() < 2 || cells[1] != method) continue;
    std::vector<double> tips;
    for (std::size_t c = 0; c < header.size() && c < cells.size(); ++c)
      if (header[c].rfind("measured_", 0) == 0) tips.push_back(std::stod(cells[c]));
    out.push_back(tips);
  }
  return out;
}

// The largest translation (m) and rotation (rad) between two poses.
std::pair<double, double> pose_difference(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return {(a.translation() - b.translation()).norm(), Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle()};
}

}  // namespace

TEST_CASE("workflow: calibrate, record, retarget, train and evaluate through the apps against hudor-sim-robot, from an empty folder",
          "[ros][workflow]") {
  const fs::path scratch = hudor::test::fresh_scratch_dir("workflow_all");
  hudor::test::RosMaster master;
  SimRobotProcess robot(scratch);  // its scripted human plays when the recorder subscribes

  // 1. The calibration from the node's rendered frames of the table and hand markers, the arm moved
  // through the safety layer about a pose where the hand marker faces the node's camera (found by a
  // search over the JACO's joints near the task's first replayed pose). The node's scene is the
  // fixture's (paper sliding, seed 0: the same headset errors), whose calibration.json holds the
  // scene's true H_RW and H_CW and the headset's estimate H_OW. The table marker is 40-50 px wide in
  // the node's 480 x 480 frames: its corners fix the camera's distance to about 2 cm (a run: H_CW
  // 16.5 mm and 1.2 degrees from the truth, H_RW 20.4 mm and 1.3 degrees, H_OW 0.1 mm, with the
  // markers reprojecting within 0.05 and 0.65 px), so that is the tolerance; a real set-up does
  // better with a larger marker or a nearer camera (docs/real_robot.md).
  const fs::path calibration = scratch / "calibration.json";
  const ap::Ending calibrate =
      run_app(exe(HUDOR_CALIBRATE_EXE) + " --live --start 0.0524,2.334,4.371,1.121,-0.01828,0.3405 --poses 6 --save " + quoted(scratch / "capture") +
                  " --out " + quoted(calibration),
              scratch, "calibrate");
  INFO("hudor-calibrate --live: " << calibrate.out << calibrate.err);
  REQUIRE(calibrate.exit_code == 0);
  CHECK(ap::entries(scratch / "capture" / "frames").size() == 6);
  const hudor::retarget::Calibration live = hudor::retarget::load_calibration(calibration);
  const hudor::retarget::Calibration truth = hudor::retarget::load_calibration(fs::path(HUDOR_FIXTURE_DEMO) / "calibration.json");
  REQUIRE(live.H_CW);
  const auto [base_m, base_rad] = pose_difference(live.H_RW, truth.H_RW);
  const auto [camera_m, camera_rad] = pose_difference(*live.H_CW, *truth.H_CW);
  const auto [headset_m, headset_rad] = pose_difference(live.H_OW, truth.H_OW);
  INFO("robot base " << base_m << " m, " << base_rad << " rad; camera " << camera_m << " m, " << camera_rad << " rad; headset " << headset_m << " m, "
                     << headset_rad << " rad from the scene's");
  CHECK(base_m < 0.03);
  CHECK(base_rad < 0.035);
  CHECK(camera_m < 0.025);
  CHECK(camera_rad < 0.035);
  CHECK(headset_m < 0.002);
  CHECK(headset_rad < 0.0035);

  // 2. The demonstration: the recorder listens until the node says the scripted human is done, then
  // is stopped as a user stops it (SIGINT) and keeps the recording.
  const fs::path demo = scratch / "demo";
  const ap::Child record = ap::spawn(exe(HUDOR_RECORD_DEMO_EXE) + " --out " + quoted(demo) + " --calibration " + quoted(calibration) +
                                         " --task " + k_task + " --wait 60",
                                     scratch, "record");
  const bool over = ap::wait_until(record, [&] { return robot.log().find("the demonstration is over") != std::string::npos; }, std::chrono::seconds(240));
  INFO(robot.log() << ap::read_text(record.err));
  REQUIRE(over);
  std::this_thread::sleep_for(std::chrono::seconds(1));
  REQUIRE(::kill(record.pid, SIGINT) == 0);
  const ap::Ending recorded = ap::wait_for(record, std::chrono::seconds(60));
  INFO("hudor-record-demo: " << recorded.out << recorded.err);
  REQUIRE(recorded.exit_code == 0);
  // Every fingertip sample the scripted human made while doing the task (the fixture's pinch), and
  // (the images being larger messages) nearly every frame.
  const hudor::retarget::Demonstration recorded_demo = hudor::retarget::load_demonstration(demo);
  const hudor::retarget::Demonstration fixture = hudor::retarget::load_demonstration(HUDOR_FIXTURE_DEMO);
  const auto in_pinch = static_cast<std::size_t>(std::count_if(fixture.fingertips.time_s.begin(), fixture.fingertips.time_s.end(), [&](double t) {
    return t >= fixture.pinch.start_s && t <= fixture.pinch.end_s;
  }));
  CHECK(recorded_demo.fingertips.time_s.size() == in_pinch);
  CHECK(recorded_demo.frames.time_s.size() >= fixture.frames.time_s.size() * 9 / 10);
  CHECK(recorded_demo.calibration.H_RW.isApprox(live.H_RW));

  // 3. The joint trajectory from it (the session retargets the same way).
  const ap::Ending retarget = run_app(exe(HUDOR_RETARGET_EXE) + " --demo " + quoted(demo) + " --calibration " + quoted(calibration) + " --out " +
                                          quoted(scratch / "trajectory.csv"),
                                      scratch, "retarget");
  INFO("hudor-retarget: " << retarget.out << retarget.err);
  CHECK(retarget.exit_code == 0);

  // 4. Training on the robot, a few episodes, judged by the operator (the node's ground truth).
  const fs::path runs = scratch / "runs";
  const ap::Ending train = run_app(exe(HUDOR_TRAIN_EXE) + " --env ros --operator topic --operator-timeout 60 --demo " + quoted(demo) + " --out " +
                                       quoted(runs / "hudor") + " --episodes 2 --explore-episodes 1",
                                   scratch, "train", 400);
  INFO("hudor-train --env ros: " << train.out << train.err);
  REQUIRE(train.exit_code == 0);
  CHECK(ap::lines_of(runs / "hudor" / "train_log.csv").size() == 3);

  // 5. The evaluation on the robot: the replay and the trained policy, one start each.
  const ap::Ending eval = run_app(exe(HUDOR_EVAL_EXE) + " --env ros --operator topic --operator-timeout 60 --demo " + quoted(demo) + " --runs " +
                                      quoted(runs) + " --checkpoint last --methods replay,hudor --configs 1 --json",
                                  scratch, "eval", 400);
  INFO("hudor-eval --env ros: " << eval.out << eval.err);
  REQUIRE(eval.exit_code == 0);
  const auto rows = json_lines(eval.out);
  REQUIRE(rows.size() == 2);
  for (const nlohmann::json& row : rows) {
    CHECK(row["evaluations"] == 1);
    CHECK(row["refused_commands"] == 0);
    CHECK(std::isfinite(row["measure_mean"].get<double>()));
  }
  CHECK(robot.log().find("Exception") == std::string::npos);
}

TEST_CASE("workflow: hudor-eval --env ros replays the demonstration against hudor-sim-robot, judged on the operator topics, and its measure "
          "agrees with the direct simulation's on the same start",
          "[ros][workflow]") {
  const fs::path scratch = hudor::test::fresh_scratch_dir("workflow_replay");
  hudor::test::RosMaster master;
  SimRobotProcess robot(scratch, "--no-demonstration");

  const ap::Ending eval_ros = run_app(exe(HUDOR_EVAL_EXE) + " --env ros --operator topic --operator-timeout 60 --demo " + quoted(HUDOR_FIXTURE_DEMO) +
                                          " --methods replay --configs 1 --json --out " + quoted(scratch / "eval_ros"),
                                      scratch, "eval_ros");
  INFO("hudor-eval --env ros: " << eval_ros.out << eval_ros.err);
  REQUIRE(eval_ros.exit_code == 0);
  CHECK(robot.count("operator: question") == 2);  // the scene's reset and the episode's judgement
  const ap::Ending eval_sim = run_app(exe(HUDOR_EVAL_EXE) + " --env sim --demo " + quoted(HUDOR_FIXTURE_DEMO) + " --methods replay --configs 1 --json --out " +
                                          quoted(scratch / "eval_sim"),
                                      scratch, "eval_sim");
  INFO("hudor-eval --env sim: " << eval_sim.out << eval_sim.err);
  REQUIRE(eval_sim.exit_code == 0);
  const auto ros_rows = json_lines(eval_ros.out), sim_rows = json_lines(eval_sim.out);
  REQUIRE(ros_rows.size() == 1);
  REQUIRE(sim_rows.size() == 1);
  CHECK(ros_rows[0]["method"] == "replay");
  CHECK(ros_rows[0]["evaluations"] == 1);
  CHECK(ros_rows[0]["refused_commands"] == 0);
  // The replay through ROS (the arm on the velocity stream, the frames over the topics, the
  // operator's answer from the node's ground truth) and in the simulator directly: the same start,
  // the same measure within 1 cm, and the hand at the same first targets within 5 mm. The steps in
  // between are not compared: the node's physics runs in real time and falls behind the stream on a
  // loaded machine (fingertips 3-5 cm apart mid-episode were seen under load).
  const double ros_measure = ros_rows[0]["measure_mean"].get<double>(), sim_measure = sim_rows[0]["measure_mean"].get<double>();
  INFO("replay: " << ros_measure << " cm through ROS, " << sim_measure << " cm in the simulator");
  CHECK(std::abs(ros_measure - sim_measure) < 1.0);
  const auto tips_ros = measured_tips(scratch / "eval_ros" / "steps.csv", "replay");
  const auto tips_sim = measured_tips(scratch / "eval_sim" / "steps.csv", "replay");
  REQUIRE(tips_ros.size() == tips_sim.size());
  REQUIRE(!tips_ros.empty());
  REQUIRE(tips_ros.front().size() == tips_sim.front().size());
  REQUIRE(tips_ros.front().size() >= 3);
  double first_m = 0;
  for (std::size_t i = 0; i + 2 < tips_ros.front().size(); i += 3)
    first_m = std::max(first_m, std::hypot(tips_ros.front()[i] - tips_sim.front()[i], tips_ros.front()[i + 1] - tips_sim.front()[i + 1],
                                           tips_ros.front()[i + 2] - tips_sim.front()[i + 2]));
  INFO("the largest fingertip difference at the first targets: " << first_m << " m");
  CHECK(first_m < 0.005);
}

TEST_CASE("workflow: hudor-train --env ros killed mid-episode resumes from its last checkpoint, and the arm's stream stops when it dies",
          "[ros][workflow]") {
  const fs::path scratch = hudor::test::fresh_scratch_dir("workflow_kill");
  hudor::test::RosMaster master;
  SimRobotProcess robot(scratch, "--no-demonstration");
  hr::Node spy_node("hudor_workflow_test");
  hudor::test::CommandSpy spy(spy_node);

  const fs::path out = scratch / "run";
  const std::string command = exe(HUDOR_TRAIN_EXE) + " --env ros --operator topic --operator-timeout 60 --demo " + quoted(HUDOR_FIXTURE_DEMO) + " --out " +
                              quoted(out) + " --episodes 2 --explore-episodes 1";
  const ap::Child train = ap::spawn(command, scratch, "train");
  // Episode 1 is checkpointed and episode 2 under way: its scene reset answered, its arm moving.
  const bool in_episode_2 = ap::wait_until(train, [&] { return ap::lines_of(out / "train_log.csv").size() == 2 && robot.count(": ready") >= 2; },
                                           std::chrono::seconds(240));
  INFO(ap::read_text(train.err));
  REQUIRE(in_episode_2);
  std::this_thread::sleep_for(std::chrono::seconds(3));
  REQUIRE(ap::running(train));
  const std::vector<std::string> log_before = ap::lines_of(out / "train_log.csv");
  REQUIRE(::kill(train.pid, SIGKILL) == 0);
  const double killed_s = hudor::test::CommandSpy::now();
  const ap::Ending killed = ap::wait_for(train, std::chrono::seconds(30));
  CHECK(killed.signal == SIGKILL);
  std::this_thread::sleep_for(std::chrono::seconds(1));
  // The velocity stream stops with the app: nothing arrives later than the messages already on their
  // way at the kill (0.5 s: their delivery to this process on a loaded machine), so the driver's
  // timeout (50 ms) holds the arm.
  const auto velocities = spy.velocities();
  REQUIRE(!velocities.empty());
  CHECK(velocities.back().received_s < killed_s + 0.5);
  CHECK(robot.log().find("Exception") == std::string::npos);

  const ap::Ending resumed = run_app(command + " --resume", scratch, "resume");
  INFO("resumed: " << resumed.out << resumed.err);
  REQUIRE(resumed.exit_code == 0);
  const std::vector<std::string> log_after = ap::lines_of(out / "train_log.csv");
  REQUIRE(log_after.size() == 3);
  CHECK(log_after[1] == log_before[1]);  // episode 1's row is the checkpoint's, kept as it was
  CHECK(log_after[2].rfind("2,", 0) == 0);
}

TEST_CASE("workflow: a silenced topic stops the episode and names the topic", "[ros][workflow]") {
  const fs::path scratch = hudor::test::fresh_scratch_dir("workflow_quiet");
  hudor::test::RosMaster master;
  SimRobotProcess robot(scratch, "--no-demonstration");
  hr::Node control_node("hudor_workflow_test");
  ros::Publisher control = control_node.handle().advertise<hr::StringMessage>("/hudor_sim_robot/control", 10, true);

  const ap::Child eval = ap::spawn(exe(HUDOR_EVAL_EXE) + " --env ros --operator topic --operator-timeout 60 --demo " + quoted(HUDOR_FIXTURE_DEMO) +
                                       " --methods replay --configs 1",
                                   scratch, "eval");
  REQUIRE(ap::wait_until(eval, [&] { return robot.count(": ready") >= 1; }, std::chrono::seconds(240)));
  std::this_thread::sleep_for(std::chrono::seconds(2));
  hr::StringMessage quiet;
  quiet.data = "quiet hand";
  control.publish(quiet);
  const ap::Ending ended = ap::wait_for(eval, std::chrono::seconds(60));
  INFO(ended.err);
  CHECK(ended.exit_code == 1);
  CHECK_THAT(ended.err, Catch::Contains("/allegroHand_0/joint_states went quiet"));
}
