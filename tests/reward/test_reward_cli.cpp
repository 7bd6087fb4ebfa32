// hudor-reward run as a user runs it: good arguments give the library's rewards, bad ones a
// non-zero exit and one line naming the problem.

#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>

#include <nlohmann/json.hpp>

#include "hudor/reward/object_rewards.hpp"
#include "hudor/tracking/tracks_io.hpp"
#include "hudor_test_support.hpp"

namespace fs = std::filesystem;
using hudor::tracking::PointTracksd;

namespace {

struct Run {
  int status = -1;
  std::string output;  // stdout and stderr
};

Run run(const std::string& arguments) {
  const std::string command = std::string("\"") + HUDOR_REWARD_CLI + "\" " + arguments + " 2>&1";
  Run result;
  FILE* pipe = popen(command.c_str(), "r");
  REQUIRE(pipe != nullptr);
  std::array<char, 4096> buffer{};
  while (const auto n = std::fread(buffer.data(), 1, buffer.size(), pipe)) result.output.append(buffer.data(), n);
  const int status = pclose(pipe);
  result.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

fs::path dir() {
  // One directory per process: ctest runs test cases (and other build trees) in parallel.
  const auto d = fs::temp_directory_path() / ("hudor_test_reward_cli_" + std::to_string(getpid()));
  fs::create_directories(d);
  return d;
}

// An object of 40 points translated by (speed t, -speed t / 2) in frame t.
PointTracksd moving(int frames, double speed) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-30.0, 30.0);
  PointTracksd tracks(frames, 40);
  Eigen::Matrix2Xd object(2, 40);
  for (int n = 0; n < 40; ++n) object.col(n) << 240.0 + u(rng), 240.0 + u(rng);
  for (int t = 0; t < frames; ++t) tracks.frame(t) = object.colwise() + Eigen::Vector2d(speed * t, -0.5 * speed * t);
  return tracks;
}

std::string write(const std::string& name, const PointTracksd& tracks) {
  const auto file = dir() / name;
  fs::remove(hudor::tracking::visibility_path(file));
  hudor::tracking::write_tracks(file, tracks, hudor::tracking::npy::DType::float64);
  std::string quoted = "\"";
  quoted += file.string();
  return quoted + "\"";
}

Eigen::VectorXd library_rewards(const PointTracksd& human, const PointTracksd& robot,
                                const hudor::reward::RewardOptions& options = {}) {
  return hudor::reward::object_rewards(hudor::reward::object_motion(human), hudor::reward::object_motion(robot), options);
}

void check_json(const Run& r, const Eigen::VectorXd& expected) {
  REQUIRE(r.status == 0);
  const auto json = nlohmann::json::parse(r.output);  // exactly one object, nothing else
  REQUIRE(json.size() == 2);
  REQUIRE(json.at("rewards").size() == static_cast<std::size_t>(expected.size()));
  for (Eigen::Index t = 0; t < expected.size(); ++t)
    CHECK(json["rewards"][static_cast<std::size_t>(t)].get<double>() == Approx(expected(t)).margin(1e-12));
  CHECK(json.at("total").get<double>() == Approx(expected.sum()).margin(1e-9));
}

}  // namespace

TEST_CASE("hudor-reward --json prints one object with the library's rewards and their total") {
  const auto human = moving(10, 4.0), robot = moving(10, 3.0);
  check_json(run("--human " + write("h.npy", human) + " --robot " + write("r.npy", robot) + " --json"),
             library_rewards(human, robot));
}

TEST_CASE("hudor-reward prints one line per frame and the total") {
  const auto human = moving(6, 4.0);
  const auto r = run("--human " + write("h.npy", human) + " --robot " + write("r.npy", human));
  REQUIRE(r.status == 0);
  CHECK(r.output == "# frame reward\n0 0\n1 0\n2 0\n3 0\n4 0\n5 0\ntotal 0\n");
}

TEST_CASE("hudor-reward --last, --align resample and --rotation reach the reward") {
  const auto human = moving(8, 4.0), robot = moving(12, 2.0);
  hudor::reward::RewardOptions options;
  options.last_frames = 5;
  options.alignment = hudor::reward::Alignment::resample;
  options.rotation = true;
  check_json(run("--human " + write("h.npy", human) + " --robot " + write("r.npy", robot) +
                 " --last 5 --align resample --rotation --json"),
             library_rewards(human, robot, options));
}

TEST_CASE("hudor-reward scores hidden points at their estimates, as training does; --visible-only uses the visibility file beside the tracks") {
  const auto human = moving(5, 4.0);
  auto robot = moving(5, 4.0);
  robot.point(3, 7) << 9000.0, 9000.0;  // a stale estimate of a hidden point
  robot.visible(3, 7) = false;
  const std::string h = write("h.npy", human), r = write("r.npy", robot);
  const auto estimates = run("--human " + h + " --robot " + r + " --json");
  REQUIRE(estimates.status == 0);
  CHECK(nlohmann::json::parse(estimates.output)["rewards"][3].get<double>() < -100.0);
  check_json(run("--human " + h + " --robot " + r + " --visible-only --json"), Eigen::VectorXd::Zero(5));
}

TEST_CASE("hudor-reward refuses bad arguments with exit 2 and one line") {
  const auto h = write("h.npy", moving(4, 1.0));
  for (const auto& [arguments, expected] : std::initializer_list<std::pair<std::string, std::string>>{
           {"--robot " + h, "--human is required"},
           {"--human " + h, "--robot is required"},
           {"--human " + h + " --robot " + h + " --last", "option --last needs a value"},
           {"--human " + h + " --robot " + h + " --last x", "--last 'x' is not an integer in [1, 100000]"},
           {"--human " + h + " --robot " + h + " --last 1000000", "--last '1000000' is not an integer in [1, 100000]"},
           {"--human " + h + " --robot " + h + " --image-size 100000,5", "W is not an integer in [1, 65536]"},
           {"--human " + h + " --robot " + h + " --align dtw", "--align 'dtw' is not one of truncate, resample"},
           {"--human " + h + " --robot " + h + " --frobnicate", "unknown option '--frobnicate'"}}) {
    const auto r = run(arguments);
    CHECK(r.status == 2);
    CHECK_THAT(r.output, Catch::Contains(expected));
    CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);
  }
}

TEST_CASE("hudor-reward refuses unusable inputs with exit 1, naming the file and the field") {
  const auto fixtures = hudor::test::source_dir() / "tests/reward/fixtures";
  const auto h = write("h.npy", moving(4, 1.0));
  for (const auto& [file, expected] : std::initializer_list<std::pair<std::string, std::string>>{
           {"bad_nan.npy", "field 'positions': frame 2, point 1, y is nan"},
           {"bad_truncated.npy", "truncated"},
           {"bad_dtype_int64.npy", "'<i8'"},
           {"bad_empty_points.npy", "(4, 0, 2)"},
           {"bad_visibility_shape.npy", "bad_visibility_shape.vis.npy: field 'shape'"},
           {"missing.npy", "missing.npy: cannot open"}}) {
    const auto r = run("--human " + h + " --robot \"" + (fixtures / file).string() + "\"");
    CHECK(r.status == 1);
    CHECK_THAT(r.output, Catch::Contains(file) && Catch::Contains(expected));
    CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);
  }
}

TEST_CASE("hudor-reward reports frames with too few visible points instead of printing NaN") {
  auto robot = moving(4, 1.0);
  for (int n = 0; n < 40; ++n) robot.visible(2, n) = n < 2;
  const auto r = run("--human " + write("h.npy", moving(4, 1.0)) + " --robot " + write("r.npy", robot) + " --visible-only");
  CHECK(r.status == 1);
  CHECK_THAT(r.output, Catch::Contains("r.npy: field 'visible': frame 2 has 2"));
  CHECK(r.output.find("nan") == std::string::npos);
}

TEST_CASE("hudor-reward names every unknown frame, and --unknown hold scores each at the last known frame's motion") {
  auto robot = moving(6, 1.0);
  for (int n = 0; n < 40; ++n) robot.visible(2, n) = robot.visible(4, n) = false;
  const std::string human = write("h.npy", moving(6, 1.5)), robot_file = write("r.npy", robot);
  const auto refused = run("--human " + human + " --robot " + robot_file + " --visible-only");
  CHECK(refused.status == 1);
  CHECK_THAT(refused.output, Catch::Contains("frame 2 has 0") && Catch::Contains("frame 4 has 0") && Catch::Contains("--unknown hold"));
  const auto held = run("--human " + human + " --robot " + robot_file + " --visible-only --unknown hold --json");
  REQUIRE(held.status == 0);
  const auto json = nlohmann::json::parse(held.output.substr(held.output.find('{')));
  hudor::reward::MotionOptions visible_only;
  visible_only.points.use_occluded_estimates = false;
  const auto library = hudor::reward::object_rewards(hudor::reward::object_motion(moving(6, 1.5)),
                                                     hudor::reward::object_motion_holding_unknown(robot, visible_only));
  REQUIRE(json["rewards"].size() == 6);
  for (int t = 0; t < 6; ++t) CHECK(json["rewards"][static_cast<std::size_t>(t)].get<double>() == Approx(library(t)).margin(1e-12));
  // Held: frame 2 scores frame 1's motion against the human's frame 2.
  CHECK(library(2) != library(1));
  CHECK(run("--human " + human + " --robot " + robot_file + " --visible-only --unknown guess").status == 2);
}

TEST_CASE("hudor-reward refuses a folder given as a tracks file with one line naming it, never an abort") {
  const fs::path folder = dir() / "tracks_folder";
  fs::create_directories(folder);
  const std::string quoted = std::string("\"") + folder.string() + "\"";
  const auto r = run(std::string("--human ") + quoted + " --robot " + quoted);
  CHECK(r.status == 1);  // issue 14: std::ios_base::failure aborted it (exit 134)
  CHECK_THAT(r.output, Catch::Contains(folder.string()) && Catch::Contains("directory"));
  CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);
}

TEST_CASE("hudor-reward refuses a finite but huge coordinate instead of printing -inf") {
  auto robot = moving(5, 4.0);
  robot.point(3, 0) << 1e300, 1e300;  // finite, but its motion overflows
  const auto r = run(std::string("--human ") + write("h.npy", moving(5, 4.0)) + " --robot " + write("r.npy", robot) + " --json");
  CHECK(r.status == 1);  // issue 14: "-inf" and invalid JSON with exit 0
  CHECK_THAT(r.output, Catch::Contains("r.npy") && Catch::Contains("not finite"));
  CHECK(r.output.find("\"rewards\"") == std::string::npos);
  CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);
}

TEST_CASE("hudor-reward refuses a truncate alignment that would compare one robot frame with 49 human frames") {
  const std::string files = std::string("--human ") + write("h.npy", moving(49, 4.0)) + " --robot " + write("r.npy", moving(1, 4.0));
  const auto r = run(files + " --align truncate");
  CHECK(r.status == 1);  // issue 14: a perfect 0 and no warning
  CHECK_THAT(r.output, Catch::Contains("1 frame") && Catch::Contains("resample"));
  // Resampling compares the whole trajectories.
  CHECK(run(files + " --align resample").status == 0);
}

TEST_CASE("hudor-reward warns on stderr when truncation drops frames, and its JSON stays valid") {
  std::string command = std::string("\"") + HUDOR_REWARD_CLI + "\" --human ";
  command += write("h.npy", moving(49, 4.0));
  command += " --robot ";
  command += write("r.npy", moving(30, 4.0));
  command += " --json";
  const fs::path err = dir() / "stderr.txt";
  command += " 2> \"";
  command += err.string();
  command += "\"";
  FILE* pipe = popen(command.c_str(), "r");
  REQUIRE(pipe != nullptr);
  std::string out;
  std::array<char, 4096> buffer{};
  while (const auto n = std::fread(buffer.data(), 1, buffer.size(), pipe)) out.append(buffer.data(), n);
  CHECK(WEXITSTATUS(pclose(pipe)) == 0);
  CHECK(nlohmann::json::parse(out).at("rewards").size() == 30);
  std::ifstream in(err);
  const std::string warning((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CHECK_THAT(warning, Catch::Contains("warning") && Catch::Contains("first 30 frames") && Catch::Contains("49"));
}
