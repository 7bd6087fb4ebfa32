// The experiment stage's run files: the CSV logs of a training run (kept up to the checkpoint on
// resume, whatever a kill left after it), their strict re-reading for the plots and run.json with what
// a resume must match.

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "hudor/experiment/run_config.hpp"
#include "hudor/experiment/run_log.hpp"
#include "hudor_test_support.hpp"

namespace fs = std::filesystem;
namespace ex = hudor::experiment;

namespace {

std::vector<std::string> lines_of(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::string text_of(const fs::path& file) { return hudor::test::file_bytes(file); }

fs::path fresh_dir(const std::string& name) { return hudor::test::fresh_scratch_dir(name); }

void write_log(const fs::path& csv, int episodes) {
  ex::TrainingLog log(csv, 0, false);
  for (int e = 1; e <= episodes; ++e) {
    hudor::pipeline::EpisodeSummary s;
    s.episode = e;
    s.reward = -e;
    log.append(s, ex::training_start_seed(0, e));
  }
}

}  // namespace

TEST_CASE("a task file's training defaults apply where the caller gave no setting") {
  hudor::sim::TaskDescription task;
  hudor::experiment::RunConfig run;
  const hudor::experiment::RunConfig defaults;
  hudor::experiment::apply_task_training_defaults(run, task, false, false);  // no 'training' section
  CHECK(run.updates_per_step == defaults.updates_per_step);
  CHECK(run.terminal_episode_end == defaults.terminal_episode_end);
  task.updates_per_step = 16;
  task.terminal_episode_end = true;
  hudor::experiment::apply_task_training_defaults(run, task, false, false);
  CHECK(run.updates_per_step == 16);
  CHECK(run.terminal_episode_end);
  hudor::experiment::RunConfig given;
  given.updates_per_step = 2;  // as the flags set them
  given.terminal_episode_end = false;
  hudor::experiment::apply_task_training_defaults(given, task, true, true);
  CHECK(given.updates_per_step == 2);
  CHECK_FALSE(given.terminal_episode_end);
}

TEST_CASE("the held variant is one shared correction an episode with 16 updates a decision and terminal ends; per_step the paper's") {
  hudor::sim::TaskDescription task;
  task.residual_limit_m = 0.02;
  task.max_episode_steps = 120;
  const Eigen::Matrix<double, 12, 1> mask = Eigen::Matrix<double, 12, 1>::Ones();
  ex::RunConfig run;
  run.explore_episodes = 10;
  ex::apply_task_training_defaults(run, task, false, false);
  const auto per_step = ex::policy_config<4>(task, mask, run, 28);
  CHECK(per_step.action_repeat == 1);
  CHECK_FALSE(per_step.shared_axes);
  CHECK(per_step.learner.num_expl_steps == 10 * 28);
  CHECK(per_step.shared_exploration);  // the default (deviation 19)
  CHECK(per_step.terminal_episode_end);
  CHECK(ex::method_name(run) == "hudor");
  run.shared_exploration = false;
  CHECK_FALSE(ex::policy_config<4>(task, mask, run, 28).shared_exploration);  // the reference's
  run.shared_exploration = true;
  run.policy = ex::PolicyVariant::held;
  ex::apply_task_training_defaults(run, task, false, false);
  CHECK(run.updates_per_step == 16);
  CHECK(run.terminal_episode_end);
  const auto held = ex::policy_config<4>(task, mask, run, 28);
  CHECK(held.action_repeat == 28);  // one decision an episode
  CHECK(held.shared_axes);
  CHECK_FALSE(held.shared_exploration);  // shared axes explore shared already
  CHECK(held.learner.num_expl_steps == 10);
  CHECK(ex::method_name(run) == "hudor_held");
  CHECK(ex::method_name(hudor::pipeline::RewardKind::point_ot, ex::PolicyVariant::held) == "point_ot_held");
  ex::RunConfig flagged;
  flagged.policy = ex::PolicyVariant::held;
  flagged.updates_per_step = 2;
  flagged.terminal_episode_end = false;  // as --episode-end bootstrap sets it
  ex::apply_task_training_defaults(flagged, task, true, true);  // the flags win
  CHECK(flagged.updates_per_step == 2);
  CHECK_FALSE(flagged.terminal_episode_end);
}

TEST_CASE("run.json records the policy variant, the actor's smoothness and the exploration noise, absent in earlier runs meaning per_step, 0 and per_axis") {
  const fs::path dir = fresh_dir("run_json_policy");
  ex::RunConfig c;
  c.task = "card_sliding";
  c.policy = ex::PolicyVariant::held;
  c.actor_smoothness = 0.5;
  c.shared_exploration = true;
  c.write(dir / "run.json");
  const ex::RunConfig back = ex::RunConfig::read(dir / "run.json");
  CHECK(back.policy == ex::PolicyVariant::held);
  CHECK(back.actor_smoothness == 0.5);
  CHECK(back.shared_exploration);
  CHECK(back.difference(c).empty());
  ex::RunConfig per_axis = c;
  per_axis.shared_exploration = false;
  CHECK(c.difference(per_axis).find("exploration_noise") != std::string::npos);  // a resume must match it
  nlohmann::json j = nlohmann::json::parse(text_of(dir / "run.json"));
  CHECK(j.at("exploration_noise") == "shared");
  j.erase("policy");
  j.erase("actor_smoothness");
  j.erase("exploration_noise");
  std::ofstream(dir / "run.json") << j.dump();
  const ex::RunConfig earlier = ex::RunConfig::read(dir / "run.json");
  CHECK(earlier.policy == ex::PolicyVariant::per_step);
  CHECK(earlier.actor_smoothness == 0.0);
  CHECK_FALSE(earlier.shared_exploration);
  j["exploration_noise"] = "everywhere";
  std::ofstream(dir / "run.json") << j.dump();
  CHECK_THROWS_WITH(ex::RunConfig::read(dir / "run.json"), Catch::Contains("'exploration_noise'") && Catch::Contains("everywhere"));
  j.erase("exploration_noise");
  j["policy"] = "sometimes";
  std::ofstream(dir / "run.json") << j.dump();
  CHECK_THROWS_WITH(ex::RunConfig::read(dir / "run.json"), Catch::Contains("run.json") && Catch::Contains("'policy'") && Catch::Contains("sometimes"));
  j["policy"] = "per_step";
  j["actor_smoothness"] = -1;
  std::ofstream(dir / "run.json") << j.dump();
  CHECK_THROWS_WITH(ex::RunConfig::read(dir / "run.json"), Catch::Contains("'actor_smoothness'"));
}

TEST_CASE("run.json records the critic's warm-up, the residual penalty and the validation rule, absent in earlier runs meaning none, 0 and highest_mean") {
  const fs::path dir = fresh_dir("run_json_warmup");
  ex::RunConfig c;
  c.task = "bread_picking";
  c.critic_warmup_updates = 1234;
  c.residual_penalty = 0.75;
  c.validation_rule = hudor::pipeline::ValidationRule::significant_gain;
  c.write(dir / "run.json");
  const ex::RunConfig back = ex::RunConfig::read(dir / "run.json");
  CHECK(back.critic_warmup_updates == 1234);
  CHECK(back.residual_penalty == 0.75);
  CHECK(back.validation_rule == hudor::pipeline::ValidationRule::significant_gain);
  CHECK(back.difference(c).empty());
  ex::RunConfig other = c;
  other.critic_warmup_updates = 0;
  CHECK(c.difference(other).find("critic_warmup_updates") != std::string::npos);  // a resume must match it
  hudor::sim::TaskDescription task{};
  task.residual_limit_m = 0.02;
  task.max_episode_steps = 120;
  const Eigen::Matrix<double, 12, 1> mask = Eigen::Matrix<double, 12, 1>::Ones();
  CHECK(ex::policy_config<4>(task, mask, c, 20).learner.critic_warmup_updates == 1234);
  CHECK(ex::policy_config<4>(task, mask, c, 20).learner.actor_residual_penalty == 0.75);
  nlohmann::json j = nlohmann::json::parse(text_of(dir / "run.json"));
  CHECK(j.at("validation_rule") == "significant_gain");
  j.erase("critic_warmup_updates");
  j.erase("residual_penalty");
  j.erase("validation_rule");
  std::ofstream(dir / "run.json") << j.dump();
  CHECK(ex::RunConfig::read(dir / "run.json").critic_warmup_updates == 0);
  CHECK(ex::RunConfig::read(dir / "run.json").residual_penalty == 0.0);
  CHECK(ex::RunConfig::read(dir / "run.json").validation_rule == hudor::pipeline::ValidationRule::highest_mean);
  j["validation_rule"] = "luck";
  std::ofstream(dir / "run.json") << j.dump();
  CHECK_THROWS_WITH(ex::RunConfig::read(dir / "run.json"), Catch::Contains("'validation_rule' is 'luck'"));
  j.erase("validation_rule");
  j["residual_penalty"] = -2;
  std::ofstream(dir / "run.json") << j.dump();
  CHECK_THROWS_WITH(ex::RunConfig::read(dir / "run.json"), Catch::Contains("'residual_penalty'"));
  j.erase("residual_penalty");
  j["critic_warmup_updates"] = -5;
  std::ofstream(dir / "run.json") << j.dump();
  CHECK_THROWS_WITH(ex::RunConfig::read(dir / "run.json"), Catch::Contains("run.json") && Catch::Contains("'critic_warmup_updates' = -5"));
}

TEST_CASE("run.json records the parallel environments, absent in earlier runs meaning 1; a resume with another number is refused") {
  const fs::path dir = fresh_dir("run_json_envs");
  ex::RunConfig c;
  c.task = "paper_sliding";
  c.envs = 2;
  c.write(dir / "run.json");
  const ex::RunConfig back = ex::RunConfig::read(dir / "run.json");
  CHECK(back.envs == 2);
  ex::RunConfig one = c;
  one.envs = 1;
  CHECK(back.difference(one).find("envs") == 0);
  nlohmann::json j = nlohmann::json::parse(text_of(dir / "run.json"));
  j.erase("envs");
  std::ofstream(dir / "run.json") << j.dump();
  CHECK(ex::RunConfig::read(dir / "run.json").envs == 1);
  for (const int bad : {0, -2, 65}) {
    j["envs"] = bad;
    std::ofstream(dir / "run.json") << j.dump();
    CHECK_THROWS_WITH(ex::RunConfig::read(dir / "run.json"),
                      Catch::Contains("run.json") && Catch::Contains("'envs' = " + std::to_string(bad)));
  }
}

TEST_CASE("run.json records the base correction and its grid's episodes, absent in earlier runs meaning none; a resume without it is refused") {
  const fs::path dir = fresh_dir("run_json_base");
  ex::RunConfig c;
  c.task = "card_sliding";
  c.base_correction_m = Eigen::Vector3d(-0.01, 0.0, -0.02);
  c.base_correction_episodes = 250;
  c.write(dir / "run.json");
  const ex::RunConfig back = ex::RunConfig::read(dir / "run.json");
  REQUIRE(back.base_correction_m.has_value());
  CHECK(back.base_correction_m->isApprox(Eigen::Vector3d(-0.01, 0.0, -0.02)));
  CHECK(back.base_correction_episodes == 250);
  CHECK(back.difference(c).empty());
  ex::RunConfig bare = c;
  bare.base_correction_m.reset();
  bare.base_correction_episodes = 0;
  CHECK(c.difference(bare).find("base_correction") == 0);  // a resume must match it
  nlohmann::json j = nlohmann::json::parse(text_of(dir / "run.json"));
  j.erase("base_correction_m");
  j.erase("base_correction_episodes");
  std::ofstream(dir / "run.json") << j.dump();
  const ex::RunConfig earlier = ex::RunConfig::read(dir / "run.json");
  CHECK_FALSE(earlier.base_correction_m.has_value());
  CHECK(earlier.base_correction_episodes == 0);
  for (const nlohmann::json& bad : {nlohmann::json{0.01, 0.0}, nlohmann::json{0.01, "x", 0.0}, nlohmann::json("up")}) {
    j["base_correction_m"] = bad;
    std::ofstream(dir / "run.json") << j.dump();
    CHECK_THROWS_WITH(ex::RunConfig::read(dir / "run.json"), Catch::Contains("run.json") && Catch::Contains("'base_correction_m'"));
  }
}

TEST_CASE("the training log keeps the checkpoint's episodes on resume and drops later rows") {
  const fs::path csv = fresh_dir("experiment_log") / "train_log.csv";
  write_log(csv, 4);
  {
    const ex::TrainingLog resumed(csv, 3);  // the checkpoint holds 3 episodes
    CHECK(resumed.kept_rewards() == std::vector<double>{-1.0, -2.0, -3.0});  // what the best-policy selector restarts from
  }
  const auto lines = lines_of(csv);
  REQUIRE(lines.size() == 4);
  CHECK(lines[0] == ex::k_training_log_header);
  CHECK(lines[3].rfind("3,", 0) == 0);
  // A log with fewer episodes than the checkpoint is refused, naming the file, and left as it was.
  const std::string before = text_of(csv);
  CHECK_THROWS_WITH(ex::TrainingLog(csv, 5), Catch::Contains(csv.string()) && Catch::Contains("holds 3 episodes"));
  CHECK(text_of(csv) == before);
}

TEST_CASE("a line a kill cut short is dropped on resume, even one that reads as an earlier episode") {
  const fs::path csv = fresh_dir("experiment_cut") / "train_log.csv";
  write_log(csv, 12);
  { ex::TrainingLog resumed(csv, 11); }
  // Episode 12's row was being appended when the kill came: only "1" of "12,..." reached the file.
  std::ofstream(csv, std::ios::app) << "1";
  { ex::TrainingLog resumed(csv, 11); }
  const auto lines = lines_of(csv);
  REQUIRE(lines.size() == 12);
  CHECK(lines.back().rfind("11,", 0) == 0);
}

TEST_CASE("the trajectory log of a resumed run keeps its logged episodes and rewrites the human's") {
  const fs::path csv = fresh_dir("experiment_trajectories") / "trajectories.csv";
  const std::vector<Eigen::Vector2d> human{{1, 2}, {3, 4}}, robot{{5, 6}, {7, 8}};
  {
    ex::TrajectoryLog log(csv, 0, false, human);
    log.add(1, robot, robot);
    log.add(10, robot);
  }
  // A kill before the first episode's checkpoint of a resumed run (issue 14: the file was left empty).
  { ex::TrajectoryLog resumed(csv, 9, true, human); }
  auto lines = lines_of(csv);
  REQUIRE(lines.size() == 5);
  CHECK(lines[0] == ex::k_trajectory_log_header);
  CHECK(lines[1] == "0,0,1,2,,");
  CHECK(lines[3] == "1,0,5,6,5,6");
  // Resumed again, from the same file: nothing lost.
  { ex::TrajectoryLog again(csv, 9, true, human); }
  CHECK(lines_of(csv) == lines);
}

TEST_CASE("a resumed log that is missing, not a log, or has a malformed row is refused naming the file and line") {
  const fs::path dir = fresh_dir("experiment_bad_log");
  CHECK_THROWS_WITH(ex::TrainingLog(dir / "train_log.csv", 2), Catch::Contains("train_log.csv") && Catch::Contains("missing"));
  std::ofstream(dir / "train_log.csv") << "";
  CHECK_THROWS_WITH(ex::TrainingLog(dir / "train_log.csv", 2), Catch::Contains("line 1 is not the header"));
  std::ofstream(dir / "train_log.csv") << ex::k_training_log_header << "\nx,1\n";
  CHECK_THROWS_WITH(ex::TrainingLog(dir / "train_log.csv", 2), Catch::Contains("line 2"));
  fs::create_directories(dir / "folder.csv");
  CHECK_THROWS_WITH(ex::TrainingLog(dir / "folder.csv", 2), Catch::Contains("folder.csv") && Catch::Contains("directory"));
}

TEST_CASE("a log value that is not a finite number is refused for the plots, naming the line and column") {
  const fs::path csv = fresh_dir("experiment_plot_values") / "train_log.csv";
  write_log(csv, 2);
  std::string text = text_of(csv);
  text.replace(text.find("\n2,-2,") + 1, 5, "2,nan,");
  std::ofstream(csv) << text;
  const ex::LogRows rows = ex::read_log(csv, ex::k_training_log_header, 1);
  CHECK_THROWS_WITH(ex::log_number(csv, rows, 1, 1, "reward"), Catch::Contains("line 3") && Catch::Contains("'reward'"));
}

TEST_CASE("the validation log keeps the validations of the checkpoint's episodes and refuses an incomplete one") {
  const fs::path csv = fresh_dir("experiment_validation") / "validation.csv";
  {
    ex::ValidationLog log(csv, 0, false, 2);
    CHECK(log.kept_means().empty());
    log.append(5, {{0, 1000000, -4.0, false, 0.1}, {1, 1000001, -2.0, true, 3.5}});
    log.append(10, {{0, 1000000, -1.0, true, 4.0}, {1, 1000001, -3.0, false, 0.0}});
  }
  {
    // The checkpoint holds 9 episodes (a kill came after episode 10's validation, before its checkpoint).
    const ex::ValidationLog resumed(csv, 9, true, 2);
    REQUIRE(resumed.kept_means().size() == 1);
    CHECK(resumed.kept_means()[0].episode == 5);
    CHECK(resumed.kept_means()[0].mean_reward == Approx(-3.0));  // what the validation selector restarts from
    CHECK(resumed.kept_means()[0].successes == 1);
    CHECK(resumed.kept_means()[0].episodes == 2);
    CHECK(resumed.kept_means()[0].mean_measure == Approx(1.8));
  }
  auto lines = lines_of(csv);
  REQUIRE(lines.size() == 3);
  CHECK(lines[0] == ex::k_validation_log_header);
  CHECK(lines[2] == "5,1,1000001,-2,1,3.5");
  // A validation with fewer rows than the run's starts is refused naming the file and the line.
  std::ofstream(csv, std::ios::app) << "7,0,1000000,-1,0,0\n";
  CHECK_THROWS_WITH(ex::ValidationLog(csv, 9, true, 2), Catch::Contains(csv.string()) && Catch::Contains("line 4") && Catch::Contains("1 rows"));
}

TEST_CASE("a validation's mean is the one the run keeps, logs and plots: reward, measure, successes") {
  const ex::ValidationMean m = ex::validation_mean(25, {{0, 1000000, -4.0, false, -7.0}, {1, 1000001, -2.0, true, 6.0}, {2, 1000002, -3.0, true, 4.0}});
  CHECK(m.episode == 25);
  CHECK(m.episodes == 3);
  CHECK(m.successes == 2);
  CHECK(m.mean_reward == Approx(-3.0));
  CHECK(m.mean_measure == Approx(1.0));
  CHECK(m.rewards == std::vector<double>{-4.0, -2.0, -3.0});  // in the starts' order, for a paired rule
  const ex::ValidationMean none = ex::validation_mean(5, {});
  CHECK(none.episodes == 0);
  CHECK(none.mean_reward == 0.0);
  // Read back from the log, the rows group by the policy's episode in file order.
  const fs::path csv = fresh_dir("experiment_validation_read") / "validation.csv";
  {
    ex::ValidationLog log(csv, 0, false, 2);
    log.append(5, {{0, 1000000, -4.0, false, 0.5}, {1, 1000001, -2.0, true, 3.5}});
    log.append(10, {{0, 1000000, -1.0, true, 4.0}, {1, 1000001, -3.0, false, 0.0}});
  }
  const auto groups = ex::read_validations(csv, ex::read_log(csv, ex::k_validation_log_header, 1));
  REQUIRE(groups.size() == 2);
  CHECK(groups[1].first == 10);
  REQUIRE(groups[1].second.size() == 2);
  CHECK(groups[1].second[1].seed == 1000001);
  CHECK(groups[1].second[0].success);
  CHECK(ex::validation_mean(groups[0].first, groups[0].second).mean_measure == Approx(2.0));
  // A cell that is not a number is refused naming the file, the line and the field.
  std::ofstream(csv, std::ios::app) << "15,0,1000000,x,0,0\n";
  CHECK_THROWS_WITH(ex::read_validations(csv, ex::read_log(csv, ex::k_validation_log_header, 1)),
                    Catch::Contains(csv.string()) && Catch::Contains("line 6") && Catch::Contains("'reward'"));
  // Episodes, starts and seeds are integers: a 64-bit seed reads back exactly (a double would round
  // it), a fractional episode or a negative seed is refused naming the field.
  const fs::path ints = fresh_dir("experiment_validation_integers") / "validation.csv";
  const auto read_row = [&](const std::string& row) {
    std::ofstream(ints) << ex::k_validation_log_header << "\n" << row << "\n";
    return ex::read_validations(ints, ex::read_log(ints, ex::k_validation_log_header, 1));
  };
  CHECK(read_row("5,0,18446744073709551557,-1,1,2")[0].second[0].seed == 18446744073709551557ULL);
  CHECK_THROWS_WITH(read_row("5.5,0,1000000,-1,1,2"), Catch::Contains("line 2") && Catch::Contains("'episode' = '5.5'"));
  CHECK_THROWS_WITH(read_row("5,0,-3,-1,1,2"), Catch::Contains("'seed' = '-3'") && Catch::Contains("not an integer"));
}

TEST_CASE("run.json records the demonstration's hash and a resume must match every setting but the folder") {
  const fs::path dir = fresh_dir("experiment_run_json");
  ex::RunConfig c;
  c.task = "paper_sliding";
  c.seed = 7;
  c.demo_hash = "0123456789abcdef";
  c.task_hash = "1111111111111111";
  c.robot_hash = "2222222222222222";
  c.demo_dir = "runs/demo";
  c.write(dir / "run.json");
  const ex::RunConfig read = ex::RunConfig::read(dir / "run.json");
  CHECK(read.difference(c).empty());
  CHECK(read.demo_hash == c.demo_hash);
  ex::RunConfig moved = c;
  moved.demo_dir = "elsewhere/demo";  // a moved copy is the same demonstration
  CHECK(read.difference(moved).empty());
  ex::RunConfig other = c;
  other.demo_hash = "fedcba9876543210";
  CHECK_THAT(read.difference(other), Catch::Contains("demo_hash"));
  std::ofstream(dir / "run.json") << R"({"format": "hudor-run", "version": 3})";
  CHECK_THROWS_WITH(ex::RunConfig::read(dir / "run.json"), Catch::Contains("run.json") && Catch::Contains("'version'"));
  CHECK_THROWS_WITH(ex::RunConfig::read(dir / "absent.json"), Catch::Contains("absent.json"));
  // Runs from before validation (no validate_every) read as unvalidated; a negative period is refused.
  nlohmann::json j = c.to_json();
  CHECK(j.at("validate_every") == 0);
  j.erase("validate_every");
  j.erase("validate_episodes");
  std::ofstream(dir / "run.json") << j.dump();
  CHECK(ex::RunConfig::read(dir / "run.json").validate_every == 0);
  j["validate_every"] = -2;
  j["validate_episodes"] = 3;
  std::ofstream(dir / "run.json") << j.dump();
  CHECK_THROWS_WITH(ex::RunConfig::read(dir / "run.json"), Catch::Contains("run.json") && Catch::Contains("'validate_every' = -2"));
}

TEST_CASE("the training starts' seeds are those printed before the start sets, now in the train set") {
  // Printed by the code before it shared core/random.hpp's splitmix64; both already had the top bit
  // that marks the train set (start_sets.hpp), which other seeds now get.
  CHECK(ex::training_start_seed(0, 1) == 12017391262430322909ULL);
  CHECK(ex::training_start_seed(3, 17) == 16924421055043316243ULL);
}
