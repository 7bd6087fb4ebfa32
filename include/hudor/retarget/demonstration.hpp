#pragma once
// A recorded human demonstration on disk (a folder; the format is docs/demonstration_format.md):
//
//   demonstration.json     manifest: format tag, version, task, pinch events, frame source
//   fingertips.csv         time_s, index_xyz, middle_xyz, ring_xyz, thumb_xyz [, wrist pose]
//   frame_timestamps.csv   frame, time_s: one row per camera frame
//   camera.json            camera intrinsics
//   calibration.json       the calibration in use (calibration.hpp)
//   table_marker_headset.csv  optional: time_s, x y z qw qx qy qz of the table marker in the headset
//   video.mp4 | frames/    the camera frames (a video file, or frames/000000.png ...)
//
// Fingertips are in the headset frame (metres), all times in seconds on one clock.
// load_demonstration validates all of it (Eigen and nlohmann-json only); the frames themselves
// are read and written with OpenCV in hudor/vision/demonstration_frames.hpp.

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <span>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "hudor/core/camera.hpp"
#include "hudor/kinematics/hand.hpp"
#include "hudor/retarget/calibration.hpp"
#include "hudor/retarget/io_detail.hpp"

namespace hudor::retarget {

/// The human's fingertips, as a demonstration records them (kinematics/hand.hpp).
inline constexpr int k_num_fingertips = k_human_fingertips;
inline constexpr const std::array<std::string_view, k_num_fingertips>& k_fingertip_names = k_human_fingertip_names;

/// Fingertip samples in the headset frame.
struct FingertipStream {
  std::vector<double> time_s;  ///< strictly increasing
  /// Column k is sample k; rows 3f..3f+2 hold fingertip f (k_fingertip_names order), metres.
  Eigen::Matrix<double, 3 * k_num_fingertips, Eigen::Dynamic> position_m;
  /// Empty, or one wrist -> headset pose per sample.
  std::vector<Eigen::Isometry3d> wrist_pose;

  [[nodiscard]] int size() const { return static_cast<int>(time_s.size()); }
  [[nodiscard]] bool has_wrist() const { return !wrist_pose.empty(); }
  /// Fingertip f of sample k (metres).
  [[nodiscard]] auto fingertip(int k, int f) const { return position_m.col(k).segment<3>(3 * f); }
};

/// The pinch gestures that start and end the demonstration (the operator's keypoint status).
struct PinchEvents {
  double start_s = 0.0;
  double end_s = 0.0;
};

using hudor::CameraIntrinsics;  ///< core/camera.hpp

enum class FrameSource { video, images };

/// Where the camera frames are and when they were taken.
struct CameraFrames {
  FrameSource source = FrameSource::video;
  /// Relative to the demonstration folder: the video file, or the folder of images
  /// (named 000000.png, 000001.png ... with `image_extension`).
  std::filesystem::path path = "video.mp4";
  std::string image_extension = ".png";
  std::vector<double> time_s;  ///< one per frame, strictly increasing

  [[nodiscard]] int size() const { return static_cast<int>(time_s.size()); }
};

/// Rigid poses over time.
struct PoseStream {
  std::vector<double> time_s;            ///< strictly increasing
  std::vector<Eigen::Isometry3d> pose;   ///< one per time

  [[nodiscard]] int size() const { return static_cast<int>(time_s.size()); }
};

/// Everything a demonstration folder holds, except the pixels.
struct Demonstration {
  std::string task;  ///< free text, e.g. "card_sliding"
  FingertipStream fingertips;
  /// Optional (empty when absent): the table marker as the headset tracked it, H_WO (world, i.e.
  /// table marker, -> headset), from which H_OW is calibrated (headset_to_world_from_table_marker).
  PoseStream table_marker_in_headset;
  PinchEvents pinch;
  CameraFrames frames;
  CameraIntrinsics intrinsics;
  Calibration calibration;
};

/// Names of the files in a demonstration folder.
struct DemonstrationFiles {
  static constexpr const char* manifest = "demonstration.json";
  static constexpr const char* fingertips = "fingertips.csv";
  static constexpr const char* frame_timestamps = "frame_timestamps.csv";
  static constexpr const char* camera = "camera.json";
  static constexpr const char* calibration = "calibration.json";
  static constexpr const char* table_marker = "table_marker_headset.csv";  ///< optional
};

/// The file name of image frame `index` (000000.png ...).
[[nodiscard]] inline std::string image_frame_name(int index, const std::string& extension) {
  std::string digits = std::to_string(index);
  if (digits.size() < 6) digits.insert(0, 6 - digits.size(), '0');
  return digits + extension;
}

/// The fingertip CSV's column names, in file order.
[[nodiscard]] inline std::vector<std::string> fingertip_columns(bool with_wrist) {
  std::vector<std::string> columns{"time_s"};
  for (const auto name : k_fingertip_names)
    for (const char* axis : {"_x", "_y", "_z"}) columns.push_back(std::string(name) + axis);
  if (with_wrist)
    for (const char* c : {"wrist_x", "wrist_y", "wrist_z", "wrist_qw", "wrist_qx", "wrist_qy", "wrist_qz"}) columns.emplace_back(c);
  return columns;
}

namespace detail {

// Throws unless `t` is strictly increasing; `lines` gives the line of each entry for messages.
inline void check_increasing(const std::filesystem::path& file, const std::string& column, const std::vector<double>& t,
                             const std::vector<int>& lines) {
  for (std::size_t k = 1; k < t.size(); ++k) {
    if (t[k] == t[k - 1])
      fail(file, "line " + std::to_string(lines[k]) + ", column '" + column + "': duplicate timestamp " + format_number(t[k]) +
                     " (also on line " + std::to_string(lines[k - 1]) + ")");
    if (t[k] < t[k - 1])
      fail(file, "line " + std::to_string(lines[k]) + ", column '" + column + "': timestamp " + format_number(t[k]) +
                     " is earlier than " + format_number(t[k - 1]) + " on line " + std::to_string(lines[k - 1]) +
                     " (timestamps must increase)");
  }
}

// The seven columns of a pose: translation (m) and unit quaternion, names with `prefix`.
inline std::vector<std::string> pose_columns(const std::string& prefix) {
  std::vector<std::string> columns;
  for (const char* c : {"x", "y", "z", "qw", "qx", "qy", "qz"}) columns.push_back(prefix + c);
  return columns;
}

// The pose in columns `index` (pose_columns order) of `row`; a quaternion off unit norm by more
// than 1e-4 is an error, within that it is normalised.
inline Eigen::Isometry3d read_pose(const CsvTable& table, const CsvRow& row, const std::vector<int>& index) {
  double v[7];
  for (int c = 0; c < 7; ++c) v[c] = table.number(row, index[static_cast<std::size_t>(c)]);
  const double norm = std::sqrt(v[3] * v[3] + v[4] * v[4] + v[5] * v[5] + v[6] * v[6]);
  if (std::abs(norm - 1.0) > 1e-4)
    fail(table.file, "line " + std::to_string(row.line) + ", columns '" + table.header[static_cast<std::size_t>(index[3])] + "'..'" +
                         table.header[static_cast<std::size_t>(index[6])] + "': not a unit quaternion (norm " + format_number(norm) + ")");
  Eigen::Isometry3d H = Eigen::Isometry3d::Identity();
  H.linear() = Eigen::Quaterniond(v[3], v[4], v[5], v[6]).normalized().toRotationMatrix();
  H.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
  return H;
}

inline void append_pose(std::string& out, const Eigen::Isometry3d& H) {
  const Eigen::Quaterniond q(H.rotation());
  for (double v : {H.translation().x(), H.translation().y(), H.translation().z(), q.w(), q.x(), q.y(), q.z()}) {
    out += ',';
    out += format_number(v);
  }
}

inline FingertipStream read_fingertips(const std::filesystem::path& file) {
  const CsvTable table = read_csv(file);
  const std::vector<std::string> columns = fingertip_columns(false);
  std::vector<int> index;
  for (const auto& c : columns) index.push_back(table.require_column(c));
  const std::vector<std::string> wrist_columns = pose_columns("wrist_");
  int wrist_present = 0;
  for (const auto& c : wrist_columns) wrist_present += table.find_column(c) >= 0 ? 1 : 0;
  if (wrist_present != 0 && wrist_present != static_cast<int>(wrist_columns.size()))
    for (const auto& c : wrist_columns) static_cast<void>(table.require_column(c));  // names the first one missing
  std::vector<int> wrist_index;
  if (wrist_present != 0)
    for (const auto& c : wrist_columns) wrist_index.push_back(table.require_column(c));
  if (table.rows.empty()) fail(file, "no samples: the file has a header line only");

  FingertipStream stream;
  const auto n = static_cast<Eigen::Index>(table.rows.size());
  stream.time_s.resize(table.rows.size());
  stream.position_m.resize(3 * k_num_fingertips, n);
  std::vector<int> lines;
  for (Eigen::Index k = 0; k < n; ++k) {
    const CsvRow& row = table.rows[static_cast<std::size_t>(k)];
    lines.push_back(row.line);
    stream.time_s[static_cast<std::size_t>(k)] = table.number(row, index[0]);
    for (int r = 0; r < 3 * k_num_fingertips; ++r) stream.position_m(r, k) = table.number(row, index[static_cast<std::size_t>(r) + 1]);
    if (!wrist_index.empty()) stream.wrist_pose.push_back(read_pose(table, row, wrist_index));
  }
  check_increasing(file, "time_s", stream.time_s, lines);
  return stream;
}

inline PoseStream read_pose_stream(const std::filesystem::path& file) {
  const CsvTable table = read_csv(file);
  const int time_column = table.require_column("time_s");
  std::vector<int> index;
  for (const auto& c : pose_columns("")) index.push_back(table.require_column(c));
  if (table.rows.empty()) fail(file, "no samples: the file has a header line only");
  PoseStream stream;
  std::vector<int> lines;
  for (const CsvRow& row : table.rows) {
    stream.time_s.push_back(table.number(row, time_column));
    stream.pose.push_back(read_pose(table, row, index));
    lines.push_back(row.line);
  }
  check_increasing(file, "time_s", stream.time_s, lines);
  return stream;
}

inline std::string pose_stream_csv(const PoseStream& s) {
  std::string out = "time_s,x,y,z,qw,qx,qy,qz\n";
  for (int k = 0; k < s.size(); ++k) {
    out += format_number(s.time_s[static_cast<std::size_t>(k)]);
    append_pose(out, s.pose[static_cast<std::size_t>(k)]);
    out += '\n';
  }
  return out;
}

inline std::vector<double> read_frame_timestamps(const std::filesystem::path& file) {
  const CsvTable table = read_csv(file);
  const int frame_column = table.require_column("frame");
  const int time_column = table.require_column("time_s");
  std::vector<double> t;
  std::vector<int> lines;
  for (const CsvRow& row : table.rows) {
    const double frame = table.number(row, frame_column);
    if (frame != static_cast<double>(t.size()))
      fail(file, "line " + std::to_string(row.line) + ", column 'frame': value '" + row.cells[static_cast<std::size_t>(frame_column)] +
                     "', expected " + std::to_string(t.size()) + " (frames are numbered 0, 1, 2 ... in order)");
    t.push_back(table.number(row, time_column));
    lines.push_back(row.line);
  }
  if (t.empty()) fail(file, "no frames: the file has a header line only");
  check_increasing(file, "time_s", t, lines);
  return t;
}

inline CameraIntrinsics intrinsics_from_json(const nlohmann::json& root, const std::filesystem::path& file) {
  const JsonReader reader{file};
  CameraIntrinsics K;
  K.width_px = reader.integer(root, "", "width_px");
  K.height_px = reader.integer(root, "", "height_px");
  K.fx_px = reader.number(root, "", "fx_px");
  K.fy_px = reader.number(root, "", "fy_px");
  K.cx_px = reader.number(root, "", "cx_px");
  K.cy_px = reader.number(root, "", "cy_px");
  K.distortion = reader.numbers(root, "", "distortion", -1);
  if (K.width_px <= 0) fail(file, "field 'width_px': value " + std::to_string(K.width_px) + " is not positive");
  if (K.height_px <= 0) fail(file, "field 'height_px': value " + std::to_string(K.height_px) + " is not positive");
  if (!(K.fx_px > 0.0)) fail(file, "field 'fx_px': value " + format_number(K.fx_px) + " is not positive");
  if (!(K.fy_px > 0.0)) fail(file, "field 'fy_px': value " + format_number(K.fy_px) + " is not positive");
  const std::size_t n = K.distortion.size();
  if (n != 0 && n != 4 && n != 5 && n != 8 && n != 12 && n != 14)
    fail(file, "field 'distortion': " + std::to_string(n) + " coefficients; OpenCV's model takes 0, 4, 5, 8, 12 or 14");
  return K;
}

inline nlohmann::ordered_json intrinsics_to_json(const CameraIntrinsics& K) {
  return {{"model", "pinhole, OpenCV distortion (k1 k2 p1 p2 [k3 [k4 k5 k6 [s1 s2 s3 s4 [tx ty]]]])"},
          {"width_px", K.width_px}, {"height_px", K.height_px}, {"fx_px", K.fx_px}, {"fy_px", K.fy_px},
          {"cx_px", K.cx_px}, {"cy_px", K.cy_px}, {"distortion", K.distortion}};
}

inline std::string fingertips_csv(const FingertipStream& s) {
  std::string out;
  const std::vector<std::string> columns = fingertip_columns(s.has_wrist());
  for (std::size_t c = 0; c < columns.size(); ++c) {
    if (c > 0) out += ',';
    out += columns[c];
  }
  out += '\n';
  for (int k = 0; k < s.size(); ++k) {
    out += format_number(s.time_s[static_cast<std::size_t>(k)]);
    for (int r = 0; r < 3 * k_num_fingertips; ++r) {
      out += ',';
      out += format_number(s.position_m(r, k));
    }
    if (s.has_wrist()) append_pose(out, s.wrist_pose[static_cast<std::size_t>(k)]);
    out += '\n';
  }
  return out;
}

inline std::string frame_timestamps_csv(const CameraFrames& frames) {
  std::string out = "frame,time_s\n";
  for (int k = 0; k < frames.size(); ++k) {
    out += std::to_string(k);
    out += ',';
    out += format_number(frames.time_s[static_cast<std::size_t>(k)]);
    out += '\n';
  }
  return out;
}

// Checks that hold across files: the pinch inside the fingertip stream, and the frames present.
inline void check_demonstration(const Demonstration& demo, const std::filesystem::path& dir, bool check_frame_files) {
  const std::filesystem::path manifest = dir / DemonstrationFiles::manifest;
  const auto& t = demo.fingertips.time_s;
  if (!(demo.pinch.start_s < demo.pinch.end_s))
    fail(manifest, "fields 'pinch.start_s' " + format_number(demo.pinch.start_s) + " and 'pinch.end_s' " +
                       format_number(demo.pinch.end_s) + ": the start must come before the end");
  if (!t.empty() && (demo.pinch.start_s < t.front() || demo.pinch.start_s > t.back()))
    fail(manifest, "field 'pinch.start_s': value " + format_number(demo.pinch.start_s) + " is outside the fingertip samples [" +
                       format_number(t.front()) + ", " + format_number(t.back()) + "] s");
  if (!t.empty() && (demo.pinch.end_s < t.front() || demo.pinch.end_s > t.back()))
    fail(manifest, "field 'pinch.end_s': value " + format_number(demo.pinch.end_s) + " is outside the fingertip samples [" +
                       format_number(t.front()) + ", " + format_number(t.back()) + "] s");
  if (!check_frame_files) return;
  const std::filesystem::path frames = dir / demo.frames.path;
  if (demo.frames.source == FrameSource::video) {
    if (!std::filesystem::is_regular_file(frames)) fail(frames, "missing video file (field 'frames.file' of " + manifest.string() + ")");
    return;
  }
  if (!std::filesystem::is_directory(frames)) fail(frames, "missing image folder (field 'frames.folder' of " + manifest.string() + ")");
  int images = 0;
  for (const auto& entry : std::filesystem::directory_iterator(frames))
    if (entry.is_regular_file() && entry.path().extension() == demo.frames.image_extension) ++images;
  for (int k = 0; k < demo.frames.size(); ++k)
    if (!std::filesystem::is_regular_file(frames / image_frame_name(k, demo.frames.image_extension)))
      fail(frames / image_frame_name(k, demo.frames.image_extension),
           "missing image for frame " + std::to_string(k) + " (" + DemonstrationFiles::frame_timestamps + " lists " +
               std::to_string(demo.frames.size()) + " frames)");
  if (images != demo.frames.size())
    fail(frames, std::to_string(images) + " '" + demo.frames.image_extension + "' images but " + DemonstrationFiles::frame_timestamps +
                     " has " + std::to_string(demo.frames.size()) + " timestamps: frames without timestamps");
}

}  // namespace detail

/// Reads and validates a demonstration folder; throws RetargetError naming the file, the field
/// (column and line) and the value. The frame count of a video is checked by the vision part
/// (hudor::vision::check_demonstration_frames), the rest here.
[[nodiscard]] inline Demonstration load_demonstration(const std::filesystem::path& dir) {
  if (!std::filesystem::is_directory(dir)) throw RetargetError(dir.string() + ": not a demonstration folder (missing or not a directory)");
  const std::filesystem::path manifest_file = dir / DemonstrationFiles::manifest;
  const nlohmann::json manifest = detail::read_json(manifest_file);
  const detail::JsonReader reader{manifest_file};
  reader.expect_string(manifest, "", "format", "hudor-demonstration");
  const int version = reader.integer(manifest, "", "version");
  if (version != 1) detail::fail(manifest_file, "field 'version': unsupported version " + std::to_string(version) + " (this reader knows 1)");
  reader.expect_string(manifest, "", "time_unit", "s");
  reader.expect_string(manifest, "", "length_unit", "m");
  reader.expect_string(manifest, "", "fingertip_frame", FrameNames::headset);
  if (reader.field(manifest, "", "fingertip_order") != nlohmann::json(k_fingertip_names))
    detail::fail(manifest_file, "field 'fingertip_order': expected [\"index\",\"middle\",\"ring\",\"thumb\"], got " +
                                    detail::json_value_text(manifest["fingertip_order"]));

  Demonstration demo;
  if (manifest.contains("task")) demo.task = reader.string(manifest, "", "task");
  const nlohmann::json& pinch = reader.field(manifest, "", "pinch");
  demo.pinch.start_s = reader.number(pinch, "pinch", "start_s");
  demo.pinch.end_s = reader.number(pinch, "pinch", "end_s");
  const nlohmann::json& frames = reader.field(manifest, "", "frames");
  const std::string source = reader.string(frames, "frames", "source");
  if (source == "video") {
    demo.frames.source = FrameSource::video;
    demo.frames.path = reader.string(frames, "frames", "file");
  } else if (source == "images") {
    demo.frames.source = FrameSource::images;
    demo.frames.path = reader.string(frames, "frames", "folder");
    demo.frames.image_extension = reader.string(frames, "frames", "extension");
    if (demo.frames.image_extension.size() < 2 || demo.frames.image_extension.front() != '.')
      detail::fail(manifest_file, "field 'frames.extension': expected a file extension such as \".png\", got \"" +
                                      demo.frames.image_extension + "\"");
  } else {
    detail::fail(manifest_file, "field 'frames.source': expected \"video\" or \"images\", got \"" + source + "\"");
  }

  demo.fingertips = detail::read_fingertips(dir / DemonstrationFiles::fingertips);
  demo.frames.time_s = detail::read_frame_timestamps(dir / DemonstrationFiles::frame_timestamps);
  const std::filesystem::path camera_file = dir / DemonstrationFiles::camera;
  demo.intrinsics = detail::intrinsics_from_json(detail::read_json(camera_file), camera_file);
  demo.calibration = load_calibration(dir / DemonstrationFiles::calibration);
  if (std::filesystem::exists(dir / DemonstrationFiles::table_marker))
    demo.table_marker_in_headset = detail::read_pose_stream(dir / DemonstrationFiles::table_marker);
  detail::check_demonstration(demo, dir, true);
  return demo;
}

/// Writes `demo` into `dir` (created if needed): every file but the frames, which the caller
/// writes (hudor::vision::write_demonstration_frames) to demo.frames.path. Validates first, so
/// whatever it writes loads back; throws RetargetError otherwise.
inline void write_demonstration(const std::filesystem::path& dir, const Demonstration& demo) {
  const std::filesystem::path where = dir / "(demonstration in memory)";
  const FingertipStream& s = demo.fingertips;
  if (s.size() == 0) detail::fail(where, "no fingertip samples");
  if (s.position_m.cols() != s.size())
    detail::fail(where, "fingertips: " + std::to_string(s.position_m.cols()) + " position columns for " + std::to_string(s.size()) + " timestamps");
  if (s.has_wrist() && static_cast<int>(s.wrist_pose.size()) != s.size())
    detail::fail(where, "fingertips: " + std::to_string(s.wrist_pose.size()) + " wrist poses for " + std::to_string(s.size()) + " timestamps");
  for (int k = 0; k < s.size(); ++k) {
    if (!std::isfinite(s.time_s[static_cast<std::size_t>(k)]) || !s.position_m.col(k).allFinite())
      detail::fail(where, "fingertip sample " + std::to_string(k) + " at time " + detail::format_number(s.time_s[static_cast<std::size_t>(k)]) +
                              " s is not finite");
    if (k > 0 && !(s.time_s[static_cast<std::size_t>(k)] > s.time_s[static_cast<std::size_t>(k) - 1]))
      detail::fail(where, "fingertip timestamps must increase: sample " + std::to_string(k) + " at " +
                              detail::format_number(s.time_s[static_cast<std::size_t>(k)]) + " s follows " +
                              detail::format_number(s.time_s[static_cast<std::size_t>(k) - 1]) + " s");
  }
  if (demo.frames.size() == 0) detail::fail(where, "no camera frame timestamps");
  for (int k = 0; k < demo.frames.size(); ++k) {
    const double t = demo.frames.time_s[static_cast<std::size_t>(k)];
    if (!std::isfinite(t) || (k > 0 && !(t > demo.frames.time_s[static_cast<std::size_t>(k) - 1])))
      detail::fail(where, "camera frame timestamps must be finite and increase: frame " + std::to_string(k) + " at " +
                              detail::format_number(t) + " s");
  }
  static_cast<void>(detail::intrinsics_from_json(detail::intrinsics_to_json(demo.intrinsics), where));
  detail::check_demonstration(demo, dir, false);

  std::filesystem::create_directories(dir);
  nlohmann::ordered_json frames;
  if (demo.frames.source == FrameSource::video) {
    frames = {{"source", "video"}, {"file", demo.frames.path.generic_string()}};
  } else {
    frames = {{"source", "images"}, {"folder", demo.frames.path.generic_string()}, {"extension", demo.frames.image_extension}};
  }
  const nlohmann::ordered_json manifest = {{"format", "hudor-demonstration"},
                                   {"version", 1},
                                   {"task", demo.task},
                                   {"time_unit", "s"},
                                   {"length_unit", "m"},
                                   {"fingertip_frame", FrameNames::headset},
                                   {"fingertip_order", k_fingertip_names},
                                   {"pinch", {{"start_s", demo.pinch.start_s}, {"end_s", demo.pinch.end_s}}},
                                   {"frames", frames}};
  detail::write_text_file(dir / DemonstrationFiles::manifest, manifest.dump(2) + "\n");
  detail::write_text_file(dir / DemonstrationFiles::fingertips, detail::fingertips_csv(s));
  detail::write_text_file(dir / DemonstrationFiles::frame_timestamps, detail::frame_timestamps_csv(demo.frames));
  detail::write_text_file(dir / DemonstrationFiles::camera, detail::intrinsics_to_json(demo.intrinsics).dump(2) + "\n");
  save_calibration(dir / DemonstrationFiles::calibration, demo.calibration);
  const std::filesystem::path marker_file = dir / DemonstrationFiles::table_marker;
  if (demo.table_marker_in_headset.size() > 0) {
    detail::write_text_file(marker_file, detail::pose_stream_csv(demo.table_marker_in_headset));
  } else if (std::filesystem::exists(marker_file)) {
    std::filesystem::remove(marker_file);  // a stale stream from an earlier write would load as this one's
  }
}

/// H_OW from the headset's views of the table marker, samples [first, last) averaged as the
/// reference code does (VR frames 5:20, the demonstration starting after them). Throws
/// RetargetError when the stream has fewer than `last` samples.
[[nodiscard]] inline Eigen::Isometry3d headset_to_world_from_table_marker(const PoseStream& H_WO, int first = 5, int last = 20) {
  if (first < 0 || last <= first)
    throw RetargetError("headset_to_world_from_table_marker: sample range [" + std::to_string(first) + ", " + std::to_string(last) + ") is empty");
  if (H_WO.size() < last)
    throw RetargetError("headset_to_world_from_table_marker: the table marker stream has " + std::to_string(H_WO.size()) +
                        " samples, the range needs [" + std::to_string(first) + ", " + std::to_string(last) + ")");
  return headset_to_world_from_table_marker<double>(
      std::span<const Eigen::Isometry3d>(H_WO.pose.data() + first, static_cast<std::size_t>(last - first)));
}

/// The fingertip stream in robot-base coordinates: a_r = H_RW^-1 H_OW a_o for every sample
/// (wrist poses too).
[[nodiscard]] inline FingertipStream fingertips_in_robot_frame(const FingertipStream& headset, const Calibration& calibration) {
  const Eigen::Isometry3d H_OR = headset_to_robot<double>(calibration.H_RW, calibration.H_OW);
  FingertipStream robot = headset;
  transform_point_blocks(H_OR, headset.position_m, robot.position_m);
  for (auto& H : robot.wrist_pose) H = H_OR * H;
  return robot;
}

}  // namespace hudor::retarget
