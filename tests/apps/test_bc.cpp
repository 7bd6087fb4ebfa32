// hudor-bc-train and hudor-eval's BC methods end to end on a tiny budget (the fixture's simulated
// paper-sliding demonstration, a second one made here): the refusal of bad arguments before any
// replay, a training run that writes its settings, a log row an epoch, a checkpoint and the loss
// plot and that, resumed, repeats the straight run byte for byte (after a stop and after kills at
// random instants), and the evaluation of a BC run with the protocol's fields (and a missing run
// folder named).

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "app_test_support.hpp"
#include "kill_loop.hpp"
#include "process.hpp"

using namespace hudor::test::apps;

namespace {

const std::string k_tiny = " --epochs 3 --steps-per-epoch 4 --vqvae-steps 4 --batch 4 --quiet";

std::string train_command(const fs::path& out, const std::string& extra = k_tiny) {
  return quoted(HUDOR_BC_TRAIN_EXE) + " --demos " + quoted(HUDOR_FIXTURE_DEMO) + " --out " + quoted(out) + extra;
}

std::string bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int lines(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) ++n;
  return n;
}

}  // namespace

TEST_CASE("hudor-bc-train refuses bad arguments with one line naming the argument, before any replay") {
  const fs::path scratch = scratch_dir("bc_args");
  const Run missing = run(quoted(HUDOR_BC_TRAIN_EXE) + " --demos " + quoted(HUDOR_FIXTURE_DEMO) + " " + quoted(scratch / "nothing") + " --out " +
                              quoted(scratch / "out"),
                          scratch);
  CHECK(missing.exit_code == 2);
  CHECK(one_line(missing.err));
  CHECK(missing.err.find("--demos '" + (scratch / "nothing").string() + "' is not a directory") != std::string::npos);
  const Run none = run(quoted(HUDOR_BC_TRAIN_EXE) + " --demos --out " + quoted(scratch / "out"), scratch);
  CHECK(none.exit_code == 2);
  CHECK(none.err.find("--demos needs at least one value") != std::string::npos);
  const Run model = run(train_command(scratch / "out", " --model cnn"), scratch);
  CHECK(model.exit_code == 2);
  CHECK(one_line(model.err));
  CHECK(model.err.find("--model 'cnn' is not one of vqbet, pointcloud") != std::string::npos);
  CHECK_FALSE(fs::exists(scratch / "out"));

  // An --out that holds a run: refused without --force (the user's files untouched), before the replays.
  fs::create_directories(scratch / "held");
  { std::ofstream(scratch / "held" / "run.json") << "{\"the user's\": 1}\n"; }
  const Run held = run(train_command(scratch / "held"), scratch);
  CHECK(held.exit_code == 1);
  CHECK(one_line(held.err));
  CHECK(held.err.find("holds a run") != std::string::npos);
  CHECK(held.err.find("--force") != std::string::npos);
  CHECK(held.err.find("demonstration 1/") == std::string::npos);  // nothing was replayed
  CHECK(bytes(scratch / "held" / "run.json") == "{\"the user's\": 1}\n");
  const Run both = run(train_command(scratch / "held", k_tiny + " --resume --force"), scratch);
  CHECK(both.exit_code == 2);
  CHECK(both.err.find("--resume and --force") != std::string::npos);
  fs::remove_all(scratch);
}

TEST_CASE("a tiny hudor-bc-train run writes its log, checkpoint and plot, and resumed repeats the straight run byte for byte") {
  const fs::path scratch = scratch_dir("bc_train");
  const fs::path straight = scratch / "straight", resumed = scratch / "resumed";
  const Run s = run(train_command(straight, " --epochs 4 --steps-per-epoch 4 --vqvae-steps 4 --batch 4"), scratch);
  INFO(s.err);
  REQUIRE(s.exit_code == 0);
  for (const char* f : {"run.json", "checkpoint.bin", "train_log.csv", "loss.png"}) CHECK(fs::file_size(straight / f) > 0);
  CHECK(bytes(straight / "loss.png").substr(1, 3) == "PNG");
  CHECK(lines(straight / "train_log.csv") == 5);  // the header and 4 epochs
  CHECK(s.err.find("epoch 4/4 (transformer) loss") != std::string::npos);
  CHECK(s.err.find("ETA") != std::string::npos);
  const nlohmann::json config = nlohmann::json::parse(bytes(straight / "run.json"));
  CHECK(config["kind"] == "bc");
  CHECK(config["model"] == "vqbet");
  CHECK(config["demo_hashes"].size() == 1);

  const Run first = run(train_command(resumed), scratch);  // 3 epochs
  INFO(first.err);
  REQUIRE(first.exit_code == 0);
  CHECK(lines(resumed / "train_log.csv") == 4);
  const Run again = run(train_command(resumed, " --epochs 4 --steps-per-epoch 4 --vqvae-steps 4 --batch 4 --resume"), scratch);
  INFO(again.err);
  REQUIRE(again.exit_code == 0);
  CHECK(bytes(resumed / "checkpoint.bin") == bytes(straight / "checkpoint.bin"));
  CHECK(lines(resumed / "train_log.csv") == 5);
  // Resuming with another setting is refused naming it.
  const Run other = run(train_command(resumed, " --epochs 5 --steps-per-epoch 3 --vqvae-steps 4 --batch 4 --resume"), scratch);
  CHECK(other.exit_code == 1);
  CHECK(other.err.find("differs in 'steps_per_epoch'") != std::string::npos);
  fs::remove_all(scratch);
}

TEST_CASE("hudor-eval plays a tiny BC run with the protocol's fields and names a missing run folder") {
  const fs::path scratch = scratch_dir("bc_eval");
  const fs::path runs = scratch / "runs";
  const Run t = run(train_command(runs / "bc_1"), scratch);
  INFO(t.err);
  REQUIRE(t.exit_code == 0);
  const std::string eval = quoted(HUDOR_EVAL_EXE) + " --demo " + quoted(HUDOR_FIXTURE_DEMO) + " --runs " + quoted(runs) + " --configs 1 --starts dev --json";
  const Run e = run(eval + " --methods replay,bc_1", scratch);
  INFO(e.err);
  REQUIRE(e.exit_code == 0);
  std::stringstream out(e.out);
  std::string line;
  std::vector<nlohmann::json> rows;
  while (std::getline(out, line)) rows.push_back(nlohmann::json::parse(line));
  REQUIRE(rows.size() == 2);
  const nlohmann::json& bc = rows[1];
  CHECK(bc["method"] == "bc_1");
  CHECK(bc["start_set"] == "dev");
  CHECK(bc["evaluations"] == 1);
  CHECK(bc["episodes_trained"] == 3);  // epochs
  CHECK(bc["training_seed"] == 0);
  CHECK(bc["demo_seed"] == 0);
  CHECK(bc["checkpoint"] == "last");  // a BC run's checkpoint.bin
  REQUIRE(bc["successes_ci95"].size() == 2);
  CHECK(bc["stages"].size() == rows[0]["stages"].size());
  CHECK(bc["stages"].size() > 0);
  for (const char* key : {"successes", "measure_mean", "measure_std", "object_offset", "refused_commands", "ik_not_converged"}) CHECK(bc.contains(key));

  const Run missing = run(eval + " --methods bc_30", scratch);
  CHECK(missing.exit_code == 1);
  CHECK(one_line(missing.err));
  CHECK(missing.err.find((runs / "bc_30").string() + "' of method bc_30") != std::string::npos);
  CHECK(missing.err.find("is missing") != std::string::npos);
  fs::remove_all(scratch);
}

TEST_CASE("a hudor-bc-train run killed at random instants and resumed each time ends as an uninterrupted run") {
  // The README's claim: --resume continues bit for bit, also after a kill (not only a stop).
  // Kills land in the demonstrations' replay, in epochs, in log and checkpoint writes and in the plot.
  const fs::path scratch = scratch_dir("bc_kill");
  const fs::path straight = scratch / "straight", killed = scratch / "killed";
  // Longer in training than in the replay of the demonstration, and kills over half the straight
  // run's time: most land in the replay or in epochs, and few runs end by themselves.
  const std::string budget = " --epochs 50 --steps-per-epoch 60 --vqvae-steps 120 --batch 4 --quiet";
  const auto t0 = std::chrono::steady_clock::now();
  const Run s = run(train_command(straight, budget), scratch);
  const double straight_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  INFO(s.err);
  REQUIRE(s.exit_code == 0);

  const KillLoop loop =
      kill_and_resume([&](bool resume) { return train_command(killed, budget + (resume ? " --resume" : "")); }, scratch, killed, "train_log.csv",
                      0.5 * straight_s, 12, 29);
  std::ostringstream where;
  for (const std::size_t n : loop.rows_at_kill) where << n << ' ';
  std::cout << "bc kill test: " << loop.kills << " kills in " << loop.cycles << " runs (uninterrupted: " << straight_s << " s); epochs logged at each kill: "
            << where.str() << "\n";
  CHECK(std::set<std::size_t>(loop.rows_at_kill.begin(), loop.rows_at_kill.end()).size() >= 3);  // kills spread over the run

  CHECK(settled_entries(killed) == settled_entries(straight));  // no temporary left
  for (const char* file : {"checkpoint.bin", "run.json", "loss.dat"}) {
    INFO(file);
    CHECK(bytes(killed / file) == bytes(straight / file));
  }
  CHECK(replaced(bytes(killed / "loss.gp"), killed.string(), straight.string()) == bytes(straight / "loss.gp"));
  // The log: every column but the epoch's time (the last).
  const auto a = lines_of(straight / "train_log.csv"), b = lines_of(killed / "train_log.csv");
  REQUIRE(a.size() == 51);
  REQUIRE(b.size() == a.size());
  for (std::size_t row = 0; row < a.size(); ++row) {
    INFO("row " << row);
    CHECK(b[row].substr(0, b[row].rfind(',')) == a[row].substr(0, a[row].rfind(',')));
  }
  fs::remove_all(scratch);
}
