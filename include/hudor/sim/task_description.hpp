#pragma once
// A task description file (tasks/<name>.json): what the learner needs to know about a task
// besides the demonstration: the exploration axes and residual limit of the residual policy, the
// reward options, the episode length, the success measure and the area the object starts in.
// Eigen and nlohmann-json only (no MuJoCo), so the learning side can read it too.
//
// Axes are in the robot-base frame; areas and directions in the simulator's world frame (table
// top at z = 0). The residual/offset order is the reference code's: [index, middle, ring, thumb]
// x [x, y, z].

#include <array>
#include <charconv>
#include <cstdint>
#include <limits>
#include <optional>
#include <type_traits>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "hudor/core/files.hpp"
#include "hudor/sim/error.hpp"

namespace hudor::sim {

inline constexpr std::array<const char*, 4> k_task_names{"bread_picking", "card_sliding", "music_box_opening", "paper_sliding"};

/// The ranges of a task file's numbers (docs/reliability.md), checked on load: beyond them a task
/// is not one of this set-up's (a residual beyond 10 cm leaves the object, an hour-long
/// demonstration or episode never ends in practice, an area off the table puts the object out of view).
struct TaskBounds {
  static constexpr double residual_limit_m = 0.1;   ///< (0, 0.1] m
  static constexpr double surface_height_m = 0.5;   ///< [0, 0.5] m above the table
  static constexpr int action_repeat = 1000;        ///< [1, 1000] control steps
  static constexpr int updates_per_step = 64;       ///< [1, 64]
  static constexpr int last_frames = 100000;        ///< [0, 100000] frames
  static constexpr double control_rate_hz = 1000;   ///< (0, 1000] Hz
  static constexpr int max_steps = 100000;          ///< [1, 100000]
  static constexpr double threshold = 1e6;          ///< [-1e6, 1e6] in the measure's unit
  static constexpr double area_centre_m = 0.5;      ///< each coordinate in [-0.5, 0.5] m
  static constexpr double area_size_cm = 50;        ///< each side in [0, 50] cm
  static constexpr double duration_s = 3600;        ///< (0, 3600] s
};

struct TaskDescription {
  std::string task;
  std::string text_prompt;  // what a segmenter is asked for, e.g. "blue paper"
  std::string object_body;  // the MuJoCo body whose motion the reward tracks
  Eigen::Vector3d object_rgb = Eigen::Vector3d::Zero();  // its colour (0..1), distinct per task
  std::string mask_hsv;                 // the colour-mask prompt, "h,s,v:h,s,v" (OpenCV HSV, H 0-180)
  // The colour-mask prompt of the body the object moves against (optional object.support_mask_hsv):
  // the object's motion is measured relative to it (pipeline::ObjectObserverOptions::support_mask_hsv).
  std::optional<std::string> support_mask_hsv;
  double object_surface_height_m = 0.0; // height of the object's visible top above the table
  // A new object in the task's scene (optional, card_sliding and bread_picking: the paper's Fig. 5),
  // each unset field the scene's own: its shape, its full size along x, y, z (m; a cylinder's x
  // and y are its diameter), its mass, and the sliding friction of its every contact (the geom
  // takes priority over the hand's and the table's; the card's pair with its box stays).
  std::string variant;                          // the new object's name, e.g. "tea_bag" ("": the task's own)
  std::optional<std::string> object_shape;      // object.shape: bread "ellipsoid" | "box" | "cylinder"; card "box"
  std::optional<Eigen::Vector3d> object_size_m; // object.size_m
  std::optional<double> object_mass_kg;         // object.mass_kg
  std::optional<double> object_friction;        // object.friction
  // Exploration of the residual policy.
  double residual_limit_m = 0.0;
  Eigen::Matrix<double, 12, 1> exploration_mask = Eigen::Matrix<double, 12, 1>::Zero();  // 1: explored
  bool shared_axes = false;  // one residual per axis for every explored fingertip (optional; ResidualPolicyConfig::shared_axes)
  int action_repeat = 1;  // control steps a policy decision is held (optional; policy::ResidualPolicyConfig::action_repeat)
  // Reward options (hudor::reward::RewardOptions).
  bool reward_rotation = false;
  int reward_last_frames = 0;  // 0: every frame
  std::string reward_alignment = "truncate";
  bool reward_axis_importance = false;  // weight the trajectory's axes by their spread in the human's
  // Training defaults of the task (optional section 'training'; hudor-train's flags override them).
  std::optional<int> updates_per_step;         // training.updates_per_step, in [1, 64]
  std::optional<bool> terminal_episode_end;    // training.episode_end: "terminal" (true) or "bootstrap"
  // Episode.
  double control_rate_hz = 5.0;
  int max_episode_steps = 120;
  // Success.
  std::string success_measure;  // e.g. "slide_distance_cm"
  std::string success_unit;
  double success_threshold = 0.0;
  // Initial object area (world frame, m).
  Eigen::Vector2d area_centre_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d area_size_m = Eigen::Vector2d::Zero();
  // Demonstration.
  double demo_duration_s = 0.0;
};

namespace internal {

template <class T>
T task_field(const nlohmann::json& j, const std::string& path, const std::string& file) {
  const nlohmann::json* node = &j;
  std::size_t start = 0;
  while (true) {
    const auto dot = path.find('.', start);
    const std::string key = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (!node->is_object() || !node->contains(key)) throw SimError(file + ": missing field '" + path + "'");
    node = &node->at(key);
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
    // A fraction or an out-of-range integer is refused, not converted (the conversion is undefined).
    const bool fits = (node->is_number_unsigned() && node->template get<std::uint64_t>() <= static_cast<std::uint64_t>(std::numeric_limits<T>::max())) ||
                      (node->is_number_integer() && !node->is_number_unsigned() && node->template get<std::int64_t>() >= std::numeric_limits<T>::min() &&
                       node->template get<std::int64_t>() <= std::numeric_limits<T>::max());
    if (!fits) throw SimError(file + ": field '" + path + "' = " + node->dump() + " is not an integer in range");
  }
  try {
    return node->get<T>();
  } catch (const nlohmann::json::exception&) {
    throw SimError(file + ": field '" + path + "' = " + node->dump() + " has the wrong type");
  }
}

/// The shortest text that reads back as x ("-5", "1e+308").
[[nodiscard]] inline std::string number_text(double x) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, x);
  return std::string(buffer, result.ptr);
}

/// Throws SimError naming the file, the field and the value unless lo <= value <= hi (or lo <
/// value with open_low); a value that is not finite never passes.
inline void check_range(double value, const std::string& path, double lo, double hi, const std::string& unit, const std::string& file,
                        bool open_low = false) {
  if (std::isfinite(value) && (open_low ? value > lo : value >= lo) && value <= hi) return;
  throw SimError(file + ": field '" + path + "' = " + number_text(value) + " is not in " + (open_low ? "(" : "[") + number_text(lo) + ", " +
                 number_text(hi) + "]" + (unit.empty() ? "" : " " + unit));
}

template <int N>
Eigen::Matrix<double, N, 1> task_vector(const nlohmann::json& j, const std::string& path, const std::string& file) {
  const auto v = task_field<std::vector<double>>(j, path, file);
  if (static_cast<int>(v.size()) != N)
    throw SimError(file + ": field '" + path + "' has " + std::to_string(v.size()) + " values, expected " + std::to_string(N));
  Eigen::Matrix<double, N, 1> out;
  for (int i = 0; i < N; ++i) out[i] = v[static_cast<std::size_t>(i)];
  return out;
}

/// The optional new object (TaskDescription::variant and the object.shape / size_m / mass_kg /
/// friction fields), refused for a task whose scene takes none.
inline void read_object_override(const nlohmann::json& j, const std::string& file, TaskDescription& d) {
  if (j.contains("variant")) {
    d.variant = task_field<std::string>(j, "variant", file);
    if (d.variant.empty() || d.variant.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_") != std::string::npos)
      throw SimError(file + ": field 'variant' = '" + d.variant + "' is not a name of lower-case letters, digits and '_'");
  }
  const nlohmann::json& object = j.at("object");
  const bool card = d.task == "card_sliding", bread = d.task == "bread_picking";
  for (const char* field : {"shape", "size_m", "mass_kg", "friction"})
    if (object.contains(field) && !card && !bread)
      throw SimError(file + ": field 'object." + field + "': the " + d.task + " scene takes no new object (card_sliding and bread_picking do)");
  const auto bounded = [&](const std::string& field, double value, double hi) {
    if (!(value > 0.0) || !(value <= hi))
      throw SimError(file + ": field 'object." + field + "' = " + std::to_string(value) + " is not in (0, " + std::to_string(hi) + "]");
    return value;
  };
  if (object.contains("shape")) {
    d.object_shape = task_field<std::string>(j, "object.shape", file);
    const bool known = card ? *d.object_shape == "box" : (*d.object_shape == "ellipsoid" || *d.object_shape == "box" || *d.object_shape == "cylinder");
    if (!known)
      throw SimError(file + ": field 'object.shape' = '" + *d.object_shape + "' is not " + (card ? "box (a card)" : "ellipsoid, box or cylinder"));
  }
  if (object.contains("size_m")) {
    const Eigen::Vector3d size = task_vector<3>(j, "object.size_m", file);
    for (int i = 0; i < 3; ++i) bounded("size_m", size[i], 0.5);
    if (d.object_shape == "cylinder" && size.x() != size.y())
      throw SimError(file + ": field 'object.size_m': a cylinder's x and y are its diameter, " + std::to_string(size.x()) + " and " +
                     std::to_string(size.y()) + " differ");
    d.object_size_m = size;
  }
  if (object.contains("mass_kg")) d.object_mass_kg = bounded("mass_kg", task_field<double>(j, "object.mass_kg", file), 5.0);
  if (object.contains("friction")) d.object_friction = bounded("friction", task_field<double>(j, "object.friction", file), 5.0);
}

}  // namespace internal

/// Reads and checks a task description; throws SimError naming the file, the field and the value.
[[nodiscard]] inline TaskDescription load_task_description(const std::filesystem::path& path) {
  using internal::read_object_override;
  using internal::task_field;
  using internal::task_vector;
  const std::string file = path.string();
  const std::string text = read_file<SimError>(path);  // a folder, a FIFO or a missing file refused, naming it
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw SimError(file + ": not valid JSON (" + e.what() + ")");
  }
  if (const auto format = task_field<std::string>(j, "format", file); format != "hudor-task")
    throw SimError(file + ": field 'format' = '" + format + "' is not hudor-task");
  if (const int version = task_field<int>(j, "version", file); version != 1)
    throw SimError(file + ": field 'version' = " + std::to_string(version) + " is not 1");
  TaskDescription d;
  d.task = task_field<std::string>(j, "task", file);
  bool known = false;
  for (const char* name : k_task_names) known = known || d.task == name;
  if (!known) throw SimError(file + ": field 'task' = '" + d.task + "' is not one of the four tasks");
  d.text_prompt = task_field<std::string>(j, "text_prompt", file);
  d.object_body = task_field<std::string>(j, "object.body", file);
  d.object_rgb = task_vector<3>(j, "object.rgb", file);
  for (int i = 0; i < 3; ++i) internal::check_range(d.object_rgb[i], "object.rgb[" + std::to_string(i) + "]", 0.0, 1.0, "", file);
  d.mask_hsv = task_field<std::string>(j, "object.mask_hsv", file);
  if (j.at("object").contains("support_mask_hsv")) d.support_mask_hsv = task_field<std::string>(j, "object.support_mask_hsv", file);
  d.object_surface_height_m = task_field<double>(j, "object.surface_height_m", file);
  internal::check_range(d.object_surface_height_m, "object.surface_height_m", 0.0, TaskBounds::surface_height_m, "m", file);
  read_object_override(j, file, d);
  d.residual_limit_m = task_field<double>(j, "exploration.residual_limit_m", file);
  internal::check_range(d.residual_limit_m, "exploration.residual_limit_m", 0.0, TaskBounds::residual_limit_m, "m", file, true);
  d.exploration_mask = task_vector<12>(j, "exploration.offset_mask", file);
  for (int i = 0; i < 12; ++i)
    if (d.exploration_mask[i] != 0.0 && d.exploration_mask[i] != 1.0)
      throw SimError(file + ": field 'exploration.offset_mask' entry " + std::to_string(i) + " = " + internal::number_text(d.exploration_mask[i]) +
                     " is not 0 or 1");
  if (j.at("exploration").contains("action_repeat")) {
    d.action_repeat = task_field<int>(j, "exploration.action_repeat", file);
    internal::check_range(d.action_repeat, "exploration.action_repeat", 1, TaskBounds::action_repeat, "", file);
  }
  if (j.at("exploration").contains("shared_axes")) d.shared_axes = task_field<bool>(j, "exploration.shared_axes", file);
  if (j.contains("training")) {
    const nlohmann::json& t = j.at("training");
    if (!t.is_object()) throw SimError(file + ": field 'training' is not an object");
    if (t.contains("updates_per_step")) {
      d.updates_per_step = task_field<int>(j, "training.updates_per_step", file);
      internal::check_range(*d.updates_per_step, "training.updates_per_step", 1, TaskBounds::updates_per_step, "", file);
    }
    if (t.contains("episode_end")) {
      const auto end = task_field<std::string>(j, "training.episode_end", file);
      if (end != "terminal" && end != "bootstrap") throw SimError(file + ": field 'training.episode_end' = '" + end + "' is not terminal or bootstrap");
      d.terminal_episode_end = end == "terminal";
    }
  }
  d.reward_rotation = task_field<bool>(j, "reward.rotation", file);
  d.reward_last_frames = task_field<int>(j, "reward.last_frames", file);
  internal::check_range(d.reward_last_frames, "reward.last_frames", 0, TaskBounds::last_frames, "frames", file);
  d.reward_alignment = task_field<std::string>(j, "reward.alignment", file);
  if (d.reward_alignment != "truncate" && d.reward_alignment != "resample")
    throw SimError(file + ": field 'reward.alignment' = '" + d.reward_alignment + "' is not truncate or resample");
  d.reward_axis_importance = task_field<bool>(j, "reward.axis_importance", file);
  // Beyond these bounds an episode would not fit in memory or time (a rate is a step count per second).
  d.control_rate_hz = task_field<double>(j, "episode.control_rate_hz", file);
  internal::check_range(d.control_rate_hz, "episode.control_rate_hz", 0.0, TaskBounds::control_rate_hz, "Hz", file, true);
  d.max_episode_steps = task_field<int>(j, "episode.max_steps", file);
  internal::check_range(d.max_episode_steps, "episode.max_steps", 1, TaskBounds::max_steps, "", file);
  d.success_measure = task_field<std::string>(j, "success.measure", file);
  d.success_unit = task_field<std::string>(j, "success.unit", file);
  d.success_threshold = task_field<double>(j, "success.threshold", file);
  internal::check_range(d.success_threshold, "success.threshold", -TaskBounds::threshold, TaskBounds::threshold, d.success_unit, file);
  d.area_centre_m = task_vector<2>(j, "initial_object_area.centre_m", file);
  const Eigen::Vector2d size_cm = task_vector<2>(j, "initial_object_area.size_cm", file);
  for (int i = 0; i < 2; ++i) {
    // The objects start on the table, in the camera's view (sim/scene.hpp: the table spans 1.3 x 1 m).
    internal::check_range(d.area_centre_m[i], "initial_object_area.centre_m[" + std::to_string(i) + "]", -TaskBounds::area_centre_m,
                          TaskBounds::area_centre_m, "m", file);
    internal::check_range(size_cm[i], "initial_object_area.size_cm[" + std::to_string(i) + "]", 0.0, TaskBounds::area_size_cm, "cm", file);
  }
  d.area_size_m = size_cm / 100.0;
  d.demo_duration_s = task_field<double>(j, "demonstration.duration_s", file);
  internal::check_range(d.demo_duration_s, "demonstration.duration_s", 0.0, TaskBounds::duration_s, "s", file, true);
  return d;
}

}  // namespace hudor::sim
