// hudor-gap end to end: on paper sliding from the default demonstration the headset's depth error
// leaves the replayed pads above the sheet, so the replay (no correction) fails and a downward
// correction within the task's mask and limit succeeds; bad arguments are refused.

#include <fstream>
#include <sstream>
#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "app_test_support.hpp"

using namespace hudor::test::apps;

TEST_CASE("hudor-gap finds that paper sliding needs a downward correction the replay lacks") {
  const fs::path scratch = scratch_dir("gap");
  const fs::path demo = make_demo(scratch);
  const Run r = run(quoted(HUDOR_GAP_EXE) + " --demo " + quoted(demo) + " --levels 3 --json", scratch);
  INFO("stderr: " << r.err);
  REQUIRE(r.exit_code == 0);
  REQUIRE(one_line(r.out));
  const nlohmann::json j = nlohmann::json::parse(r.out);
  CHECK(j.at("task") == "paper_sliding");
  CHECK(j.at("axes") == nlohmann::json::array({"x", "z"}));  // the task's mask: x and z of every finger
  REQUIRE(j.at("corrections").size() == 9);
  const double limit = j.at("residual_limit_m").get<double>();
  for (const auto& c : j.at("corrections")) {
    CHECK(c.at("correction_m")[1].get<double>() == 0.0);  // y is not explored
    CHECK(std::abs(c.at("correction_m")[0].get<double>()) <= limit + 1e-12);
    CHECK(std::abs(c.at("correction_m")[2].get<double>()) <= limit + 1e-12);
  }
  // No correction is the open-loop replay: it fails. The best correction presses down and succeeds.
  CHECK_FALSE(j.at("zero").at("successes").get<int>() > 0);
  CHECK(j.at("best").at("successes").get<int>() == 1);
  CHECK(j.at("best").at("correction_m")[2].get<double>() < 0.0);
  CHECK(j.at("succeeding").get<int>() >= 1);
  // The HuDOR reward prefers a succeeding correction to the replay.
  CHECK(j.at("best_reward").at("reward_mean").get<double>() > j.at("zero").at("reward_mean").get<double>());
  fs::remove_all(scratch);
}

TEST_CASE("hudor-gap plays dev starts and writes its grid for hudor-eval's constant method, which replays its best-rewarded correction") {
  const fs::path scratch = scratch_dir("gap_constant");
  const fs::path demo = make_demo(scratch);
  const fs::path grid = scratch / "runs" / "constant" / "gap.json";
  fs::create_directories(grid.parent_path());
  const Run r = run(quoted(HUDOR_GAP_EXE) + " --demo " + quoted(demo) + " --levels 3 --starts 1 --out " + quoted(grid), scratch);
  INFO("stderr: " << r.err);
  REQUIRE(r.exit_code == 0);
  const nlohmann::json j = nlohmann::json::parse(read_text(grid));
  CHECK(j.at("format") == "hudor-gap");
  CHECK(j.at("start_set") == "dev");
  CHECK(j.at("start_seeds") == nlohmann::json::array({1000000}));  // dev start 0 (experiment/start_sets.hpp): never a test start
  CHECK(j.at("episodes") == 9);
  CHECK(j.at("demo_hash").get<std::string>().size() == 16);
  // A second grid into the same file is refused without --force.
  const Run again = run(quoted(HUDOR_GAP_EXE) + " --demo " + quoted(demo) + " --levels 3 --starts 1 --out " + quoted(grid), scratch);
  CHECK(again.exit_code == 1);
  CHECK(again.err.find("--force") != std::string::npos);
  // The constant method: the replay plus the best-rewarded correction, its grid's 9 episodes its budget.
  const Run e = run(quoted(HUDOR_EVAL_EXE) + " --demo " + quoted(demo) + " --runs " + quoted(scratch / "runs") +
                        " --methods replay,constant --starts dev --configs 1 --json",
                    scratch);
  INFO("stderr: " << e.err);
  REQUIRE(e.exit_code == 0);
  std::stringstream lines(e.out);
  std::string line;
  std::getline(lines, line);
  const nlohmann::json replay = nlohmann::json::parse(line);
  std::getline(lines, line);
  const nlohmann::json constant = nlohmann::json::parse(line);
  CHECK(replay.at("method") == "replay");
  CHECK(constant.at("method") == "constant");
  CHECK(constant.at("episodes_trained") == 9);
  CHECK(constant.at("correction_m") == j.at("best_reward").at("correction_m"));
  CHECK(constant.at("training_seed").is_null());
  // On the grid's own start the constant method repeats the grid's replay of that correction.
  CHECK(constant.at("successes") == j.at("best_reward").at("successes"));
  CHECK(constant.at("measure_mean").get<double>() == Approx(j.at("best_reward").at("measure_mean").get<double>()).margin(1e-9));
  // A training run around the constant (hudor-train --base-correction, deviation 21): run.json and
  // the evaluation's row carry the correction and the grid's episodes, the run's budget beside its own.
  const fs::path runs = scratch / "runs";
  // With deviation 22's learner settings, which run.json records.
  const Run t = run(quoted(HUDOR_TRAIN_EXE) + " --demo " + quoted(demo) + " --out " + quoted(runs / "hudor") + " --episodes 1 --explore-episodes 1 --quiet" +
                        " --base-correction " + quoted(grid) + " --critic-warmup 20 --residual-penalty 1 --validation-rule significant_gain",
                    scratch);
  INFO("stderr: " << t.err);
  REQUIRE(t.exit_code == 0);
  const nlohmann::json config = nlohmann::json::parse(read_text(runs / "hudor" / "run.json"));
  CHECK(config.at("base_correction_m") == j.at("best_reward").at("correction_m"));
  CHECK(config.at("base_correction_episodes") == 9);
  CHECK(config.at("critic_warmup_updates") == 20);
  CHECK(config.at("residual_penalty") == 1.0);
  CHECK(config.at("validation_rule") == "significant_gain");
  const Run based = run(quoted(HUDOR_EVAL_EXE) + " --demo " + quoted(demo) + " --runs " + quoted(runs) + " --methods hudor --starts dev --configs 1 --json", scratch);
  INFO("stderr: " << based.err);
  REQUIRE(based.exit_code == 0);
  const nlohmann::json row = nlohmann::json::parse(based.out.substr(0, based.out.find('\n')));
  CHECK(row.at("correction_m") == j.at("best_reward").at("correction_m"));
  CHECK(row.at("grid_episodes") == 9);
  CHECK(row.at("episodes_trained") == 1);
  // A grid of another demonstration is refused, naming the file and the field, by both apps.
  nlohmann::json other = j;
  other["demo_hash"] = "0123456789abcdef";
  std::ofstream(grid) << other.dump();
  const Run refused_train = run(quoted(HUDOR_TRAIN_EXE) + " --demo " + quoted(demo) + " --out " + quoted(runs / "hudor_other") +
                                    " --episodes 1 --quiet --base-correction " + quoted(grid),
                                scratch);
  CHECK(refused_train.exit_code == 1);
  CHECK(refused_train.err.find("gap.json") != std::string::npos);
  CHECK(refused_train.err.find("'demo_hash'") != std::string::npos);
  CHECK_FALSE(fs::exists(runs / "hudor_other" / "run.json"));
  const Run refused = run(quoted(HUDOR_EVAL_EXE) + " --demo " + quoted(demo) + " --runs " + quoted(scratch / "runs") + " --methods constant --configs 1",
                          scratch);
  CHECK(refused.exit_code == 1);
  CHECK(refused.err.find("gap.json") != std::string::npos);
  CHECK(refused.err.find("'demo_hash'") != std::string::npos);
  fs::remove_all(scratch);
}

TEST_CASE("hudor-gap refuses bad arguments with one line naming the argument") {
  const fs::path scratch = scratch_dir("gap_args");
  for (const std::string& args : {std::string(" --levels 3"), std::string(" --demo x --levels 1"), std::string(" --demo x --levels 99"),
                                  std::string(" --demo x --starts -2"), std::string(" --demo x --frobnicate")}) {
    const Run r = run(quoted(HUDOR_GAP_EXE) + args, scratch);
    INFO(args << " -> " << r.err);
    CHECK(r.exit_code == 2);
    CHECK(one_line(r.err));
    CHECK(r.out.empty());
  }
  const Run missing = run(quoted(HUDOR_GAP_EXE) + " --demo " + quoted(scratch / "no_such_demo"), scratch);
  CHECK(missing.exit_code != 0);
  CHECK(missing.err.find("no_such_demo") != std::string::npos);
  fs::remove_all(scratch);
}
