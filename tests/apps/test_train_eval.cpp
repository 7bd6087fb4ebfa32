// hudor-train and hudor-eval end to end on a short budget: a simulated paper-sliding
// demonstration, a training run that writes its log, checkpoint and plots, a run stopped and
// resumed that repeats the straight run exactly, the evaluation table as JSON rows, and the
// refusal of bad arguments and of runs that do not match.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "app_test_support.hpp"
#include "hudor/experiment/start_sets.hpp"

using namespace hudor::test::apps;

namespace {

const std::string k_budget = " --explore-episodes 1 --seed 3 --quiet";

// One demonstration and one 4-episode run for the whole process.
struct Fixture {
  fs::path scratch, demo, run;
  Run train;
};

const Fixture& fixture() {
  static const Fixture f = [] {
    Fixture x;
    x.scratch = scratch_dir("train_eval");
    x.demo = make_demo(x.scratch);
    x.run = x.scratch / "runs" / "hudor";
    x.train = run(quoted(HUDOR_TRAIN_EXE) + " --demo " + quoted(x.demo) + " --out " + quoted(x.run) + " --episodes 4" + k_budget, x.scratch);
    return x;
  }();
  return f;
}

std::vector<std::vector<std::string>> csv_rows(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream s(line);
    std::string cell;
    while (std::getline(s, cell, ',')) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

}  // namespace

TEST_CASE("hudor-train writes its settings, a log row per episode, a checkpoint and the plots") {
  const Fixture& f = fixture();
  INFO("stderr: " << f.train.err);
  REQUIRE(f.train.exit_code == 0);
  for (const char* file : {"run.json", "checkpoint.bin", "best_checkpoint.bin", "best.json", "train_log.csv", "trajectories.csv", "reward.png",
                           "measure.png", "trajectory.png"})
    CHECK(fs::exists(f.run / file));
  // 4 episodes hold no full window of learning episodes: the kept policy is the last one, and best.json says so.
  const nlohmann::json best = nlohmann::json::parse(read_text(f.run / "best.json"));
  CHECK(best.at("episode") == 4);
  CHECK(best.at("window") == 0);
  CHECK(best.at("selected_by").get<std::string>().find("last") != std::string::npos);
  const auto rows = csv_rows(f.run / "train_log.csv");
  REQUIRE(rows.size() == 5);
  CHECK(rows[0][0] == "episode");
  for (int e = 1; e <= 4; ++e) CHECK(rows[static_cast<std::size_t>(e)][0] == std::to_string(e));
  // The automatic scale: the first episode's total is -10 (its raw total was non-zero).
  CHECK(std::stod(rows[1][1]) == Approx(-10.0));
  const nlohmann::json settings = nlohmann::json::parse(read_text(f.run / "run.json"));
  CHECK(settings.at("task") == "paper_sliding");
  CHECK(settings.at("reward") == "hudor");
  CHECK(settings.at("episode_end") == "terminal");  // hudor-train's defaults (docs/sim_tasks_gap.md, deviation 19)
  CHECK(settings.at("exploration_noise") == "shared");
}

TEST_CASE("a run stopped after 2 episodes and resumed to 4 repeats the straight 4-episode run exactly") {
  const Fixture& f = fixture();
  REQUIRE(f.train.exit_code == 0);
  const fs::path split = f.scratch / "split";
  const std::string base = quoted(HUDOR_TRAIN_EXE) + " --demo " + quoted(f.demo) + " --out " + quoted(split) + k_budget;
  const Run first = run(base + " --episodes 2", f.scratch);
  INFO("stderr: " << first.err);
  REQUIRE(first.exit_code == 0);
  const Run resumed = run(base + " --episodes 4 --resume", f.scratch);
  INFO("stderr: " << resumed.err);
  REQUIRE(resumed.exit_code == 0);
  const auto straight = csv_rows(f.run / "train_log.csv"), continued = csv_rows(split / "train_log.csv");
  REQUIRE(continued.size() == straight.size());
  // Every column but the timings: reward, raw reward, success, measure, steps, IK, refusals, losses, step.
  for (std::size_t row = 1; row < straight.size(); ++row)
    for (const std::size_t column : {0, 1, 2, 3, 4, 5, 6, 7, 16, 17, 18}) {
      INFO("row " << row << ", column " << straight[0][column]);
      CHECK(continued[row][column] == straight[row][column]);
    }
  // progress.log: every episode's full line (timings), the resumed run's after the first's. The
  // terminal (stderr here is a file, and --quiet): the last episode's status line alone, its
  // successes over the last 4 episodes (the first run's 2 read back from the log).
  const std::string progress = read_text(split / "progress.log");
  std::size_t at = 0;
  for (const char* line : {"] episode 1/2  reward", "] episode 2/2  reward", "] episode 3/4  reward", "] episode 4/4  reward"}) {
    INFO(line << " in progress.log: " << progress);
    at = progress.find(line, at);
    REQUIRE(at != std::string::npos);
  }
  CHECK(progress.find("s/episode (physics") != std::string::npos);
  CHECK(resumed.err.find("] episode 4/4  success ") != std::string::npos);
  CHECK(resumed.err.find(" of the last 4  reward") != std::string::npos);
  CHECK(resumed.err.find("episode 3/4") == std::string::npos);
  // Resumed again to the 4 it holds: nothing to train, said so, and the log unchanged.
  const std::string log_before = read_text(split / "train_log.csv");
  const Run again = run(base + " --episodes 4 --resume", f.scratch);
  INFO("stderr: " << again.err);
  REQUIRE(again.exit_code == 0);
  CHECK((again.out + again.err).find("already holds 4 episodes") != std::string::npos);
  CHECK(read_text(split / "train_log.csv") == log_before);
}

TEST_CASE("a validated run keeps the policy whose mean action scored the highest mean reward on the validation starts") {
  const Fixture& f = fixture();
  REQUIRE(f.train.exit_code == 0);
  const fs::path out = f.scratch / "validated";
  // 1 exploring episode, then a validation on 2 starts at its end (the untrained policy) and after
  // every learning episode: 1, 2, 3 and 4.
  const Run r = run(quoted(HUDOR_TRAIN_EXE) + " --demo " + quoted(f.demo) + " --out " + quoted(out) +
                        " --episodes 4 --validate-every 1 --validate-episodes 2" + k_budget,
                    f.scratch);
  INFO("stderr: " << r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.err.find("validation after episode 4: mean reward") != std::string::npos);
  const auto rows = csv_rows(out / "validation.csv");
  REQUIRE(rows.size() == 9);
  CHECK(rows[0] == std::vector<std::string>{"episode", "start", "seed", "reward", "success", "measure"});
  double best_mean = -1e300;
  int best_episode = 0;
  for (int v = 0; v < 4; ++v) {
    const auto& a = rows[static_cast<std::size_t>(1 + 2 * v)];
    const auto& b = rows[static_cast<std::size_t>(2 + 2 * v)];
    CHECK(a[0] == std::to_string(1 + v));
    CHECK(b[0] == a[0]);
    CHECK(a[1] == "0");
    CHECK(b[1] == "1");
    CHECK(a[2] == "1000000");  // the validation starts are dev starts 0, 1, .. (experiment/start_sets.hpp)
    CHECK(b[2] == "1000001");
    CHECK(hudor::experiment::start_set_of(std::stoull(a[2])) == hudor::experiment::StartSet::dev);
    const double mean = (std::stod(a[3]) + std::stod(b[3])) / 2;
    if (mean > best_mean) {
      best_mean = mean;
      best_episode = 1 + v;
    }
  }
  const nlohmann::json best = nlohmann::json::parse(read_text(out / "best.json"));
  CHECK(best.at("episode") == best_episode);
  CHECK(best.at("validation_mean_reward").get<double>() == Approx(best_mean).epsilon(1e-6));
  CHECK(best.at("selected_by").get<std::string>().find("validation starts") != std::string::npos);
  const nlohmann::json settings = nlohmann::json::parse(read_text(out / "run.json"));
  CHECK(settings.at("validate_every") == 1);
  CHECK(settings.at("validate_episodes") == 2);
  // Validation plays the policy's mean action and teaches it nothing: the training episodes are the unvalidated run's.
  const auto plain = csv_rows(f.run / "train_log.csv"), validated = csv_rows(out / "train_log.csv");
  REQUIRE(validated.size() == plain.size());
  for (std::size_t row = 1; row < plain.size(); ++row)
    for (const std::size_t column : {0, 1, 2, 3, 4, 16, 17, 18, 19}) CHECK(validated[row][column] == plain[row][column]);
}

TEST_CASE("hudor-train draws its episodes from the train set and its validation from the dev set, never a test start") {
  const Fixture& f = fixture();
  REQUIRE(f.train.exit_code == 0);
  namespace ex = hudor::experiment;
  const fs::path out = f.scratch / "validated_sets";
  const Run r = run(quoted(HUDOR_TRAIN_EXE) + " --demo " + quoted(f.demo) + " --out " + quoted(out) +
                        " --episodes 3 --validate-every 1 --validate-episodes 3" + k_budget,
                    f.scratch);
  INFO("stderr: " << r.err);
  REQUIRE(r.exit_code == 0);
  // Every start the run drew, as its logs record them: train_log.csv's start_seed, validation.csv's seed.
  const auto log = csv_rows(out / "train_log.csv");
  REQUIRE(log.size() == 4);
  REQUIRE(log[0].back() == "start_seed");
  for (std::size_t row = 1; row < log.size(); ++row) {
    const std::uint64_t seed = std::stoull(log[row].back());
    CHECK(seed == ex::training_start_seed(3, static_cast<int>(row)));  // the run's seed (--seed 3) and episode
    CHECK(ex::start_set_of(seed) == ex::StartSet::train);
  }
  const auto validation = csv_rows(out / "validation.csv");
  REQUIRE(validation.size() == 1 + 3 * 3);  // after episodes 1 (the exploring end), 2 and 3, on 3 starts each
  for (std::size_t row = 1; row < validation.size(); ++row) CHECK(ex::start_set_of(std::stoull(validation[row][2])) == ex::StartSet::dev);
}

TEST_CASE("hudor-eval prints one JSON row per method with the protocol's fields") {
  const Fixture& f = fixture();
  REQUIRE(f.train.exit_code == 0);
  const Run r = run(quoted(HUDOR_EVAL_EXE) + " --demo " + quoted(f.demo) + " --runs " + quoted(f.scratch / "runs") +
                        " --methods replay,hudor --configs 2 --json --out " + quoted(f.scratch / "eval"),
                    f.scratch);
  INFO("stderr: " << r.err);
  REQUIRE(r.exit_code == 0);
  std::stringstream lines(r.out);
  std::string line;
  std::vector<nlohmann::json> rows;
  while (std::getline(lines, line)) rows.push_back(nlohmann::json::parse(line));
  REQUIRE(rows.size() == 2);
  CHECK(rows[0].at("method") == "replay");
  CHECK(rows[0].at("episodes_trained") == 0);
  CHECK(rows[0].at("training_seed").is_null());
  CHECK(rows[1].at("method") == "hudor");
  CHECK(rows[1].at("episodes_trained") == 4);
  CHECK(rows[1].at("checkpoint") == "best");
  CHECK(rows[1].at("training_seed") == 3);
  for (const auto& row : rows) {
    CHECK(row.at("task") == "paper_sliding");
    CHECK(row.at("start_set") == "test");  // the default
    CHECK(row.at("demo_seed") == 0);       // simulation.json's seed
    CHECK(row.at("evaluations") == 2);
    const int successes = row.at("successes").get<int>();
    CHECK(successes >= 0);
    CHECK(successes <= 2);
    // The Wilson interval of the successes in 2 (z = 1.96): for 0 of 2 [0, 0.658], 1 [0.095, 0.905], 2 [0.342, 1].
    const std::vector<double> ci = row.at("successes_ci95").get<std::vector<double>>();
    REQUIRE(ci.size() == 2);
    const double lo[] = {0.0, 0.0945, 0.3424}, hi[] = {0.6576, 0.9055, 1.0};
    CHECK(ci[0] == Approx(lo[successes]).margin(1e-4));
    CHECK(ci[1] == Approx(hi[successes]).margin(1e-4));
    CHECK(std::isfinite(row.at("measure_mean").get<double>()));
    CHECK(row.at("measure_std").get<double>() >= 0.0);
  }
  const auto eval_rows = csv_rows(f.scratch / "eval" / "eval.csv");
  REQUIRE(eval_rows.size() == 5);  // header + 2 methods x 2 configurations
  CHECK(eval_rows[0][2] == "start_set");
  for (std::size_t row = 1; row < eval_rows.size(); ++row) {
    CHECK(eval_rows[row][2] == "test");
    CHECK(hudor::experiment::start_set_of(std::stoull(eval_rows[row][4])) == hudor::experiment::StartSet::test);
  }
  // --starts dev draws the dev set's starts instead.
  const Run dev = run(quoted(HUDOR_EVAL_EXE) + " --demo " + quoted(f.demo) + " --methods replay --starts dev --configs 1 --json", f.scratch);
  INFO("stderr: " << dev.err);
  REQUIRE(dev.exit_code == 0);
  CHECK(nlohmann::json::parse(dev.out).at("start_set") == "dev");

  // steps.csv: every step of every episode, the residual within the task's limit and on its mask only.
  const auto steps = csv_rows(f.scratch / "eval" / "steps.csv");
  REQUIRE(steps.size() > 1);
  const std::vector<std::string>& header = steps[0];
  REQUIRE(header.size() == 9 + 2 * 12);
  CHECK(header[4] == "object_dx_m");
  CHECK(header[9] == "residual_index_tip_x_m");
  CHECK(header[9 + 12] == "measured_index_tip_x_m");
  std::ifstream task_file(fs::path(HUDOR_SOURCE_DIR) / "tasks" / "paper_sliding.json");
  const nlohmann::json task = nlohmann::json::parse(task_file);
  const double limit = task.at("exploration").at("residual_limit_m").get<double>();
  const std::vector<int> mask = task.at("exploration").at("offset_mask").get<std::vector<int>>();
  std::size_t replay_rows = 0, hudor_rows = 0;
  double largest = 0;
  for (std::size_t row = 1; row < steps.size(); ++row) {
    const std::vector<std::string>& cells = steps[row];
    REQUIRE(cells.size() == header.size());
    CHECK(cells[0] == "paper_sliding");
    const bool replay = cells[1] == "replay";
    (replay ? replay_rows : hudor_rows) += 1;
    for (std::size_t a = 0; a < 12; ++a) {
      const double r = std::stod(cells[9 + a]);
      CHECK(std::abs(r) <= limit + 1e-9);
      if (replay || mask[a] == 0 || cells[3] == "0") CHECK(r == 0.0);
      largest = std::max(largest, std::abs(r));
    }
    for (std::size_t c = 4; c < header.size(); ++c) CHECK(std::isfinite(std::stod(cells[c])));
  }
  CHECK(replay_rows == hudor_rows);  // the same starts, the same steps
  CHECK(replay_rows % 2 == 0);       // 2 configurations of T steps each
  CHECK(largest > 0.0);              // the policy's residual is in it
}

TEST_CASE("hudor_held, the card's held variant, trains one shared correction an episode with its training defaults, a flag overriding them") {
  const fs::path scratch = scratch_dir("train_eval_card");
  const fs::path demo = scratch / "demo";
  const Run made = run(quoted(HUDOR_MAKE_DEMO_EXE) + " --task card_sliding --seed 0 --out " + quoted(demo), scratch);
  INFO("stderr: " << made.err);
  REQUIRE(made.exit_code == 0);
  const auto train = [&](const fs::path& out, const std::string& extra) {
    return run(quoted(HUDOR_TRAIN_EXE) + " --demo " + quoted(demo) + " --out " + quoted(out) + " --episodes 3" + k_budget + extra, scratch);
  };
  const Run trained = train(scratch / "runs" / "hudor_held", " --policy held");
  INFO("stderr: " << trained.err);
  REQUIRE(trained.exit_code == 0);
  std::ifstream settings_file(scratch / "runs" / "hudor_held" / "run.json");
  const nlohmann::json settings = nlohmann::json::parse(settings_file);
  CHECK(settings.at("policy") == "held");
  CHECK(settings.at("updates_per_step") == 16);  // the held variant's defaults
  CHECK(settings.at("episode_end") == "terminal");
  const Run flagged = train(scratch / "flagged", " --policy held --updates-per-step 2 --episode-end bootstrap");
  REQUIRE(flagged.exit_code == 0);
  std::ifstream flagged_file(scratch / "flagged" / "run.json");
  const nlohmann::json flagged_settings = nlohmann::json::parse(flagged_file);
  CHECK(flagged_settings.at("updates_per_step") == 2);
  CHECK(flagged_settings.at("episode_end") == "bootstrap");

  // A held run is not the per-step hudor: hudor-eval plays it as hudor_held and refuses it under hudor.
  fs::create_directories(scratch / "wrong");
  fs::copy(scratch / "runs" / "hudor_held", scratch / "wrong" / "hudor", fs::copy_options::recursive);
  const Run wrong = run(quoted(HUDOR_EVAL_EXE) + " --demo " + quoted(demo) + " --runs " + quoted(scratch / "wrong") + " --methods hudor --configs 1",
                        scratch);
  CHECK(wrong.exit_code == 1);
  CHECK(wrong.err.find("is hudor_held") != std::string::npos);
  const Run evaluated = run(quoted(HUDOR_EVAL_EXE) + " --demo " + quoted(demo) + " --runs " + quoted(scratch / "runs") +
                                " --methods hudor_held --configs 2 --out " + quoted(scratch / "eval"),
                            scratch);
  INFO("stderr: " << evaluated.err);
  REQUIRE(evaluated.exit_code == 0);
  // From step 1 on every step commands the episode's one residual: x shared by the four fingers,
  // z too, y zero (the card's mask: x and z of every finger).
  const auto steps = csv_rows(scratch / "eval" / "steps.csv");
  REQUIRE(steps.size() > 3);
  std::vector<double> first;
  std::string episode;
  int held = 0;
  for (std::size_t row = 1; row < steps.size(); ++row) {
    const std::vector<std::string>& cells = steps[row];
    if (cells[3] == "0") continue;
    std::vector<double> r;
    for (std::size_t a = 0; a < 12; ++a) r.push_back(std::stod(cells[9 + a]));
    for (const std::size_t tip : {1u, 2u, 3u}) {
      CHECK(r[3 * tip] == r[0]);
      CHECK(r[3 * tip + 2] == r[2]);
    }
    for (std::size_t tip = 0; tip < 4; ++tip) CHECK(r[3 * tip + 1] == 0.0);
    if (cells[2] != episode) {
      episode = cells[2];
      first = r;
      CHECK(r[0] != 0.0);
    } else {
      CHECK(r == first);
      ++held;
    }
  }
  CHECK(held > 20);
}

TEST_CASE("resuming a run with other settings is refused naming the setting") {
  const Fixture& f = fixture();
  REQUIRE(f.train.exit_code == 0);
  const Run r = run(quoted(HUDOR_TRAIN_EXE) + " --demo " + quoted(f.demo) + " --out " + quoted(f.run) +
                        " --episodes 5 --resume --reward point_ot" + k_budget,
                    f.scratch);
  CHECK(r.exit_code == 1);
  CHECK(one_line(r.err));
  CHECK(r.err.find("reward") != std::string::npos);
  CHECK(r.err.find("run.json") != std::string::npos);
  // Without --resume an existing run is not overwritten.
  const Run again = run(quoted(HUDOR_TRAIN_EXE) + " --demo " + quoted(f.demo) + " --out " + quoted(f.run) + " --episodes 5" + k_budget, f.scratch);
  CHECK(again.exit_code == 1);
  CHECK(again.err.find("--resume") != std::string::npos);
  CHECK(csv_rows(f.run / "train_log.csv").size() == 5);
}

TEST_CASE("a run.json with an unknown episode_end is refused naming the file and the field") {
  const Fixture& f = fixture();
  REQUIRE(f.train.exit_code == 0);
  const fs::path runs = f.scratch / "bad_runs";
  fs::create_directories(runs);
  fs::copy(f.run, runs / "hudor", fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  nlohmann::json settings = nlohmann::json::parse(read_text(runs / "hudor" / "run.json"));
  settings["episode_end"] = "sometimes";
  std::ofstream(runs / "hudor" / "run.json") << settings.dump(2) << "\n";
  const Run r = run(quoted(HUDOR_EVAL_EXE) + " --demo " + quoted(f.demo) + " --runs " + quoted(runs) + " --methods hudor --configs 1 --out " +
                        quoted(f.scratch / "bad_eval"),
                    f.scratch);
  CHECK(r.exit_code == 1);
  CHECK(one_line(r.err));
  CHECK(r.err.find("run.json") != std::string::npos);
  CHECK(r.err.find("'episode_end'") != std::string::npos);
  CHECK(r.err.find("sometimes") != std::string::npos);
}

TEST_CASE("hudor-train and hudor-eval refuse bad arguments with one line naming the argument") {
  const fs::path scratch = scratch_dir("train_eval_args");
  struct Case {
    std::string command, names;
    int exit_code;
  };
  const std::vector<Case> cases{
      {quoted(HUDOR_TRAIN_EXE) + " --out " + quoted(scratch / "x"), "--demo", 2},
      {quoted(HUDOR_TRAIN_EXE) + " --demo " + quoted(scratch) + " --out " + quoted(scratch / "x") + " --episodes 0", "--episodes", 2},
      {quoted(HUDOR_TRAIN_EXE) + " --demo " + quoted(scratch) + " --out " + quoted(scratch / "x") + " --reward dtw", "'dtw'", 1},
      {quoted(HUDOR_TRAIN_EXE) + " --demo " + quoted(scratch / "nowhere") + " --out " + quoted(scratch / "x"), "nowhere", 2},
      {quoted(HUDOR_TRAIN_EXE) + " --demo " + quoted(scratch) + " --bogus 1", "--bogus", 2},
      {quoted(HUDOR_TRAIN_EXE) + " --demo " + quoted(scratch) + " --out " + quoted(scratch / "x") + " --episode-end forever", "'forever'", 2},
      {quoted(HUDOR_TRAIN_EXE) + " --demo " + quoted(scratch) + " --out " + quoted(scratch / "x") + " --validate-every -1", "--validate-every", 2},
      {quoted(HUDOR_TRAIN_EXE) + " --demo " + quoted(scratch) + " --out " + quoted(scratch / "x") + " --validate-episodes 0", "--validate-episodes", 2},
      {quoted(HUDOR_TRAIN_EXE) + " --demo " + quoted(scratch) + " --out " + quoted(scratch / "x") + " --validation-rule luck", "'luck'", 2},
      {quoted(HUDOR_TRAIN_EXE) + " --demo " + quoted(scratch) + " --out " + quoted(scratch / "x") + " --critic-warmup -1", "--critic-warmup", 2},
      {quoted(HUDOR_TRAIN_EXE) + " --demo " + quoted(scratch) + " --out " + quoted(scratch / "x") + " --residual-penalty -0.5", "--residual-penalty", 2},
      {quoted(HUDOR_TRAIN_EXE) + " --demo " + quoted(scratch) + " --out " + quoted(scratch / "x") + " --residual-penalty nan", "--residual-penalty", 2},
      {quoted(HUDOR_TRAIN_EXE) + " --demo " + quoted(scratch) + " --out " + quoted(scratch / "x") + " --envs 0", "--envs '0'", 2},
      {quoted(HUDOR_TRAIN_EXE) + " --demo " + quoted(scratch) + " --out " + quoted(scratch / "x") + " --envs 65", "--envs '65'", 2},
      {quoted(HUDOR_TRAIN_EXE) + " --demo " + quoted(scratch) + " --out " + quoted(scratch / "x") + " --envs two", "--envs 'two'", 2},
      {quoted(HUDOR_TRAIN_EXE) + " --demo " + quoted(scratch) + " --out " + quoted(scratch / "x") + " --envs 1.5", "--envs '1.5'", 2},
      {quoted(HUDOR_EVAL_EXE) + " --demo " + quoted(scratch) + " --methods replay,dtw", "'dtw'", 2},  // a bad command line
      {quoted(HUDOR_EVAL_EXE) + " --demo " + quoted(scratch) + " --methods hudor", "--runs", 2},
      {quoted(HUDOR_EVAL_EXE) + " --demo " + quoted(scratch) + " --configs -3", "--configs", 2},
      {quoted(HUDOR_EVAL_EXE) + " --demo " + quoted(scratch) + " --area-scale nan", "--area-scale", 2},
      // --env: sim or ros; the robot is one environment, and its options are for it only.
      {quoted(HUDOR_TRAIN_EXE) + " --demo " + quoted(scratch) + " --out " + quoted(scratch / "x") + " --env mars", "--env 'mars'", 2},
      {quoted(HUDOR_TRAIN_EXE) + " --demo " + quoted(scratch) + " --out " + quoted(scratch / "x") + " --env ros --envs 2", "--env ros", 2},
      {quoted(HUDOR_TRAIN_EXE) + " --demo " + quoted(scratch) + " --out " + quoted(scratch / "x") + " --calibration c.json", "--calibration", 2},
      {quoted(HUDOR_EVAL_EXE) + " --demo " + quoted(scratch) + " --methods replay --operator topic", "--operator", 2},
      {quoted(HUDOR_EVAL_EXE) + " --demo " + quoted(scratch) + " --env ros --methods pointcloud_bc --runs " + quoted(scratch), "pointcloud_bc", 2},
  };
  for (const Case& c : cases) {
    const Run r = run(c.command, scratch);
    INFO(c.command << "\nstderr: " << r.err);
    CHECK(r.exit_code == c.exit_code);
    CHECK(one_line(r.err));
    CHECK(r.err.find(c.names) != std::string::npos);
  }
  // A folder that is no demonstration: the missing file is named.
  const Run r = run(quoted(HUDOR_EVAL_EXE) + " --demo " + quoted(scratch) + " --methods replay --configs 1", scratch);
  CHECK(r.exit_code == 1);
  CHECK(one_line(r.err));
  CHECK(r.err.find(scratch.string()) != std::string::npos);
  fs::remove_all(scratch);
}
