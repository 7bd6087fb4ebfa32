#pragma once
// One thread that runs the tasks handed to it, in order, and only them: what must stay on one
// thread for its whole life (an OSMesa context, a simulated environment with its renderer) lives
// in the tasks of one WorkerThread. A task's result or exception comes back through its future.
// Started after handle_stop_signals (core/cleanup.hpp), the thread blocks SIGINT and SIGTERM as
// its starter does.

#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <future>
#include <mutex>
#include <thread>
#include <type_traits>
#include <utility>

namespace hudor {

class WorkerThread {
 public:
  WorkerThread() : thread_([this] { loop(); }) {}
  WorkerThread(const WorkerThread&) = delete;
  WorkerThread& operator=(const WorkerThread&) = delete;
  /// Runs the tasks already handed over, then joins the thread.
  ~WorkerThread() {
    {
      const std::lock_guard lock(mutex_);
      stopping_ = true;
    }
    wake_.notify_one();
    thread_.join();
  }

  /// Hands task (callable with no arguments) to the thread; its result, or the exception it
  /// threw, through the future.
  template <class Task>
  [[nodiscard]] std::future<std::invoke_result_t<Task&>> submit(Task task) {
    using Result = std::invoke_result_t<Task&>;
    auto packaged = std::make_shared<std::packaged_task<Result()>>(std::move(task));
    std::future<Result> result = packaged->get_future();
    {
      const std::lock_guard lock(mutex_);
      tasks_.emplace_back([packaged] { (*packaged)(); });
    }
    wake_.notify_one();
    return result;
  }

 private:
  void loop() {
    while (true) {
      std::function<void()> task;
      {
        std::unique_lock lock(mutex_);
        wake_.wait(lock, [this] { return stopping_ || !tasks_.empty(); });
        if (tasks_.empty()) return;
        task = std::move(tasks_.front());
        tasks_.pop_front();
      }
      task();  // a packaged task: its exception goes to its future
    }
  }

  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::function<void()>> tasks_;
  bool stopping_ = false;
  std::thread thread_;  // last: started once the members it uses exist
};

}  // namespace hudor
