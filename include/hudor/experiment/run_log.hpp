#pragma once
// The CSV logs of a training run and their re-reading for the plots. A log has one or more rows per
// episode, the episode number first. Rows are appended whole and flushed to disk before the
// episode's checkpoint is written, so at any instant a log holds every episode of the checkpoint;
// a kill can add rows of the episode that was running and one unterminated line. Opening the log of
// a resumed run keeps the rows up to the checkpoint's episode, drops the rest and rewrites the file
// atomically before appending again, so a run killed at any instant resumes, and its logs then equal
// an uninterrupted run's.

#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "hudor/core/files.hpp"
#include "hudor/experiment/error.hpp"
#include "hudor/pipeline/plot.hpp"
#include "hudor/pipeline/trainer.hpp"

namespace hudor::experiment {

/// The data rows of a log file, split into cells, with the line each came from.
struct LogRows {
  std::vector<std::vector<std::string>> rows;
  std::vector<int> lines;
  bool unterminated_tail = false;  ///< the file ended inside a line (a kill while appending), dropped
};

namespace internal {

[[nodiscard]] inline std::vector<std::string> split_cells(std::string_view line) {
  std::vector<std::string> cells;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    cells.emplace_back(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
    if (comma == std::string_view::npos) return cells;
    start = comma + 1;
  }
}

[[nodiscard]] inline std::optional<long> parse_integer(std::string_view text) {
  long value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return value;
}

}  // namespace internal

/// Reads a log: the header must be `header`, every terminated line must have its column count and
/// an episode number >= min_episode in the first column; an unterminated last line is dropped.
/// Throws ExperimentError naming the file, the line and the field.
[[nodiscard]] inline LogRows read_log(const std::filesystem::path& path, const std::string& header, int min_episode) {
  const std::string text = read_file<ExperimentError>(path);
  LogRows out;
  const std::size_t columns = internal::split_cells(header).size();
  std::size_t at = 0;
  int number = 0;
  while (at < text.size()) {
    const std::size_t end = text.find('\n', at);
    ++number;
    if (end == std::string::npos) {
      out.unterminated_tail = true;
      if (number == 1) throw ExperimentError(path.string() + ": line 1 is not the header '" + header + "' (the file ends inside it)");
      break;
    }
    const std::string_view line(text.data() + at, end - at);
    at = end + 1;
    if (number == 1) {
      if (line != header) throw ExperimentError(path.string() + ": line 1 is not the header '" + header + "'");
      continue;
    }
    std::vector<std::string> cells = internal::split_cells(line);
    if (cells.size() != columns)
      throw ExperimentError(path.string() + ": line " + std::to_string(number) + " has " + std::to_string(cells.size()) + " fields, the header " +
                            std::to_string(columns));
    const auto episode = internal::parse_integer(cells.front());
    if (!episode || *episode < min_episode)
      throw ExperimentError(path.string() + ": line " + std::to_string(number) + ": field 'episode' = '" + cells.front() + "'");
    out.rows.push_back(std::move(cells));
    out.lines.push_back(number);
  }
  if (number == 0) throw ExperimentError(path.string() + ": empty, line 1 is not the header '" + header + "'");
  return out;
}

/// An append-only CSV log of a run (see the file comment).
class EpisodeLog {
 public:
  struct Options {
    int min_episode = 1;            ///< rows of lower episodes are not the run's (rewritten as first_rows)
    bool every_episode = true;      ///< a resumed log must hold every episode of the checkpoint
    std::string first_rows;         ///< lines written after the header on every opening
  };

  /// Opens path for a run whose checkpoint holds episodes_done episodes: a resumed run keeps the
  /// rows of episodes in [min_episode, episodes_done] (a missing file is allowed only when nothing
  /// is done yet), a new run starts from the header; the file is then rewritten atomically and
  /// appended to. Throws ExperimentError, changing nothing, for a log that does not read or that
  /// lacks an episode of the checkpoint.
  EpisodeLog(std::filesystem::path path, std::string header, int episodes_done, bool resume, const Options& options)
      : path_(std::move(path)), header_(std::move(header)) {
    std::error_code ec;
    std::string text = header_ + "\n" + options.first_rows;
    if (resume && (episodes_done > 0 || std::filesystem::exists(path_, ec))) {
      if (!std::filesystem::exists(path_, ec))
        throw ExperimentError(path_.string() + ": missing, but the checkpoint of the run to resume holds " + std::to_string(episodes_done) +
                              " episodes");
      const LogRows old = read_log(path_, header_, 0);
      long last = -1;
      int kept = 0;
      for (std::size_t r = 0; r < old.rows.size(); ++r) {
        const std::vector<std::string>& cells = old.rows[r];
        const long episode = *internal::parse_integer(cells.front());
        if (episode < options.min_episode || episode > episodes_done) continue;
        kept += episode != last;
        last = episode;
        for (std::size_t c = 0; c < cells.size(); ++c) text += (c ? "," : "") + cells[c];
        text += "\n";
        kept_.rows.push_back(cells);
        kept_.lines.push_back(old.lines[r]);
      }
      if (options.every_episode && kept != episodes_done)
        throw ExperimentError(path_.string() + ": holds " + std::to_string(kept) + " episodes, the checkpoint " + std::to_string(episodes_done));
    }
    write_file_atomically<ExperimentError>(path_, text);
    file_ = AppendFile(path_);
  }

  /// Appends whole lines and flushes them to disk.
  void append(std::string_view rows) {
    file_.append(rows);
    file_.sync();
  }
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  /// The rows a resumed run kept (episodes min_episode .. episodes_done), with their old line numbers.
  [[nodiscard]] const LogRows& kept() const { return kept_; }

 private:
  std::filesystem::path path_;
  std::string header_;
  AppendFile file_;
  LogRows kept_;
};

/// A number of a log cell; throws ExperimentError naming the file, the line and the column.
[[nodiscard]] inline double log_number(const std::filesystem::path& file, const LogRows& log, std::size_t row, std::size_t column,
                                       const std::string& name) {
  const std::string& text = log.rows[row][column];
  double value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size() || !std::isfinite(value))
    throw ExperimentError(file.string() + ": line " + std::to_string(log.lines[row]) + ": field '" + name + "' = '" + text +
                          "' is not a finite number");
  return value;
}

/// Cell (row, column) of a log as an integer of type Int; throws ExperimentError naming the file,
/// the line and the field when it is not one (a fraction, a sign a seed cannot have, out of range).
template <class Int>
[[nodiscard]] Int log_integer(const std::filesystem::path& file, const LogRows& log, std::size_t row, std::size_t column, const std::string& name) {
  const std::string& text = log.rows[row][column];
  Int value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size())
    throw ExperimentError(file.string() + ": line " + std::to_string(log.lines[row]) + ": field '" + name + "' = '" + text +
                          "' is not an integer in [" + std::to_string(std::numeric_limits<Int>::min()) + ", " +
                          std::to_string(std::numeric_limits<Int>::max()) + "]");
  return value;
}

inline constexpr const char* k_training_log_header =
    "episode,reward,raw_reward,success,measure,steps,ik_not_converged,refused,physics_s,render_s,tracking_s,ik_s,policy_s,"
    "reward_s,learning_s,episode_s,critic_loss,actor_loss,global_step,start_seed";

/// train_log.csv: one row an episode (pipeline::EpisodeSummary) and the seed of its object start
/// (start_sets.hpp's train set; 0 for a run from the demonstration's own start, --fixed-start).
class TrainingLog {
 public:
  /// Refuses (ExperimentError naming the file) a resumed log that holds fewer episodes than the checkpoint.
  TrainingLog(const std::filesystem::path& path, int episodes_done, bool resume = true)
      : log_(path, k_training_log_header, episodes_done, resume, {}) {
    for (std::size_t r = 0; r < log_.kept().rows.size(); ++r) {
      kept_rewards_.push_back(log_number(path, log_.kept(), r, 1, "reward"));
      kept_successes_.push_back(log_number(path, log_.kept(), r, 3, "success") != 0);
    }
  }

  /// The training rewards of the episodes kept from the log of a resumed run (9 digits).
  [[nodiscard]] const std::vector<double>& kept_rewards() const { return kept_rewards_; }
  /// Their successes.
  [[nodiscard]] const std::vector<bool>& kept_successes() const { return kept_successes_; }

  void append(const pipeline::EpisodeSummary& s, std::uint64_t start_seed) {
    std::ostringstream out;
    out << s.episode << ',' << std::setprecision(9) << s.reward << ',' << s.raw_reward << ',' << (s.success ? 1 : 0) << ',' << s.measure
        << ',' << s.steps << ',' << s.ik_not_converged << ',' << s.refused << ',' << std::setprecision(5) << s.times.physics_s << ','
        << s.times.render_s << ',' << s.times.tracking_s << ',' << s.times.ik_s << ',' << s.times.policy_s << ',' << s.reward_s << ','
        << s.learning_s << ',' << s.episode_s << ',' << std::setprecision(6) << s.critic_loss << ',' << s.actor_loss << ','
        << s.global_step << ',' << start_seed << "\n";
    log_.append(out.str());
  }

 private:
  EpisodeLog log_;
  std::vector<double> kept_rewards_;
  std::vector<bool> kept_successes_;
};

inline constexpr const char* k_trajectory_log_header = "episode,frame,x_px,y_px,true_x_px,true_y_px";

/// trajectories.csv: the object's image trajectory, rows "episode,frame,x_px,y_px,true_x_px,true_y_px";
/// episode 0 is the human (rewritten on every opening), the true position the simulator's (empty
/// when unknown).
class TrajectoryLog {
 public:
  TrajectoryLog(const std::filesystem::path& path, int episodes_done, bool resume, const std::vector<Eigen::Vector2d>& human_px)
      : log_(path, k_trajectory_log_header, episodes_done, resume, {1, false, rows(0, human_px, {})}) {}

  /// The tracked centroids of an episode, and the simulator's true object position when known.
  void add(int episode, const std::vector<Eigen::Vector2d>& centroids_px, const std::vector<Eigen::Vector2d>& truth_px = {}) {
    log_.append(rows(episode, centroids_px, truth_px));
  }

 private:
  [[nodiscard]] static std::string rows(int episode, const std::vector<Eigen::Vector2d>& centroids, const std::vector<Eigen::Vector2d>& truth) {
    std::ostringstream out;
    for (std::size_t k = 0; k < centroids.size(); ++k) {
      out << episode << ',' << k << ',' << centroids[k].x() << ',' << centroids[k].y();
      if (k < truth.size()) out << ',' << truth[k].x() << ',' << truth[k].y();
      else out << ",,";
      out << "\n";
    }
    return out.str();
  }
  EpisodeLog log_;
};

inline constexpr const char* k_validation_log_header = "episode,start,seed,reward,success,measure";

/// One validation episode: the policy's mean action from validation start `start` (seed `seed`).
struct ValidationEpisode {
  int start = 0;
  std::uint64_t seed = 0;
  double reward = 0;     ///< scaled like the training rewards; what selects the kept policy
  bool success = false;  ///< the task's success measure: for the reader only, never used to select
  double measure = 0;
};

/// The mean of one validation (the policy after `episode`): what selects the kept policy (the
/// reward), what the reader sees beside it (successes, measure), and the plots' points.
struct ValidationMean {
  int episode = 0;
  double mean_reward = 0;
  double mean_measure = 0;
  int successes = 0;
  int episodes = 0;
  std::vector<double> rewards;  ///< each episode's, in the validation starts' order (what a paired rule compares)
};

/// The mean of the validation episodes of the policy after `episode` (none: zeros).
[[nodiscard]] inline ValidationMean validation_mean(int episode, const std::vector<ValidationEpisode>& episodes) {
  ValidationMean m;
  m.episode = episode;
  m.episodes = static_cast<int>(episodes.size());
  for (const ValidationEpisode& v : episodes) {
    m.rewards.push_back(v.reward);
    m.mean_reward += v.reward;
    m.mean_measure += v.measure;
    m.successes += v.success ? 1 : 0;
  }
  if (m.episodes > 0) {
    m.mean_reward /= m.episodes;
    m.mean_measure /= m.episodes;
  }
  return m;
}

/// The validations of a validation.csv's rows, grouped by the policy's episode in file order;
/// a row whose number does not parse is refused naming the file, the line and the column.
[[nodiscard]] inline std::vector<std::pair<int, std::vector<ValidationEpisode>>> read_validations(const std::filesystem::path& path,
                                                                                                   const LogRows& rows) {
  std::vector<std::pair<int, std::vector<ValidationEpisode>>> out;
  for (std::size_t r = 0; r < rows.rows.size(); ++r) {
    const int episode = log_integer<int>(path, rows, r, 0, "episode");
    if (out.empty() || out.back().first != episode) out.emplace_back(episode, std::vector<ValidationEpisode>{});
    ValidationEpisode v;
    v.start = log_integer<int>(path, rows, r, 1, "start");
    v.seed = log_integer<std::uint64_t>(path, rows, r, 2, "seed");
    v.reward = log_number(path, rows, r, 3, "reward");
    v.success = log_integer<int>(path, rows, r, 4, "success") != 0;
    v.measure = log_number(path, rows, r, 5, "measure");
    out.back().second.push_back(v);
  }
  return out;
}

/// validation.csv: the validation episodes of a run, one row each, the policy's episode first.
class ValidationLog {
 public:
  /// Refuses (ExperimentError naming the file and the line) a resumed log whose validations do
  /// not each hold `episodes_per_validation` rows.
  ValidationLog(const std::filesystem::path& path, int episodes_done, bool resume, int episodes_per_validation)
      : log_(path, k_validation_log_header, episodes_done, resume, {1, false, ""}) {
    const LogRows& rows = log_.kept();
    std::size_t first_row = 0;
    for (const auto& [episode, episodes] : read_validations(path, rows)) {
      if (static_cast<int>(episodes.size()) != episodes_per_validation)
        throw ExperimentError(path.string() + ": line " + std::to_string(rows.lines[first_row]) + ": the validation after episode " + std::to_string(episode) +
                              " has " + std::to_string(episodes.size()) + " rows, the run validates on " + std::to_string(episodes_per_validation) + " starts");
      kept_.push_back(validation_mean(episode, episodes));
      first_row += episodes.size();
    }
  }

  /// The mean rewards of the validations kept from the log of a resumed run, in order.
  [[nodiscard]] const std::vector<ValidationMean>& kept_means() const { return kept_; }

  /// Appends the validation of the policy after `episode` (all its rows at once).
  void append(int episode, const std::vector<ValidationEpisode>& episodes) {
    std::ostringstream out;
    for (const ValidationEpisode& v : episodes)
      out << episode << ',' << v.start << ',' << v.seed << ',' << std::setprecision(9) << v.reward << ',' << (v.success ? 1 : 0) << ',' << v.measure
          << "\n";
    log_.append(out.str());
  }

 private:
  EpisodeLog log_;
  std::vector<ValidationMean> kept_;
};

/// reward.png, measure.png and trajectory.png of a run folder from its logs (each PNG with its data
/// and gnuplot script beside it): the reward and the success measure per episode (with the mean of
/// the last 10 and the human's measure when known), and the object's image trajectory of the human
/// and of the logged episodes (the paper's figure 7). Nothing is plotted for a log without episodes.
inline void write_training_plots(const std::filesystem::path& run_dir, const std::string& title, const std::string& unit,
                                 std::optional<double> human_measure) {
  const std::filesystem::path log_file = run_dir / "train_log.csv", trajectory_file = run_dir / "trajectories.csv";
  const LogRows log = read_log(log_file, k_training_log_header, 1);
  if (log.rows.empty()) return;
  pipeline::PlotSeries reward{"episode reward (scaled)", {}}, measure{"success measure", {}}, mean{"mean of the last 10", {}, "lines"};
  std::vector<double> values;
  for (std::size_t r = 0; r < log.rows.size(); ++r) {
    const double episode = log_number(log_file, log, r, 0, "episode");
    reward.points.emplace_back(episode, log_number(log_file, log, r, 1, "reward"));
    values.push_back(log_number(log_file, log, r, 4, "measure"));
    measure.points.emplace_back(episode, values.back());
    double s = 0;
    const std::size_t from = values.size() > 10 ? values.size() - 10 : 0;
    for (std::size_t k = from; k < values.size(); ++k) s += values[k];
    mean.points.emplace_back(episode, s / static_cast<double>(values.size() - from));
  }
  std::vector<pipeline::PlotSeries> rewards{reward};
  std::vector<pipeline::PlotSeries> measures{measure, mean};
  const std::filesystem::path validation_file = run_dir / "validation.csv";
  std::error_code ec;
  if (std::filesystem::exists(validation_file, ec)) {  // the mean of each validation, at its policy's episode
    const LogRows validation = read_log(validation_file, k_validation_log_header, 1);
    pipeline::PlotSeries v_reward{"validation mean (policy's mean action)", {}, "linespoints"}, v_measure = v_reward;
    for (const auto& [episode, episodes] : read_validations(validation_file, validation)) {
      const ValidationMean m = validation_mean(episode, episodes);
      v_reward.points.emplace_back(static_cast<double>(episode), m.mean_reward);
      v_measure.points.emplace_back(static_cast<double>(episode), m.mean_measure);
    }
    if (!v_reward.points.empty()) {
      rewards.push_back(v_reward);
      measures.push_back(v_measure);
    }
  }
  pipeline::write_plot_png(run_dir / "reward.png", rewards, {title + ": reward per episode", "episode", "reward"});
  if (human_measure)
    measures.push_back({"human demonstration", {{measure.points.front().first, *human_measure}, {measure.points.back().first, *human_measure}}, "lines"});
  pipeline::write_plot_png(run_dir / "measure.png", measures, {title + ": success measure per episode", "episode", unit});

  // Each trajectory as the displacement from its own first frame: what the reward compares (the
  // starts differ, so absolute image positions of different episodes cannot be compared).
  const LogRows trajectories = read_log(trajectory_file, k_trajectory_log_header, 0);
  std::map<long, pipeline::PlotSeries> series;
  for (std::size_t r = 0; r < trajectories.rows.size(); ++r) {
    const long episode = *internal::parse_integer(trajectories.rows[r][0]);
    pipeline::PlotSeries& s = series[episode];
    s.title = episode == 0 ? "human" : "episode " + std::to_string(episode);
    s.points.emplace_back(log_number(trajectory_file, trajectories, r, 2, "x_px"), log_number(trajectory_file, trajectories, r, 3, "y_px"));
  }
  if (series.empty()) return;
  std::vector<pipeline::PlotSeries> all;
  for (auto& [episode, s] : series) {
    const auto start = s.points.front();
    for (auto& [x, y] : s.points) {
      x -= start.first;
      y -= start.second;
    }
    all.push_back(s);
  }
  pipeline::PlotOptions options{title + ": object centroid's displacement from its start in the image", "dx (px)", "dy (px)"};
  options.y_reversed = true;
  options.equal_axes = true;
  pipeline::write_plot_png(run_dir / "trajectory.png", all, options);
}

}  // namespace hudor::experiment
