#pragma once
// The operator of a real robot as the judge of its episodes (env::TaskJudge) and as the one who
// resets the scene between them. On the robot nothing measures the task's success: at the end of an
// episode the operator says whether it succeeded and gives the measure in the task's unit, shown
// the tracker's own estimate beside the question; before the next one the operator puts the objects
// where the session asks. How the operator is asked is an OperatorChannel: the terminal
// (TerminalOperator, below) or a ROS topic (ros/operator.hpp, which a scripted operator such as
// hudor-sim-robot's answers). Every question has a timeout, and a missing answer stops the run with
// a line saying what was asked and where to answer.
//
// OperatorJudge asks for the scene once per episode: the resets within an episode (the session's
// look at the object from home, the rollout's move to its first configuration) find the scene
// already set; after the episode is judged the next reset asks again.

#include <poll.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <numbers>
#include <optional>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "hudor/core/error.hpp"
#include "hudor/env/environment.hpp"
#include "hudor/env/task_judge.hpp"

namespace hudor::env {

/// An operator who did not answer in time, or whose channel closed.
class OperatorError : public hudor::Error {
 public:
  using hudor::Error::Error;
};

/// What the operator is told of the task: its name, the success measure, its unit and threshold.
struct OperatorTask {
  std::string task;
  std::string measure;     ///< e.g. slide_distance_cm
  std::string unit;        ///< e.g. cm
  double threshold = 0.0;  ///< the task succeeds at measure >= threshold
};

/// How an operator is asked: the scene reset before an episode, the judgement after it. Both throw
/// OperatorError naming the channel when no usable answer comes within the channel's timeout.
class OperatorChannel {
 public:
  virtual ~OperatorChannel() = default;
  /// Returns once the operator says the objects are at `objects` (world frame of the session).
  virtual void reset_scene(const std::vector<ObjectPose>& objects) = 0;
  /// The operator's account of the episode the request names.
  [[nodiscard]] virtual SuccessResult judge_episode(const JudgeRequest& request) = 0;
};

/// Parses an operator's judgement: "yes MEASURE" or "no MEASURE" (also y, n; any case), the measure
/// a finite number in the task's unit, optionally followed by the task's stages as name=yes|no.
/// Without stages the result has one, "success". Returns nullopt and sets problem for anything else.
[[nodiscard]] inline std::optional<SuccessResult> parse_judgement(const std::string& line, std::string& problem) {
  std::istringstream in(line);
  std::string word, measure;
  in >> word >> measure;
  for (char& c : word) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  SuccessResult r;
  if (word == "yes" || word == "y") r.success = true;
  else if (word == "no" || word == "n") r.success = false;
  else {
    problem = "'" + printable(line) + "' does not start with yes or no";
    return std::nullopt;
  }
  char* end = nullptr;
  r.measure = std::strtod(measure.c_str(), &end);
  if (measure.empty() || end != measure.c_str() + measure.size() || !std::isfinite(r.measure)) {
    problem = "'" + printable(line) + "': the measure '" + printable(measure) + "' is not a finite number";
    return std::nullopt;
  }
  for (std::string stage; in >> stage;) {
    const auto eq = stage.find('=');
    const std::string name = stage.substr(0, eq), value = eq == std::string::npos ? "" : stage.substr(eq + 1);
    if (name.empty() || (value != "yes" && value != "no")) {
      problem = "'" + printable(line) + "': the stage '" + printable(stage) + "' is not name=yes or name=no";
      return std::nullopt;
    }
    r.stages.push_back({name, value == "yes"});
  }
  if (r.stages.empty()) r.stages.push_back({"success", r.success});
  return r;
}

/// The tracker's estimate of an episode as one line for the operator: the object's centroid moved
/// across its surface plane (world frame, cm), and in the image.
[[nodiscard]] inline std::string describe_estimate(const JudgeRequest& request) {
  char text[256];
  const Eigen::Vector3d& d = request.tracked_displacement_m;
  std::snprintf(text, sizeof text,
                "the tracker estimates the object moved %.1f cm (x %+.1f, y %+.1f cm, world frame; image %+.3f, %+.3f of its size, rotation "
                "term %.3f)",
                100.0 * d.head<2>().norm(), 100.0 * d.x(), 100.0 * d.y(), request.tracked_motion.x(), request.tracked_motion.y(),
                request.tracked_motion.z());
  return text;
}

/// An object's pose for the operator: position (m) and yaw (deg) about the world's z, in the world
/// frame and, through H_WM (world -> table marker), from the table marker's centre.
[[nodiscard]] inline std::string describe_placement(const ObjectPose& o, const Eigen::Isometry3d& H_WM) {
  const auto yaw_deg = [](const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)) * 180.0 / std::numbers::pi; };
  const Eigen::Isometry3d in_marker = H_WM * o.H_OW;
  char text[320];
  std::snprintf(text, sizeof text, "%s at x %+.3f, y %+.3f m, yaw %+.0f deg (world); x %+.3f, y %+.3f m from the table marker's centre",
                o.name.c_str(), o.H_OW.translation().x(), o.H_OW.translation().y(), yaw_deg(o.H_OW.linear()), in_marker.translation().x(),
                in_marker.translation().y());
  return text;
}

/// Reads one line from a file descriptor within timeout_s (poll): the line without its newline,
/// or nullopt on a timeout; throws OperatorError when the input ends or cannot be read.
[[nodiscard]] inline std::optional<std::string> read_line(int fd, double timeout_s, const std::string& what) {
  std::string line;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    const double left_s = std::chrono::duration<double>(end - std::chrono::steady_clock::now()).count();
    if (left_s <= 0) return std::nullopt;
    pollfd p{fd, POLLIN, 0};
    const int ready = ::poll(&p, 1, static_cast<int>(std::ceil(left_s * 1000.0)));
    if (ready < 0 && errno == EINTR) continue;
    if (ready < 0) throw OperatorError(what + ": cannot read the answer: " + std::strerror(errno));
    if (ready == 0) continue;
    char c = 0;
    const ssize_t n = ::read(fd, &c, 1);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw OperatorError(what + ": the input ended before an answer (is standard input a terminal?)");
    if (c == '\n') return line;
    if (c != '\r') line += c;
  }
}

/// The operator at the terminal: questions on `out`, answers read from `input_fd` (standard input).
class TerminalOperator final : public OperatorChannel {
 public:
  /// H_WM: world -> table marker, to say where the objects go from the marker; timeout_s per question.
  TerminalOperator(OperatorTask task, const Eigen::Isometry3d& H_WM, double timeout_s, std::ostream& out, int input_fd = STDIN_FILENO)
      : task_(std::move(task)), H_WM_(H_WM), timeout_s_(timeout_s), out_(out), fd_(input_fd) {
    if (!(timeout_s > 0) || !std::isfinite(timeout_s)) throw OperatorError("TerminalOperator: timeout " + std::to_string(timeout_s) + " s is not positive");
  }

  void reset_scene(const std::vector<ObjectPose>& objects) override {
    out_ << "hudor: the arm is home. Reset the scene for the next episode:\n";
    for (const ObjectPose& o : objects) out_ << "  " << describe_placement(o, H_WM_) << "\n";
    out_ << "hudor: press Enter when the scene is ready (waiting up to " << timeout_s_ << " s)" << std::endl;
    if (!read_line(fd_, timeout_s_, "the scene reset"))
      throw OperatorError("the scene reset: no Enter on standard input within " + std::to_string(timeout_s_) +
                          " s (the run stops here; the last checkpoint is consistent)");
  }

  [[nodiscard]] SuccessResult judge_episode(const JudgeRequest& request) override {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s_);
    out_ << "hudor: " << request.what << " (" << task_.task << ") ended; " << describe_estimate(request) << ".\n";
    for (;;) {
      out_ << "hudor: did it succeed? Type yes or no and the " << task_.measure << " in " << task_.unit << " (success at >= "
           << task_.threshold << "), e.g. 'yes 12.5', then Enter:" << std::endl;
      const double left_s = std::chrono::duration<double>(end - std::chrono::steady_clock::now()).count();
      const auto line = read_line(fd_, left_s, request.what + ": the judgement");
      if (!line)
        throw OperatorError(request.what + ": no judgement on standard input within " + std::to_string(timeout_s_) +
                            " s (the run stops here; the last checkpoint is consistent)");
      std::string problem;
      if (auto r = parse_judgement(*line, problem)) return *r;
      out_ << "hudor: " << problem << "\n";
    }
  }

 private:
  OperatorTask task_;
  Eigen::Isometry3d H_WM_;
  double timeout_s_;
  std::ostream& out_;
  int fd_;
};

/// The operator as the judge of a session's episodes (env::TaskJudge for any Environment): it sees
/// no state during the episode (the trace stays empty) and asks the channel at its end. Its
/// place_objects(objects) is the environment's reset hook (ros::RosEnvironmentOptions::place_objects):
/// it asks for the scene once per episode. Copies share the channel and that state.
class OperatorJudge {
 public:
  explicit OperatorJudge(std::shared_ptr<OperatorChannel> channel) : state_(std::make_shared<State>()) {
    if (!channel) throw OperatorError("OperatorJudge: no channel");
    state_->channel = std::move(channel);
  }

  template <Environment Env>
  void observe(const Env& env, TaskTrace& trace) const {
    static_cast<void>(env);
    static_cast<void>(trace);
  }
  [[nodiscard]] SuccessResult judge(const TaskTrace& trace, const JudgeRequest& request) const {
    static_cast<void>(trace);
    state_->scene_set = false;  // whatever the episode did, the next one starts with a reset
    return state_->channel->judge_episode(request);
  }
  /// Asks for the scene unless it was set for these objects since the last judgement.
  void place_objects(const std::vector<ObjectPose>& objects) const {
    if (state_->scene_set && same(objects, state_->placed)) return;
    state_->channel->reset_scene(objects);
    state_->placed = objects;
    state_->scene_set = true;
  }

 private:
  struct State {
    std::shared_ptr<OperatorChannel> channel;
    std::vector<ObjectPose> placed;
    bool scene_set = false;
  };
  [[nodiscard]] static bool same(const std::vector<ObjectPose>& a, const std::vector<ObjectPose>& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
      if (a[i].name != b[i].name || !a[i].H_OW.matrix().isApprox(b[i].H_OW.matrix(), 1e-12)) return false;
    return true;
  }
  std::shared_ptr<State> state_;
};

}  // namespace hudor::env
