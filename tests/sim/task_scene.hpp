#pragma once
// A task's scene for the tests: the task built from its file in tasks/, in the test environment.

#include <memory>
#include <string>

#include "hudor/sim/task_description.hpp"
#include "hudor/sim/tasks.hpp"
#include "sim_test_support.hpp"

namespace hudor::test {

inline sim::TaskDescription description(const std::string& task) {
  return sim::load_task_description(source_dir() / "tasks" / (task + ".json"));
}

struct TaskScene {
  std::unique_ptr<sim::SimTask> task;
  SimEnv env;
  explicit TaskScene(const std::string& name)
      : task(sim::make_task(description(name))), env(sim_options("task_" + name), task->demonstration_scene_content({})) {}
};

}  // namespace hudor::test
