#pragma once
// A task's scene for the tests: the task built from its file in tasks/, in the test environment.

#include <memory>
#include <string>
#include <vector>

#include <unistd.h>

#include "hudor/sim/task_description.hpp"
#include "hudor/sim/tasks.hpp"
#include "sim_test_support.hpp"

namespace hudor::test {

inline sim::TaskDescription description(const std::string& task) {
  return sim::load_task_description(source_dir() / "tasks" / (task + ".json"));
}

// A new object's task file (tasks/new_objects/<task>_<variant>.json).
inline sim::TaskDescription new_object(const std::string& file) {
  return sim::load_task_description(source_dir() / "tasks" / "new_objects" / (file + ".json"));
}

// The new objects' task files of the paper's Fig. 5.
inline const std::vector<std::string> k_new_objects{"card_sliding_tea_bag", "card_sliding_tissue", "card_sliding_large_card",
                                                    "bread_picking_sculpture", "bread_picking_peg"};

// Its scene files go to a folder of its own process: ctest runs a binary's test cases side by side.
struct TaskScene {
  std::unique_ptr<sim::SimTask> task;
  SimEnv env;
  explicit TaskScene(const std::string& name) : TaskScene(description(name), name) {}
  TaskScene(const sim::TaskDescription& d, const std::string& scratch)
      : task(sim::make_task(d)), env(sim_options("task_" + scratch + "_" + std::to_string(::getpid())), task->demonstration_scene_content({})) {}
};

}  // namespace hudor::test
