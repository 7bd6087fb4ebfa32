#pragma once
// The operator over two ROS topics (env::OperatorChannel; env/operator.hpp): hudor publishes each
// question on the request topic (std_msgs/String, latched: an operator who starts listening late
// still sees it) as one JSON object,
//   {"id": 3, "kind": "reset", "task": ..., "objects": [{"name", "translation_m", "rotation_wxyz"}], "text": ...}
//   {"id": 4, "kind": "judge", "task": ..., "what": "episode 2", "measure", "unit", "threshold",
//    "tracked_motion": [dx, dy, rotation], "tracked_displacement_m": [x, y, z], "text": ...}
// (poses in the session's world frame, m and unit quaternions w x y z), and waits for the answer on
// the reply topic (std_msgs/String): "<id> ready" after a reset, "<id> yes|no MEASURE [stage=yes|no ...]"
// after an episode (env::parse_judgement). Answers to other ids are ignored (a late answer to an
// earlier question); a malformed answer is reported on standard error and the question stays open
// until its timeout. A person answers with rostopic:
//   rostopic pub -1 /hudor/operator/reply std_msgs/String "data: '4 yes 12.5'"
// and hudor-sim-robot answers every question itself from the simulator's ground truth.

#include <chrono>
#include <condition_variable>
#include <deque>
#include <iostream>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <ros/ros.h>

#include "hudor/env/operator.hpp"
#include "hudor/ros/error.hpp"
#include "hudor/ros/messages.hpp"
#include "hudor/ros/node.hpp"

namespace hudor::ros {

struct OperatorTopics {
  std::string request = "/hudor/operator/request";
  std::string reply = "/hudor/operator/reply";
};

/// A pose as the operator topics carry it.
[[nodiscard]] inline nlohmann::json pose_to_operator_json(const Eigen::Isometry3d& H) {
  const Eigen::Quaterniond q(H.linear());
  const Eigen::Vector3d t = H.translation();
  return {{"translation_m", {t.x(), t.y(), t.z()}}, {"rotation_wxyz", {q.w(), q.x(), q.y(), q.z()}}};
}

/// The objects of a reset request; throws RosError naming the topic and the field.
[[nodiscard]] inline std::vector<env::ObjectPose> objects_from_operator_json(const nlohmann::json& request, const std::string& topic) {
  std::vector<env::ObjectPose> out;
  try {
    for (const nlohmann::json& o : request.at("objects")) {
      const auto t = o.at("translation_m").get<std::vector<double>>();
      const auto q = o.at("rotation_wxyz").get<std::vector<double>>();
      if (t.size() != 3 || q.size() != 4) throw RosError(topic + ": field 'objects': translation_m needs 3 and rotation_wxyz 4 numbers");
      const Eigen::Quaterniond rotation(q[0], q[1], q[2], q[3]);
      if (!(std::abs(rotation.norm() - 1.0) < 1e-6)) throw RosError(topic + ": field 'objects': rotation_wxyz is not a unit quaternion");
      env::ObjectPose pose;
      pose.name = o.at("name").get<std::string>();
      pose.H_OW = Eigen::Translation3d(t[0], t[1], t[2]) * rotation.normalized();
      out.push_back(pose);
    }
  } catch (const nlohmann::json::exception& e) {
    throw RosError(topic + ": field 'objects': " + e.what());
  }
  return out;
}

class RosOperator final : public env::OperatorChannel {
 public:
  /// Advertises the request topic and subscribes to the reply topic; timeout_s bounds each question.
  RosOperator(env::OperatorTask task, OperatorTopics topics, double timeout_s, const std::string& node_name = "hudor",
              double connect_timeout_s = 10.0)
      : task_(std::move(task)), topics_(std::move(topics)), timeout_s_(timeout_s), node_(node_name, connect_timeout_s) {
    if (!(timeout_s > 0) || !std::isfinite(timeout_s)) throw RosError("RosOperator: timeout " + std::to_string(timeout_s) + " s is not positive");
    reply_sub_ = subscribe<StringMessage>(node_.handle(), topics_.reply, 10, [this](const StringMessage::ConstPtr& m) {
      std::lock_guard lock(mutex_);
      replies_.push_back(to_std_string(m->data));
      arrived_.notify_all();
    });
    request_pub_ = node_.handle().advertise<StringMessage>(topics_.request, 10, true);
  }
  ~RosOperator() override { reply_sub_.shutdown(); }
  RosOperator(const RosOperator&) = delete;
  RosOperator& operator=(const RosOperator&) = delete;

  void reset_scene(const std::vector<env::ObjectPose>& objects) override {
    nlohmann::json request{{"kind", "reset"}, {"task", task_.task}};
    nlohmann::json list = nlohmann::json::array();
    std::string text = "reset the scene:";
    for (const env::ObjectPose& o : objects) {
      nlohmann::json j = pose_to_operator_json(o.H_OW);
      j["name"] = o.name;
      list.push_back(j);
      text += ' ';  // not " " + ...: GCC 12's -Wrestrict misfires on that operator+ at -O3
      text += describe_pose(o);
    }
    request["objects"] = list;
    const int id = ask(request, text + "; answer '<id> ready'");
    for (;;) {
      if (const std::string answer = await(id, "the scene reset"); answer == "ready") return;
      else std::cerr << "hudor: " << topics_.reply << ": answer '" << printable(answer) << "' to reset request " << id << " is not 'ready'\n";
    }
  }

  [[nodiscard]] env::SuccessResult judge_episode(const env::JudgeRequest& r) override {
    const nlohmann::json request{{"kind", "judge"},
                                 {"task", task_.task},
                                 {"what", r.what},
                                 {"measure", task_.measure},
                                 {"unit", task_.unit},
                                 {"threshold", task_.threshold},
                                 {"tracked_motion", {r.tracked_motion.x(), r.tracked_motion.y(), r.tracked_motion.z()}},
                                 {"tracked_displacement_m", {r.tracked_displacement_m.x(), r.tracked_displacement_m.y(), r.tracked_displacement_m.z()}}};
    const int id = ask(request, r.what + " ended; " + env::describe_estimate(r) + "; answer '<id> yes|no " + task_.measure + "'");
    for (;;) {
      const std::string answer = await(id, r.what + ": the judgement");
      std::string problem;
      if (auto result = env::parse_judgement(answer, problem)) return *result;
      std::cerr << "hudor: " << topics_.reply << ": judgement " << id << ": " << problem << "\n";
    }
  }

  [[nodiscard]] const OperatorTopics& topics() const { return topics_; }

 private:
  [[nodiscard]] static std::string describe_pose(const env::ObjectPose& o) {
    std::ostringstream s;
    s.precision(3);
    s << o.name << " at (" << o.H_OW.translation().x() << ", " << o.H_OW.translation().y() << ", " << o.H_OW.translation().z() << ") m";
    return s.str();
  }

  // Publishes the request with the next id; returns the id.
  int ask(nlohmann::json request, const std::string& text) {
    std::lock_guard lock(mutex_);
    const int id = ++last_id_;
    request["id"] = id;
    request["text"] = "question " + std::to_string(id) + ": " + text;
    StringMessage m;
    m.data = to_ros_string(request.dump());
    request_pub_.publish(m);
    std::ostringstream line;  // its own stream: the caller's std::cerr may be set to a precision of its own
    line << "hudor: asked the operator on " << topics_.request << ": " << request["text"].get<std::string>() << " (on " << topics_.reply
         << ", within " << timeout_s_ << " s)\n";
    std::cerr << line.str() << std::flush;
    return id;
  }

  // The body of the first reply "<id> body"; throws env::OperatorError at the deadline.
  std::string await(int id, const std::string& what) {
    std::unique_lock lock(mutex_);
    if (deadline_id_ != id) {
      deadline_id_ = id;
      deadline_ = std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(timeout_s_));
    }
    for (;;) {
      while (!replies_.empty()) {
        const std::string reply = replies_.front();
        replies_.pop_front();
        std::istringstream in(reply);
        int reply_id = 0;
        if (!(in >> reply_id) || reply_id != id) continue;  // another question's answer
        std::string body;
        std::getline(in >> std::ws, body);
        return body;
      }
      if (arrived_.wait_until(lock, deadline_) == std::cv_status::timeout && replies_.empty())
        throw env::OperatorError(what + ": no answer to question " + std::to_string(id) + " on " + topics_.reply + " within " +
                                 std::to_string(timeout_s_) + " s (the question is on " + topics_.request +
                                 "; the run stops here, the last checkpoint is consistent)");
    }
  }

  env::OperatorTask task_;
  OperatorTopics topics_;
  double timeout_s_;
  // What the reply callback touches outlives the node (destroyed first: its spinner stops).
  std::mutex mutex_;
  std::condition_variable arrived_;
  std::deque<std::string> replies_;
  int last_id_ = 0;
  int deadline_id_ = 0;
  std::chrono::steady_clock::time_point deadline_;
  Node node_;
  ::ros::Subscriber reply_sub_;
  ::ros::Publisher request_pub_;
};

}  // namespace hudor::ros
