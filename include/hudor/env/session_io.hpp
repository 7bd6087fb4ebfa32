#pragma once
// Saving and loading a RecordedSession: DIR/session.json (camera, H_RW, control period, joint
// states, commands, frame stamps) and DIR/frames/NNNNNN.ppm (binary PPM, 8-bit RGB). Needs
// nlohmann-json. Loading checks the robot's joint names and every field, and throws EnvError naming
// the file, the field and the value.

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <system_error>

#include <nlohmann/json.hpp>

#include "hudor/core/files.hpp"
#include "hudor/env/replay.hpp"

namespace hudor::env {

/// Writes img as a binary PPM (P6); throws EnvError if the file cannot be written.
inline void write_ppm(const std::filesystem::path& file, const RgbImage& img) {
  std::ofstream out(file, std::ios::binary);
  out << "P6\n" << img.width << " " << img.height << "\n255\n";
  out.write(reinterpret_cast<const char*>(img.data.data()), static_cast<std::streamsize>(img.data.size()));
  if (!out) throw EnvError(file.string() + ": cannot write");
}

/// Reads a binary 8-bit PPM (P6); throws EnvError naming the file and what is wrong.
[[nodiscard]] inline RgbImage read_ppm(const std::filesystem::path& file) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) throw EnvError(file.string() + ": is a directory, not an image");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw EnvError(file.string() + ": cannot open");
  const auto file_bytes = std::filesystem::file_size(file, ec);
  std::string magic;
  int w = 0;
  int h = 0;
  int maxval = 0;
  in >> magic >> w >> h >> maxval;
  if (magic != "P6") throw EnvError(file.string() + ": magic '" + magic + "' is not P6");
  if (!in || w <= 0 || h <= 0) throw EnvError(file.string() + ": bad size " + std::to_string(w) + "x" + std::to_string(h));
  if (maxval != 255) throw EnvError(file.string() + ": maxval " + std::to_string(maxval) + " is not 255");
  if (ec || static_cast<std::uintmax_t>(w) * static_cast<std::uintmax_t>(h) * 3 > file_bytes)
    throw EnvError(file.string() + ": size " + std::to_string(w) + "x" + std::to_string(h) + " is more than the file holds");
  in.get();
  RgbImage img(w, h);
  in.read(reinterpret_cast<char*>(img.data.data()), static_cast<std::streamsize>(img.data.size()));
  if (in.gcount() != static_cast<std::streamsize>(img.data.size())) throw EnvError(file.string() + ": truncated pixel data");
  return img;
}

namespace internal {

inline nlohmann::json isometry_to_json(const Eigen::Isometry3d& t) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < 4; ++c) row.push_back(t.matrix()(r, c));
    rows.push_back(row);
  }
  return rows;
}

template <class Derived>
nlohmann::json vector_to_json(const Eigen::MatrixBase<Derived>& v) {
  nlohmann::json out = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) out.push_back(v(i));
  return out;
}

// Reads j[key] as T, or throws EnvError naming the file and the field.
template <class T>
T field(const nlohmann::json& j, const std::string& key, const std::string& file, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) throw EnvError(file + ": missing field '" + where + key + "'");
  try {
    return j.at(key).get<T>();
  } catch (const nlohmann::json::exception& e) {
    throw EnvError(file + ": field '" + where + key + "' = " + j.at(key).dump() + " has the wrong type (" + e.what() + ")");
  }
}

inline Eigen::Isometry3d isometry_from_json(const nlohmann::json& j, const std::string& file, const std::string& where) {
  const auto rows = j.get<std::vector<std::vector<double>>>();
  if (rows.size() != 4) throw EnvError(file + ": field '" + where + "' is not a 4x4 matrix: " + j.dump());
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r) {
    if (rows[static_cast<std::size_t>(r)].size() != 4)
      throw EnvError(file + ": field '" + where + "' is not a 4x4 matrix: " + j.dump());
    for (int c = 0; c < 4; ++c) m(r, c) = rows[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)];
  }
  Eigen::Isometry3d t;
  t.matrix() = m;
  return t;
}

template <class Vector>
Vector vector_from_json(const nlohmann::json& j, const std::string& file, const std::string& where) {
  const auto values = j.get<std::vector<double>>();
  Vector v;
  if (static_cast<Eigen::Index>(values.size()) != v.size())
    throw EnvError(file + ": field '" + where + "' has " + std::to_string(values.size()) + " values, expected " +
                   std::to_string(v.size()));
  for (Eigen::Index i = 0; i < v.size(); ++i) v(i) = values[static_cast<std::size_t>(i)];
  return v;
}

}  // namespace internal

/// Saves session into dir (created if missing).
template <RobotModel Robot>
void save_session(const std::filesystem::path& dir, const RecordedSession<Robot>& session) {
  using internal::vector_to_json;
  std::filesystem::create_directories(dir / "frames");
  nlohmann::json j;
  j["format"] = "hudor-session-1";
  nlohmann::json names = nlohmann::json::array();
  for (const auto& name : Robot::joint_names) names.push_back(std::string(name));
  j["joint_names"] = names;
  j["control_period_s"] = session.control_period_s;
  j["H_RW"] = internal::isometry_to_json(session.H_RW);
  const CameraIntrinsics& k = session.camera.intrinsics;
  j["camera"] = {{"width", k.width_px}, {"height", k.height_px}, {"fx", k.fx_px}, {"fy", k.fy_px}, {"cx", k.cx_px}, {"cy", k.cy_px},
                 {"H_CW", internal::isometry_to_json(session.camera.H_CW)}};
  if (!k.distortion.empty()) j["camera"]["distortion"] = k.distortion;
  nlohmann::json states = nlohmann::json::array();
  for (const auto& s : session.joint_states) {
    const Eigen::Map<const Eigen::VectorXd> tips(s.tip_positions.data(), s.tip_positions.size());
    states.push_back({{"t", s.stamp_s}, {"q", vector_to_json(s.q)}, {"tip_positions", vector_to_json(tips)}});
  }
  j["joint_states"] = states;
  nlohmann::json commands = nlohmann::json::array();
  for (const auto& c : session.commands) commands.push_back({{"t", c.stamp_s}, {"q_target", vector_to_json(c.q_target)}});
  j["commands"] = commands;
  nlohmann::json frames = nlohmann::json::array();
  for (std::size_t i = 0; i < session.frames.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "frames/%06zu.ppm", i);
    write_ppm(dir / name, session.frames[i].image);
    frames.push_back({{"t", session.frames[i].stamp_s}, {"file", name}});
  }
  j["frames"] = frames;
  write_file_atomically<EnvError>(dir / "session.json", j.dump(1) + "\n");  // written last: a complete session or none
}

/// Loads a session saved by save_session() for the same robot; validates it.
template <RobotModel Robot>
[[nodiscard]] RecordedSession<Robot> load_session(const std::filesystem::path& dir) {
  using internal::field;
  const std::string file = (dir / "session.json").string();
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) throw EnvError(file + ": is a directory, not a session file");
  const std::string text = read_file<EnvError>(file);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw EnvError(file + ": not valid JSON (" + e.what() + ")");
  }
  if (const auto format = field<std::string>(j, "format", file, ""); format != "hudor-session-1")
    throw EnvError(file + ": field 'format' = '" + format + "' is not hudor-session-1");
  const auto names = field<std::vector<std::string>>(j, "joint_names", file, "");
  if (names.size() != static_cast<std::size_t>(Robot::dof))
    throw EnvError(file + ": field 'joint_names' has " + std::to_string(names.size()) + " joints, the robot has " +
                   std::to_string(Robot::dof));
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] != Robot::joint_names[i])
      throw EnvError(file + ": field 'joint_names[" + std::to_string(i) + "]' = '" + names[i] + "', the robot has '" +
                     std::string(Robot::joint_names[i]) + "'");
  RecordedSession<Robot> s;
  s.control_period_s = field<double>(j, "control_period_s", file, "");
  s.H_RW = internal::isometry_from_json(field<nlohmann::json>(j, "H_RW", file, ""), file, "H_RW");
  const auto cam = field<nlohmann::json>(j, "camera", file, "");
  s.camera.intrinsics = {field<int>(cam, "width", file, "camera."),  field<int>(cam, "height", file, "camera."),
                         field<double>(cam, "fx", file, "camera."), field<double>(cam, "fy", file, "camera."),
                         field<double>(cam, "cx", file, "camera."), field<double>(cam, "cy", file, "camera."), {}};
  if (cam.contains("distortion")) s.camera.intrinsics.distortion = field<std::vector<double>>(cam, "distortion", file, "camera.");
  s.camera.H_CW = internal::isometry_from_json(field<nlohmann::json>(cam, "H_CW", file, "camera."), file, "camera.H_CW");
  using TipVector = Eigen::Matrix<double, 3 * Robot::num_tips, 1>;
  for (const auto& state : field<nlohmann::json>(j, "joint_states", file, "")) {
    RobotObservation<Robot> obs;
    obs.stamp_s = field<double>(state, "t", file, "joint_states[].");
    obs.q = internal::vector_from_json<Configuration<Robot>>(field<nlohmann::json>(state, "q", file, "joint_states[]."),
                                                            file, "joint_states[].q");
    const TipVector tips = internal::vector_from_json<TipVector>(
        field<nlohmann::json>(state, "tip_positions", file, "joint_states[]."), file, "joint_states[].tip_positions");
    obs.tip_positions = Eigen::Map<const TipPositions<Robot>>(tips.data());
    s.joint_states.push_back(obs);
  }
  for (const auto& command : field<nlohmann::json>(j, "commands", file, "")) {
    s.commands.push_back({field<double>(command, "t", file, "commands[]."),
                          internal::vector_from_json<Configuration<Robot>>(
                              field<nlohmann::json>(command, "q_target", file, "commands[]."), file, "commands[].q_target")});
  }
  for (const auto& frame : field<nlohmann::json>(j, "frames", file, "")) {
    CameraFrame f;
    f.stamp_s = field<double>(frame, "t", file, "frames[].");
    f.image = read_ppm(dir / field<std::string>(frame, "file", file, "frames[]."));
    s.frames.push_back(std::move(f));
  }
  try {
    s.validate();
  } catch (const EnvError& e) {
    throw EnvError(file + ": " + e.what());
  }
  return s;
}

}  // namespace hudor::env
