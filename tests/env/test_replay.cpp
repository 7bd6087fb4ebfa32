#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "fake_robot.hpp"
#include "hudor/env/replay.hpp"
#include "hudor/env/safety.hpp"
#include "hudor/env/session_io.hpp"
#include "hudor_test_support.hpp"

using hudor::Configuration;
using hudor::env::RecordedSession;
using hudor::env::ReplayEnvironment;
using hudor::env::SessionRecorder;
using hudor::test::IdealArmEnvironment;
using hudor::test::TwoLinkArm;
using Q = Configuration<TwoLinkArm>;

namespace {

Q scripted_target(int step) { return Q(0.3 * std::sin(0.02 * step), 0.1 + 0.2 * std::cos(0.07 * step)); }

// Drives the ideal environment through a recorder for `steps` commands, fetching a frame every step.
RecordedSession<TwoLinkArm> record_session(int steps) {
  IdealArmEnvironment env;
  SessionRecorder recorder(env);
  recorder.reset({scripted_target(0), {}});
  recorder.camera_frame();
  for (int k = 1; k <= steps; ++k) {
    recorder.send_joint_targets(scripted_target(k));
    recorder.observe();
    recorder.camera_frame();
  }
  return recorder.take_session();
}

void check_same(const RecordedSession<TwoLinkArm>& a, const RecordedSession<TwoLinkArm>& b) {
  REQUIRE(a.joint_states.size() == b.joint_states.size());
  REQUIRE(a.frames.size() == b.frames.size());
  REQUIRE(a.commands.size() == b.commands.size());
  CHECK(a.control_period_s == b.control_period_s);
  CHECK(a.H_RW.matrix() == b.H_RW.matrix());
  CHECK(a.camera.H_CW.matrix() == b.camera.H_CW.matrix());
  CHECK(a.camera.intrinsics.fx_px == b.camera.intrinsics.fx_px);
  CHECK(a.camera.intrinsics.width_px == b.camera.intrinsics.width_px);
  for (std::size_t i = 0; i < a.joint_states.size(); ++i) {
    CHECK(a.joint_states[i].stamp_s == b.joint_states[i].stamp_s);
    CHECK(a.joint_states[i].q == b.joint_states[i].q);
    CHECK(a.joint_states[i].tip_positions == b.joint_states[i].tip_positions);
  }
  for (std::size_t i = 0; i < a.frames.size(); ++i) {
    CHECK(a.frames[i].stamp_s == b.frames[i].stamp_s);
    CHECK(a.frames[i].image == b.frames[i].image);
  }
  for (std::size_t i = 0; i < a.commands.size(); ++i) {
    CHECK(a.commands[i].stamp_s == b.commands[i].stamp_s);
    CHECK(a.commands[i].q_target == b.commands[i].q_target);
  }
}

std::filesystem::path scratch(const std::string& name) {
  const auto dir = hudor::test::binary_dir() / "test_scratch" / name;
  std::filesystem::remove_all(dir);
  return dir;
}

}  // namespace

TEST_CASE("the recorder keeps each joint state and frame once", "[env][replay]") {
  const auto session = record_session(20);
  CHECK(session.joint_states.size() == 21);
  CHECK(session.frames.size() == 11);  // the camera runs at half the control rate
  CHECK(session.commands.size() == 20);
  CHECK(session.control_period_s == IdealArmEnvironment::period_s);
}

TEST_CASE("replay reproduces a recorded session step by step", "[env][replay]") {
  const int steps = 40;
  IdealArmEnvironment live;
  SessionRecorder recorder(live);
  recorder.reset({scripted_target(0), {}});
  recorder.camera_frame();
  std::vector<hudor::env::RobotObservation<TwoLinkArm>> live_obs{live.observe()};
  std::vector<hudor::env::CameraFrame> live_frames{live.camera_frame()};
  for (int k = 1; k <= steps; ++k) {
    recorder.send_joint_targets(scripted_target(k));
    live_obs.push_back(recorder.observe());
    live_frames.push_back(recorder.camera_frame());
  }

  ReplayEnvironment<TwoLinkArm> replay(recorder.take_session());
  const auto first = replay.reset({Q::Zero(), {}});
  CHECK(first.q == live_obs[0].q);
  for (int k = 0; k <= steps; ++k) {
    if (k > 0) replay.send_joint_targets(scripted_target(k));
    const auto obs = replay.observe();
    CHECK(obs.stamp_s == live_obs[static_cast<std::size_t>(k)].stamp_s);
    CHECK(obs.q == live_obs[static_cast<std::size_t>(k)].q);
    CHECK(obs.tip_positions == live_obs[static_cast<std::size_t>(k)].tip_positions);
    CHECK(replay.camera_frame().stamp_s == live_frames[static_cast<std::size_t>(k)].stamp_s);
    CHECK(replay.camera_frame().image == live_frames[static_cast<std::size_t>(k)].image);
    CHECK(replay.time_s() == Approx(live_obs[static_cast<std::size_t>(k)].stamp_s).margin(1e-12));
  }
  REQUIRE(replay.sent_commands().size() == replay.session().commands.size());
  for (std::size_t i = 0; i < replay.sent_commands().size(); ++i) {
    CHECK(replay.sent_commands()[i].q_target == replay.session().commands[i].q_target);
    CHECK(replay.sent_commands()[i].stamp_s == Approx(replay.session().commands[i].stamp_s).margin(1e-12));
  }
  CHECK_FALSE(replay.finished());
  replay.send_joint_targets(scripted_target(steps + 1));
  CHECK(replay.finished());
}

TEST_CASE("reset rewinds the replay to the session's start", "[env][replay]") {
  ReplayEnvironment<TwoLinkArm> replay(record_session(10));
  for (int k = 1; k <= 5; ++k) replay.send_joint_targets(scripted_target(k));
  CHECK(replay.observe().q == replay.session().joint_states[5].q);
  replay.reset({Q::Zero(), {}});
  CHECK(replay.time_s() == replay.session().joint_states.front().stamp_s);
  CHECK(replay.observe().q == replay.session().joint_states.front().q);
  CHECK(replay.sent_commands().empty());
}

TEST_CASE("the safety watchdog refuses commands once a replay has run out", "[env][replay][safety]") {
  ReplayEnvironment<TwoLinkArm> replay(record_session(10));
  auto limits = hudor::env::SafetyLimits<TwoLinkArm>::from_model(IdealArmEnvironment::period_s);
  limits.max_observation_age_s = 1.5 * IdealArmEnvironment::period_s;
  hudor::env::SafetyLayer safe(replay, limits);
  safe.reset({Q::Zero(), {}});
  for (int k = 1; k <= 10; ++k) CHECK(safe.send_joint_targets(scripted_target(k)).forwarded());
  CHECK(safe.send_joint_targets(scripted_target(11)).forwarded());  // the last state is fresh
  CHECK(safe.send_joint_targets(scripted_target(12)).forwarded());  // one period old
  const auto& report = safe.send_joint_targets(scripted_target(13));  // two periods old
  CHECK(report.refused());
  CHECK(report.has(hudor::env::SafetyCheck::stale_observation));
}

TEST_CASE("a saved session loads back identical", "[env][replay][io]") {
  const auto session = record_session(12);
  const auto dir = scratch("session_roundtrip");
  hudor::env::save_session(dir, session);
  check_same(session, hudor::env::load_session<TwoLinkArm>(dir));
}

TEST_CASE("loading a session of another robot names the joint", "[env][replay][io]") {
  const auto dir = scratch("session_other_robot");
  hudor::env::save_session(dir, record_session(3));
  std::ifstream in(dir / "session.json");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  in.close();
  text.replace(text.find("\"elbow\""), 7, "\"wrist\"");
  std::ofstream(dir / "session.json") << text;
  CHECK_THROWS_WITH(hudor::env::load_session<TwoLinkArm>(dir),
                    Catch::Contains("joint_names[1]") && Catch::Contains("wrist") && Catch::Contains("session.json"));
}

TEST_CASE("a session file with a missing field names it", "[env][replay][io]") {
  const auto dir = scratch("session_missing_field");
  hudor::env::save_session(dir, record_session(3));
  std::ifstream in(dir / "session.json");
  nlohmann::json j = nlohmann::json::parse(in);
  in.close();
  j["camera"].erase("fy");
  std::ofstream(dir / "session.json") << j.dump();
  CHECK_THROWS_WITH(hudor::env::load_session<TwoLinkArm>(dir), Catch::Contains("camera.fy"));
}

TEST_CASE("a truncated frame file is reported by name", "[env][replay][io]") {
  const auto dir = scratch("session_truncated_frame");
  hudor::env::save_session(dir, record_session(3));
  std::filesystem::resize_file(dir / "frames" / "000001.ppm", 20);
  CHECK_THROWS_WITH(hudor::env::load_session<TwoLinkArm>(dir), Catch::Contains("000001.ppm"));
}

TEST_CASE("a session with stamps out of order is rejected", "[env][replay]") {
  auto session = record_session(4);
  session.joint_states[2].stamp_s = session.joint_states[1].stamp_s;
  CHECK_THROWS_WITH(ReplayEnvironment<TwoLinkArm>(session), Catch::Contains("joint_states[2]"));
}
