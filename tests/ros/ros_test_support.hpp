#pragma once
// A real ROS master on loopback for one test process (ctest runs every TEST_CASE as a process of
// its own, in parallel: each gets its own port), the fake drivers' process (fake_robot_node.cpp),
// and a spy on the command topics that records what reached the wire.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <ros/ros.h>

#include "hudor/env/safety.hpp"
#include "hudor/robots/jaco_allegro.hpp"
#include "hudor/robots/hand_traits.hpp"
#include "hudor/ros/messages.hpp"
#include "hudor/ros/ros_environment.hpp"
#include "hudor/ros/msg/kinova_msgs/JointVelocity.h"
#include "hudor/ros/node.hpp"
#include "hudor_test_support.hpp"

extern char** environ;

namespace hudor::test {

/// A child process, ended (SIGTERM, then SIGKILL) when this goes out of scope.
class ChildProcess {
 public:
  explicit ChildProcess(const std::vector<std::string>& argv) {
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    if (posix_spawn(&pid_, args[0], nullptr, nullptr, args.data(), environ) != 0)
      throw std::runtime_error("cannot start " + argv.front());
  }
  ~ChildProcess() {
    if (exit_status_ >= 0) return;
    ::kill(pid_, SIGTERM);
    for (int i = 0; i < 200; ++i) {
      if (::waitpid(pid_, nullptr, WNOHANG) == pid_) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  /// Whether the process is still running. An ended one is not reaped here (WNOWAIT): wait()
  /// reaps it and keeps its status, so the destructor never signals a pid the kernel gave away.
  [[nodiscard]] bool running() const {
    if (exit_status_ >= 0) return false;
    siginfo_t info{};
    return ::waitid(P_PID, static_cast<id_t>(pid_), &info, WEXITED | WNOHANG | WNOWAIT) == 0 && info.si_pid == 0;
  }
  /// Waits up to timeout_s for the process to end: its exit status, or -1 while it still runs.
  int wait(double timeout_s) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (exit_status_ < 0) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) exit_status_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
      else if (std::chrono::steady_clock::now() > end) return -1;
      else std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return exit_status_;
  }

 private:
  pid_t pid_ = -1;
  int exit_status_ = -1;
};

/// A free TCP port on 127.0.0.1 (the kernel's choice; released again for the master to take).
inline int free_loopback_port() {
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t length = sizeof a;
  if (::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || ::getsockname(s, reinterpret_cast<sockaddr*>(&a), &length) != 0) {
    ::close(s);
    throw std::runtime_error("no free loopback port");
  }
  ::close(s);
  return ntohs(a.sin_port);
}

inline bool port_accepts(int port) {
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  const bool ok = ::connect(s, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  ::close(s);
  return ok;
}

/// rosmaster on a private loopback port; ROS_MASTER_URI, ROS_IP and ROS_HOME (logs in a scratch
/// folder) are set for this process and the children it starts. Must exist before ros::init.
class RosMaster {
 public:
  RosMaster() : port_(free_loopback_port()), scratch_(process_scratch_dir("hudor_ros")) {
    const std::string uri = "http://127.0.0.1:" + std::to_string(port_);
    ::setenv("ROS_MASTER_URI", uri.c_str(), 1);
    ::setenv("ROS_IP", "127.0.0.1", 1);
    ::unsetenv("ROS_HOSTNAME");
    ::setenv("ROS_HOME", scratch_.c_str(), 1);
    ::setenv("ROS_LOG_DIR", (scratch_ / "log").c_str(), 1);
    master_ = std::make_unique<ChildProcess>(std::vector<std::string>{HUDOR_ROSMASTER, "--core", "-p", std::to_string(port_), "-w", "2"});
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (!port_accepts(port_)) {
      if (std::chrono::steady_clock::now() > end || !master_->running())
        throw std::runtime_error("rosmaster did not start on port " + std::to_string(port_));
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  [[nodiscard]] int port() const { return port_; }

 private:
  int port_;
  std::filesystem::path scratch_;
  std::unique_ptr<ChildProcess> master_;
};

/// The fake JACO + Allegro + camera node (driver order: arm joints 1..6, hand joints 0..15).
inline std::unique_ptr<ChildProcess> start_fake_robot(const std::vector<double>& arm, const std::vector<double>& hand,
                                                      const std::string& video = {}) {
  const auto csv = [](const std::vector<double>& v) {
    std::ostringstream s;
    s.precision(17);
    for (std::size_t i = 0; i < v.size(); ++i) s << (i ? "," : "") << v[i];
    return s.str();
  };
  std::vector<std::string> argv{HUDOR_FAKE_ROBOT, "--arm", csv(arm), "--hand", csv(hand)};
  if (!video.empty()) {
    argv.push_back("--video");
    argv.push_back(video);
  }
  return std::make_unique<ChildProcess>(argv);
}

/// Everything published on the command topics, as received, and the test's control topic.
class CommandSpy {
 public:
  struct Velocity {
    double received_s;
    std::array<float, 7> deg_s;
  };
  explicit CommandSpy(hudor::ros::Node& node) {
    auto& nh = node.handle();
    velocity_ = hudor::ros::subscribe<kinova_msgs::JointVelocity>(nh, "/j2n6s300_driver/in/joint_velocity", 1000,
                                                         [this](const kinova_msgs::JointVelocityConstPtr& m) {
                                                           std::lock_guard lock(mutex_);
                                                           velocities_.push_back({now(), {m->joint1, m->joint2, m->joint3, m->joint4,
                                                                                          m->joint5, m->joint6, m->joint7}});
                                                         });
    hand_ = hudor::ros::subscribe<hudor::ros::JointStateMessage>(nh, "/allegroHand_0/joint_cmd", 1000, [this](const hudor::ros::JointStateMessage::ConstPtr& m) {
      std::lock_guard lock(mutex_);
      hand_commands_.push_back(*m);
    });
    control_ = nh.advertise<hudor::ros::StringMessage>("/hudor_test/control", 10, true);
  }
  [[nodiscard]] static double now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  }
  [[nodiscard]] std::vector<Velocity> velocities() const {
    std::lock_guard lock(mutex_);
    return velocities_;
  }
  [[nodiscard]] std::vector<hudor::ros::JointStateMessage> hand_commands() const {
    std::lock_guard lock(mutex_);
    return hand_commands_;
  }
  void clear() {
    std::lock_guard lock(mutex_);
    velocities_.clear();
    hand_commands_.clear();
  }
  /// Sends a control word to the fake robot node and waits for it to act.
  void control(const std::string& word) {
    while (control_.getNumSubscribers() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    hudor::ros::StringMessage m;
    m.data = word;
    control_.publish(m);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }

 private:
  mutable std::mutex mutex_;
  std::vector<Velocity> velocities_;
  std::vector<hudor::ros::JointStateMessage> hand_commands_;
  ::ros::Subscriber velocity_, hand_;
  ::ros::Publisher control_;
};

/// The bridge's test set-up: the reference robot, its start in the fake drivers, the options.
namespace bridge {

using Robot = hudor::robots::JacoAllegro;
using Configuration = hudor::Configuration<Robot>;
namespace hr = hudor::ros;
namespace env = hudor::env;

inline constexpr double k_period_s = 0.1;

/// The middle of every limited joint's range, 0 for the continuous ones.
inline Configuration home() {
  Configuration q;
  for (int i = 0; i < Robot::dof; ++i) {
    const double lo = Robot::lower_limits[static_cast<std::size_t>(i)], hi = Robot::upper_limits[static_cast<std::size_t>(i)];
    q[i] = std::isfinite(lo) && std::isfinite(hi) ? 0.5 * (lo + hi) : 0.0;
  }
  return q;
}

/// Where the fake drivers start, distinct per joint: arm joint k at home + 0.02 k, hand joint k at home + 0.01 k.
inline std::vector<double> arm_start() {
  std::vector<double> v;
  for (int k = 0; k < 6; ++k) v.push_back(home()[k] + 0.02 * k);
  return v;
}
inline std::vector<double> hand_start() {
  std::vector<double> v;
  for (int k = 0; k < 16; ++k) v.push_back(home()[6 + k] + 0.01 * k);
  return v;
}

inline hr::RosEnvironmentOptions options() {
  hr::RosEnvironmentOptions o;
  o.node_name = "hudor_ros_test";
  o.control_period_s = k_period_s;
  o.connect_timeout_s = 20;
  o.reset_velocity_scale = 0.5;
  o.place_objects = [](const std::vector<env::ObjectPose>&) {};
  return o;
}

inline env::SafetyLimits<Robot> limits() {
  auto l = env::SafetyLimits<Robot>::from_model(k_period_s, 0.5);
  l.max_observation_age_s = 0.2;  // the fake drivers publish at 100 Hz; 0.2 s keeps a loaded (sanitizer) machine live
  return l;
}

/// A master, the fake drivers (with the frames of `video`, or a synthetic one), a spy.
struct Rig {
  explicit Rig(const std::string& video = {}) : fake(start_fake_robot(arm_start(), hand_start(), video)) {}
  RosMaster master;
  std::unique_ptr<ChildProcess> fake;
  hr::Node spy_node{"hudor_ros_test"};
  CommandSpy spy{spy_node};
};

}  // namespace bridge

}  // namespace hudor::test
