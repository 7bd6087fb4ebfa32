#pragma once
// The task-session options the simulated learning apps (hudor-train, hudor-eval, hudor-bc-train)
// take from their command line: --demo, --tasks, --robot and --grid, with the session's scene compiled in a scratch
// folder the caller owns (core/cleanup.hpp: removed on errors and on signals).

#include <filesystem>
#include <string>

#include "hudor/core/arguments.hpp"
#include "hudor/experiment/task_session.hpp"

namespace hudor::experiment {

/// The session options but for the demonstration (--tasks, --robot, --grid; the scene in
/// scratch_dir); source_dir holds the default tasks/ and robots/jaco_allegro.urdf.
[[nodiscard]] inline TaskSessionOptions session_options_without_demo(const Arguments& args, const std::filesystem::path& source_dir,
                                                                     const std::filesystem::path& scratch_dir) {
  TaskSessionOptions options;
  options.tasks_dir = args.text("--tasks", (source_dir / "tasks").string());
  options.robot_urdf = args.text("--robot", (source_dir / "robots" / "jaco_allegro.urdf").string());
  options.scene_dir = scratch_dir / "scene";
  options.grid_size = args.integer("--grid", options.grid_size, 2, SizeBounds::grid);
  return options;
}

/// The session options with --demo's demonstration.
[[nodiscard]] inline TaskSessionOptions session_options(const Arguments& args, const std::filesystem::path& source_dir,
                                                        const std::filesystem::path& scratch_dir) {
  const std::filesystem::path demo_dir = args.required("--demo");
  if (!std::filesystem::is_directory(demo_dir)) throw ArgumentError("--demo '" + demo_dir.string() + "' is not a directory");
  TaskSessionOptions options = session_options_without_demo(args, source_dir, scratch_dir);
  options.demo_dir = demo_dir;
  return options;
}

}  // namespace hudor::experiment
