#pragma once
// The task-session options the simulated learning apps (hudor-train, hudor-eval) take from their
// command line: --demo, --tasks, --robot and --grid, with the session's scene compiled in a scratch
// folder the caller owns (core/cleanup.hpp: removed on errors and on signals).

#include <filesystem>
#include <string>

#include "hudor/core/arguments.hpp"
#include "hudor/experiment/task_session.hpp"

namespace hudor::experiment {

/// The session options; source_dir holds the default tasks/ and robots/jaco_allegro.urdf.
[[nodiscard]] inline TaskSessionOptions session_options(const Arguments& args, const std::filesystem::path& source_dir,
                                                             const std::filesystem::path& scratch_dir) {
  namespace fs = std::filesystem;
  TaskSessionOptions options;
  options.demo_dir = args.required("--demo");
  if (!fs::is_directory(options.demo_dir)) throw ArgumentError("--demo '" + options.demo_dir.string() + "' is not a directory");
  options.tasks_dir = args.text("--tasks", (source_dir / "tasks").string());
  options.robot_urdf = args.text("--robot", (source_dir / "robots" / "jaco_allegro.urdf").string());
  options.scene_dir = scratch_dir / "scene";
  options.grid_size = args.integer("--grid", 50, 2, SizeBounds::grid);
  return options;
}

}  // namespace hudor::experiment
