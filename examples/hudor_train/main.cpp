// hudor-train --demo DIR --out DIR [--reward hudor|point_ot|image_ot] [--episodes N]
//             [--explore-episodes E] [--updates-per-step K] [--episode-end bootstrap|terminal] [--seed S] [--resume] [--no-offset] [--fixed-start]
//             [--grid G] [--tasks DIR] [--robot URDF] [--quiet]
// Online residual RL in the task's MuJoCo scene from one (simulated) human demonstration: each
// episode replays the retargeted fingertip trajectory plus the policy's residual, tracks the
// object in the rendered frames, scores it against the human video with the chosen reward, and
// updates the policy. Writes to --out: run.json (the settings), train_log.csv (one row an episode),
// checkpoint.bin (after every episode; --resume continues from it), best_checkpoint.bin and
// best.json (the policy at the end of the k_selection_window learning episodes with the highest
// mean training reward, what hudor-eval evaluates by default), trajectories.csv (the object's
// image trajectory of the human and of selected episodes) and reward.png, measure.png, trajectory.png.

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>
#include <iostream>
#include <set>
#include <string>

#include <unistd.h>

#include <opencv2/imgcodecs.hpp>

#include "../common/arguments.hpp"
#include "../common/sim_app.hpp"
#include "../common/run_config.hpp"
#include "hudor/pipeline/checkpoint_selection.hpp"
#include "hudor/pipeline/plot.hpp"
#include "hudor/pipeline/trainer.hpp"
#include "hudor/robots/jaco_allegro.hpp"
#include "hudor/sim/task_session.hpp"

namespace {

using Robot = hudor::robots::JacoAllegro;
namespace fs = std::filesystem;
namespace pl = hudor::pipeline;
namespace sim = hudor::sim;

constexpr const char* k_usage =
    "usage: hudor-train --demo DIR --out DIR [--reward hudor|point_ot|image_ot] [--episodes N] [--explore-episodes E] [--updates-per-step K] [--episode-end bootstrap|terminal] [--seed S]"
    " [--resume] [--no-offset] [--fixed-start] [--grid G] [--tasks DIR] [--robot URDF] [--save-frames] [--quiet]";

/// Rows "episode,frame,x_px,y_px,true_x_px,true_y_px" (episode 0: the human; the true position: the
/// simulator's, empty for the human), kept up to `keep` episodes on resume.
class TrajectoryLog {
 public:
  TrajectoryLog(const fs::path& path, int keep, bool resume) : path_(path) {
    const std::vector<std::string> rows = resume ? pl::episode_rows_up_to(path, k_header, keep, 0) : std::vector<std::string>{};
    out_.open(path, std::ios::trunc);
    if (!out_) throw pl::PipelineError(path.string() + ": cannot write");
    out_ << k_header << "\n";
    for (const auto& r : rows) out_ << r << "\n";
  }
  /// The tracked centroids, and the simulator's true object position in the image when known.
  void add(int episode, const std::vector<Eigen::Vector2d>& centroids, const std::vector<Eigen::Vector2d>& truth = {}) {
    for (std::size_t k = 0; k < centroids.size(); ++k) {
      out_ << episode << ',' << k << ',' << centroids[k].x() << ',' << centroids[k].y();
      if (k < truth.size()) out_ << ',' << truth[k].x() << ',' << truth[k].y();
      else out_ << ",,";
      out_ << "\n";
    }
    out_.flush();
  }

 private:
  static constexpr const char* k_header = "episode,frame,x_px,y_px,true_x_px,true_y_px";
  fs::path path_;
  std::ofstream out_;
};

/// The centroid of every frame's point estimates (px), occluded points at the tracker's estimates
/// as the reward scores them.
std::vector<Eigen::Vector2d> centroids_px(const hudor::tracking::PointTracksf& tracks) {
  std::vector<Eigen::Vector2d> out;
  for (int t = 0; t < tracks.num_frames(); ++t) out.push_back(tracks.frame(t).rowwise().mean().cast<double>());
  return out;
}

/// reward.png, measure.png and trajectory.png from the run's CSV logs.
void write_plots(const fs::path& out, const std::string& title, const std::string& unit, double human_measure) {
  std::ifstream in(out / "train_log.csv");
  std::string line;
  std::getline(in, line);
  pl::PlotSeries reward{"episode reward (scaled)", {}}, measure{"success measure", {}}, mean{"mean of the last 10", {}, "lines"};
  std::vector<double> values;
  while (std::getline(in, line)) {
    std::stringstream row(line);
    std::string cell;
    std::vector<double> v;
    while (std::getline(row, cell, ',')) v.push_back(std::atof(cell.c_str()));
    reward.points.emplace_back(v[0], v[1]);
    measure.points.emplace_back(v[0], v[4]);
    values.push_back(v[4]);
    double s = 0;
    const std::size_t from = values.size() > 10 ? values.size() - 10 : 0;
    for (std::size_t k = from; k < values.size(); ++k) s += values[k];
    mean.points.emplace_back(v[0], s / static_cast<double>(values.size() - from));
  }
  if (reward.points.empty()) return;
  pl::write_plot_png(out / "reward.png", {reward}, {title + ": reward per episode", "episode", "reward"});
  pl::PlotSeries human{"human demonstration", {{measure.points.front().first, human_measure}, {measure.points.back().first, human_measure}}, "lines"};
  pl::write_plot_png(out / "measure.png", {measure, mean, human}, {title + ": success measure per episode", "episode", unit});
  // Figure 7: the object's image trajectory, the human's and selected episodes'.
  std::ifstream tin(out / "trajectories.csv");
  std::getline(tin, line);
  std::map<int, pl::PlotSeries> series;
  while (std::getline(tin, line)) {
    std::stringstream row(line);
    std::string e, f, x, y;
    std::getline(row, e, ',');
    std::getline(row, f, ',');
    std::getline(row, x, ',');
    std::getline(row, y, ',');
    const int ep = std::atoi(e.c_str());
    auto& s = series[ep];
    s.title = ep == 0 ? "human" : "episode " + e;
    s.points.emplace_back(std::atof(x.c_str()), std::atof(y.c_str()));
  }
  std::vector<pl::PlotSeries> all;
  for (auto& [ep, s] : series) all.push_back(s);
  pl::PlotOptions o{title + ": object centroid in the image", "x (px)", "y (px)"};
  o.y_reversed = true;
  o.equal_axes = true;
  pl::write_plot_png(out / "trajectory.png", all, o);
}

int run(int argc, char** argv) {
  const hudor::apps::Arguments args(argc, argv,
                                    {"--demo", "--out", "--reward", "--episodes", "--explore-episodes", "--updates-per-step", "--episode-end", "--seed",
                                     "--grid", "--tasks", "--robot"},
                                    {"--resume", "--no-offset", "--fixed-start", "--quiet", "--save-frames"});
  const fs::path demo_dir = args.required("--demo");
  const fs::path out = args.required("--out");
  hudor::apps::RunConfig config;
  config.reward = pl::parse_reward_kind(args.text("--reward", "hudor"));
  config.seed = args.unsigned_integer("--seed", 0);
  config.explore_episodes = args.integer("--explore-episodes", 10, 0, 100000);
  config.updates_per_step = args.integer("--updates-per-step", config.updates_per_step, 1, 64);
  const std::string episode_end = args.text("--episode-end", "bootstrap");
  if (episode_end != "bootstrap" && episode_end != "terminal")
    throw hudor::apps::ArgumentError("option --episode-end: '" + episode_end + "' is neither bootstrap nor terminal");
  config.terminal_episode_end = episode_end == "terminal";
  config.spatial_offset = !args.has("--no-offset");
  config.fixed_start = args.has("--fixed-start");
  config.grid_size = args.integer("--grid", 50, 2, 1000);
  const int episodes = args.integer("--episodes", 60, 1, 1000000);
  const bool resume = args.has("--resume");
  const bool quiet = args.has("--quiet");
  const bool save_frames = args.has("--save-frames");

  sim::TaskSessionOptions options = hudor::apps::session_options(args, "hudor-train");
  sim::TaskSession<Robot> session(options);
  config.task = session.description().task;

  fs::create_directories(out);
  if (resume) {
    const auto saved = hudor::apps::RunConfig::read(out / "run.json");
    if (const std::string d = saved.difference(config); !d.empty())
      throw pl::PipelineError((out / "run.json").string() + ": the run to resume differs in " + d);
  } else if (fs::exists(out / "checkpoint.bin")) {
    throw pl::PipelineError((out / "checkpoint.bin").string() + " exists: pass --resume to continue that run, or another --out");
  }
  config.write(out / "run.json");

  const int actions = session.steps() - 1;
  pl::ResidualTrainer trainer(hudor::apps::policy_config(session.description(), config, actions),
                              pl::EpisodeRewarder(config.reward, session.human_reference(), session.reward_settings()));
  if (resume) trainer.load_checkpoint(out / "checkpoint.bin");
  const int done = trainer.episodes_done();
  pl::TrainingLog log(out / "train_log.csv", done);
  pl::RewardWindowSelector selector(config.explore_episodes, hudor::apps::k_selection_window);
  for (std::size_t k = 0; k < log.kept_rewards().size(); ++k) selector.add(static_cast<int>(k) + 1, log.kept_rewards()[k]);
  TrajectoryLog trajectories(out / "trajectories.csv", done, resume);
  if (!resume) trajectories.add(0, session.human_centroids_px());
  const std::string name = config.task + "/" + pl::reward_name(config.reward);
  const std::string unit = session.description().success_unit;
  std::cerr << "hudor-train [" << name << "]: " << session.steps() << " steps an episode, " << session.human_reference().tracks.num_points()
            << " tracked points, episodes " << done + 1 << ".." << episodes << " (" << config.explore_episodes << " exploring), -> "
            << out.string() << "\n";

  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  for (int episode = done + 1; episode <= episodes; ++episode) {
    const auto t0 = Clock::now();
    const auto objects = config.fixed_start ? session.demo_objects()
                                            : session.sample_objects(hudor::apps::training_start_seed(config.seed, episode));
    const std::string what = "episode " + std::to_string(episode);
    const auto result = session.run(objects, &trainer.policy(), pl::ResidualMode::explore, config.spatial_offset, what);
    if (!result.rollout.refusals.empty())
      std::cerr << "hudor-train [" << name << "] " << what << ": the safety layer refused " << result.rollout.refusals.size()
                << " commands; the first: " << result.rollout.refusals.front() << "\n";
    pl::EpisodeSummary s = trainer.learn(result.rollout, result.result.success, result.result.measure, what);
    s.episode_s = pl::internal::seconds_since(t0);
    log.append(s);
    const bool selected = episode == 1 || episode % 10 == 0 || episode == episodes;
    if (selected) trajectories.add(episode, centroids_px(result.rollout.tracks), session.true_object_px(result));
    if (selected && save_frames) {
      const fs::path dir = out / "frames" / ("episode_" + std::to_string(episode));
      fs::create_directories(dir);
      for (std::size_t k = 0; k < result.rollout.frames.size(); ++k)
        cv::imwrite((dir / hudor::retarget::image_frame_name(static_cast<int>(k), ".png")).string(), result.rollout.frames[k]);
    }
    if (selector.add(episode, s.reward)) {
      trainer.save_checkpoint(out / "best_checkpoint.bin");
      hudor::apps::write_best(out / "best.json", selector.best_episode(), selector.best_mean(), selector.window());
    }
    trainer.save_checkpoint(out / "checkpoint.bin");
    const double elapsed = pl::internal::seconds_since(start);
    const double per_episode = elapsed / (episode - done);
    if (!quiet || episode == episodes)
      std::cerr << "hudor-train [" << name << "] episode " << episode << "/" << episodes << "  reward " << std::fixed << std::setprecision(3)
                << s.reward << "  " << (s.success ? "success" : "failure") << " (" << std::setprecision(2) << s.measure << " " << unit << ")  "
                << std::setprecision(2) << s.episode_s << " s/episode (physics " << s.times.physics_s << ", render " << s.times.render_s
                << ", tracking " << s.times.tracking_s << ", reward " << s.reward_s << ", learning " << s.learning_s << ")  ETA "
                << pl::format_duration(per_episode * (episodes - episode)) << std::defaultfloat << "\n";
  }
  if (selector.best_episode() == 0) {  // no full window of learning episodes: the last policy is the one kept
    trainer.save_checkpoint(out / "best_checkpoint.bin");
    hudor::apps::write_best(out / "best.json", trainer.episodes_done(), 0.0, 0);
  }
  double human_measure = 0;
  {
    // The human's own measure, from the demonstration's ground truth when it has one.
    std::ifstream in(demo_dir / "simulation.json");
    if (in) {
      const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
      if (j.is_object() && j.contains("measure") && j["measure"].is_number()) human_measure = j["measure"].get<double>();
    }
  }
  write_plots(out, name, unit, human_measure);
  std::cout << "hudor-train: " << name << ": " << trainer.episodes_done() << " episodes -> " << (out / "checkpoint.bin").string() << ", "
            << (out / "train_log.csv").string() << ", plots " << (out / "reward.png").string() << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return hudor::apps::run_main("hudor-train", k_usage, argc, argv, run); }
