#pragma once
// The simulator as a ROS robot (hudor-sim-robot): a task's MuJoCo scene behind the real drivers'
// topics, units and rates, so that the whole real-robot workflow (calibrate, record, retarget,
// train, evaluate: docs/real_robot.md) runs with no robot, and is tested end to end.
//
//   the JACO2 (kinova-ros j2n6s300_driver)  out/joint_state (rad, joints 1-6 and the 3 fingers, 100 Hz);
//                                           in/joint_velocity (kinova_msgs/JointVelocity, deg/s): each
//                                           joint's position target moves at the streamed velocity, and
//                                           holds when the stream is older than driver_timeout_s
//   the Allegro (allegro_hand_ros)          joint_states (rad, 100 Hz); joint_cmd positions, by name
//   the camera                              Image (rgb8) + CameraInfo, rendered from the scene
//   the headset                             the fingertips (geometry_msgs/PoseArray, headset frame)
//                                           while the scripted human does the task, and the table
//                                           marker as the headset sees it (geometry_msgs/PoseStamped)
//   the operator                            answers every question on the operator topics
//                                           (ros/operator.hpp) from the simulator's ground truth
//
// The scripted human's demonstration is simulated once at start-up in this scene (as hudor-make-demo
// does, the robot parked at home) and played at its own pace, fingertips and camera frames stamped
// with their simulated instants, when the fingertip topic gets its first subscriber (a recorder):
// the frames all along, the fingertips while the human does the task (the demonstration's pinch).
// Its headset errors (seeded) also give the headset's view of the table marker. The ArUco hand
// marker (id 181) rides on the end effector where vision::hand_marker_corners() says, so that
// hudor-calibrate finds the robot base from the rendered frames. Physics runs in real time on the
// caller's thread (slower when the machine cannot keep up: the node reports its real-time factor);
// joint states go out from a thread of their own, so the feeds stay live while a frame renders.
// /hudor_sim_robot/control (std_msgs/String) takes "quiet arm", "quiet hand", "quiet camera" (that
// feed stops publishing) and "resume", for the tests of a silenced topic.

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <ros/ros.h>

#include "hudor/core/cleanup.hpp"
#include "hudor/core/random.hpp"
#include "hudor/sim/error.hpp"
#include "hudor/sim/human_demo.hpp"
#include "hudor/ros/calibration_capture.hpp"
#include "hudor/ros/camera.hpp"
#include "hudor/ros/demonstration_recorder.hpp"
#include "hudor/ros/joint_map.hpp"
#include "hudor/ros/kinova.hpp"
#include "hudor/ros/messages.hpp"
#include "hudor/ros/msg/kinova_msgs/JointVelocity.h"
#include "hudor/ros/node.hpp"
#include "hudor/ros/operator.hpp"
#include "hudor/ros/ros_environment.hpp"
#include "hudor/sim/aruco_texture.hpp"
#include "hudor/sim/mujoco_env.hpp"
#include "hudor/sim/tasks.hpp"
#include "hudor/vision/calibration_solver.hpp"

namespace hudor::sim {

struct SimRobotTopics {
  ros::ArmFeedOptions arm;    ///< state_topic, velocity_topic and the driver's joint names
  ros::HandFeedOptions hand;  ///< state_topic, command_topic and the controller's joint names
  ros::CameraTopics camera;
  std::string fingertips = ros::RecorderOptions{}.fingertip_topic;  ///< geometry_msgs/PoseArray, headset frame (hudor-record-demo's)
  std::string headset_marker = ros::LiveCaptureOptions{}.headset_marker_topic;  ///< geometry_msgs/PoseStamped: the table marker in the headset frame (hudor-calibrate --live's)
  ros::OperatorTopics operator_topics;
  std::string control = "/hudor_sim_robot/control";
};

struct SimRobotOptions {
  std::filesystem::path task_file;   ///< tasks/<task>.json
  std::filesystem::path robot_urdf;  ///< robots/jaco_allegro.urdf
  std::filesystem::path scene_dir;   ///< the compiled scene goes here
  std::uint64_t seed = 0;            ///< the scripted human's demonstration and the headset errors (hudor-make-demo --seed)
  bool demonstrate = true;           ///< play the demonstration when the fingertip topic gets a subscriber
  double camera_rate_hz = 15.0;      ///< the live camera (the demonstration's frames keep their own rate)
  double state_rate_hz = 100.0;      ///< joint states (the driver at status_interval_seconds 0.01)
  double headset_marker_rate_hz = 10.0;
  double headset_marker_noise_m = 0.001;    ///< per sample and axis, about the headset's estimate
  double headset_marker_noise_rad = 0.001;  ///< per sample
  double driver_timeout_s = 0.05;    ///< an older velocity stream stops the arm (the JACO's DSP loop)
  double trace_period_s = 0.05;      ///< the judge's ground-truth states during an episode (simulated time)
  SimRobotTopics topics;
  std::string node_name = "hudor_sim_robot";
};

/// What a run of the node did.
struct SimRobotReport {
  double simulated_s = 0.0;
  double wall_s = 0.0;
  int resets = 0;
  int judgements = 0;
  bool demonstrated = false;
};

/// One line for the judge's answer: "yes|no MEASURE stage=yes|no ..." (env::parse_judgement).
[[nodiscard]] inline std::string judgement_line(const env::SuccessResult& r) {
  std::ostringstream out;
  out << std::setprecision(9) << (r.success ? "yes " : "no ") << r.measure;
  for (const env::Stage& s : r.stages) out << " " << s.name << "=" << (s.reached ? "yes" : "no");
  return out.str();
}

template <RobotModel Robot>
class SimRobot {
 public:
  explicit SimRobot(SimRobotOptions options)
      : options_(std::move(options)),
        task_(sim::make_task(sim::load_task_description(options_.task_file))),
        env_(environment_options(), scene_content()),
        arm_map_(options_.topics.arm.joints, "arm"),
        hand_map_(options_.topics.hand.joints, "hand") {
    if (!(options_.camera_rate_hz > 0) || !(options_.state_rate_hz > 0) || !(options_.headset_marker_rate_hz > 0))
      throw SimError("SimRobotOptions: the camera, state and headset marker rates must be positive");
    q_home_ = sim::MujocoEnvironment<Robot>::default_home_configuration();
    marker_body_ = env_.scene().body_id(k_marker_body);
    end_effector_ = env_.scene().body_id(k_end_effector);
    // The scripted demonstration (its objects' start and headset errors drawn from the seed, as
    // hudor-make-demo's), then the scene at its start with the human hand parked: what the camera
    // shows until the demonstration plays.
    HumanDemoOptions demo;
    demo.seed = options_.seed;
    demo.render = options_.demonstrate;
    if (options_.demonstrate) {
      run_ = run_human_demonstration(env_, *task_, demo);
      headset_errors_ = run_->headset_errors;
      start_objects_ = run_->initial_objects;
    } else {
      SplitMix64 rng(options_.seed);  // the draws of run_human_demonstration, in its order
      start_objects_ = task_->sample_initial_objects(rng);
      headset_errors_ = sim::HeadsetErrors::draw(demo.headset, rng);
    }
    headset_ = demo.headset;
    env_.reset({q_home_, start_objects_});
    place_hand_marker();
    q_target_ = q_home_;
    q_shared_ = env_.scene().joint_positions();
  }
  SimRobot(const SimRobot&) = delete;
  SimRobot& operator=(const SimRobot&) = delete;

  /// The scene's objects where the demonstration started (or would have).
  [[nodiscard]] const std::vector<env::ObjectPose>& start_objects() const { return start_objects_; }

  /// Connects to the ROS master, serves the topics and steps the scene in real time until a stop
  /// signal (core/cleanup.hpp); `ready` is called once everything is advertised.
  template <class Ready>
  SimRobotReport run(Ready&& ready) {
    ros::Node node(options_.node_name, 10.0);
    ::ros::NodeHandle& nh = node.handle();
    const SimRobotTopics& t = options_.topics;
    arm_state_ = nh.advertise<ros::JointStateMessage>(t.arm.state_topic, 10);
    hand_state_ = nh.advertise<ros::JointStateMessage>(t.hand.state_topic, 10);
    image_pub_ = nh.advertise<ros::ImageMessage>(t.camera.image, 2);
    info_pub_ = nh.advertise<ros::CameraInfoMessage>(t.camera.info, 2);
    tips_pub_ = nh.advertise<ros::PoseArrayMessage>(t.fingertips, 100);
    marker_pub_ = nh.advertise<ros::PoseStampedMessage>(t.headset_marker, 10);
    reply_pub_ = nh.advertise<ros::StringMessage>(t.operator_topics.reply, 10);
    const auto velocity_sub = ros::subscribe<kinova_msgs::JointVelocity>(nh, t.arm.velocity_topic, 10, [this](const kinova_msgs::JointVelocityConstPtr& m) {
      const float deg_s[7] = {m->joint1, m->joint2, m->joint3, m->joint4, m->joint5, m->joint6, m->joint7};
      std::lock_guard lock(mutex_);
      for (int k = 0; k < arm_map_.size(); ++k) arm_velocity_[static_cast<std::size_t>(k)] = deg_s[k] / ros::k_degrees_per_radian;
      velocity_received_ = clock_.now();
    });
    const auto hand_sub = ros::subscribe<ros::JointStateMessage>(nh, t.hand.command_topic, 10, [this](const ros::JointStateMessage::ConstPtr& m) {
      std::lock_guard lock(mutex_);
      if (m->position.size() != m->name.size() || !hand_map_.locate(m->name).empty()) {
        std::cerr << "hudor-sim-robot: " << options_.topics.hand.command_topic << ": a command without every joint by name: ignored\n";
        return;
      }
      for (int k = 0; k < hand_map_.size(); ++k)
        q_target_[hand_map_.model_index(k)] = m->position[static_cast<std::size_t>(hand_map_.message_index(k))];
    });
    const auto request_sub = ros::subscribe<ros::StringMessage>(nh, t.operator_topics.request, 10, [this](const ros::StringMessage::ConstPtr& m) {
      std::lock_guard lock(mutex_);
      requests_.push_back(ros::to_std_string(m->data));
    });
    const auto control_sub = ros::subscribe<ros::StringMessage>(nh, t.control, 10, [this](const ros::StringMessage::ConstPtr& m) {
      const std::string word = ros::to_std_string(m->data);
      if (word == "quiet arm") quiet_arm_ = true;
      else if (word == "quiet hand") quiet_hand_ = true;
      else if (word == "quiet camera") quiet_camera_ = true;
      else if (word == "resume") quiet_arm_ = quiet_hand_ = quiet_camera_ = false;
      else std::cerr << "hudor-sim-robot: " << options_.topics.control << ": unknown word '" << printable(word) << "'\n";
      std::cerr << "hudor-sim-robot: control: " << word << "\n";
    });
    std::atomic<bool> stop{false};
    std::thread states([&] { publish_states(stop); });
    ready();
    SimRobotReport report;
    try {
      loop(report);
    } catch (...) {
      stop = true;
      states.join();
      throw;
    }
    stop = true;
    states.join();
    return report;
  }

 private:
  static constexpr const char* k_marker_body = "hudor_hand_marker";
  static constexpr const char* k_end_effector = "j2n6s300_end_effector";
  static constexpr double k_tick_s = 0.01;  // the physics is stepped and the arm's stream integrated at 100 Hz

  [[nodiscard]] sim::MujocoEnvOptions environment_options() const {
    sim::MujocoEnvOptions o;
    o.scene.robot_urdf = options_.robot_urdf;
    o.scene.work_dir = options_.scene_dir;
    o.control_period_s = k_tick_s;
    return o;
  }
  // The task's demonstration scene (objects and the human hand) and the hand marker: a mocap body
  // that follows the end effector (place_hand_marker), drawn only.
  [[nodiscard]] sim::SceneContent scene_content() const {
    sim::SceneContent c = task_->demonstration_scene_content(sim::HumanHandSpec{});
    sim::ArucoMarkerSpec marker;
    marker.id = vision::ReferenceMarkers::hand_id;
    marker.side_m = vision::ReferenceMarkers::length_m;
    std::filesystem::create_directories(options_.scene_dir);
    sim::write_aruco_marker_png(options_.scene_dir / "aruco_hand.png", marker);
    c.asset_xml += "    <texture name=\"aruco_hand\" type=\"2d\" file=\"aruco_hand.png\"/>\n"
                   "    <material name=\"aruco_hand\" texture=\"aruco_hand\" texrepeat=\"1 1\" texuniform=\"false\" specular=\"0\" shininess=\"0\"/>\n";
    const double half = marker.textured_side_m() / 2;
    c.worldbody_xml += "    <body name=\"" + std::string(k_marker_body) + "\" mocap=\"true\" pos=\"0 0 3\">\n      <geom type=\"plane\" size=\"" +
                       sim::internal::fmt(half) + " " + sim::internal::fmt(half) +
                       " 0.01\" material=\"aruco_hand\" contype=\"0\" conaffinity=\"0\"/>\n    </body>\n";
    return c;
  }
  // H_MW of the hand marker from the end effector's pose in the scene: the marker frame (x right, y
  // up, z out of the marker) has its centre and axes where vision::hand_marker_corners() puts them.
  void place_hand_marker() {
    sim::MujocoScene& scene = env_.scene();
    const Eigen::Isometry3d H_EW = scene.body_pose(end_effector_);
    const Eigen::Matrix<double, 3, 4> corners = vision::hand_marker_corners();
    Eigen::Isometry3d H_ME = Eigen::Isometry3d::Identity();
    H_ME.translation() = corners.rowwise().mean();
    H_ME.linear().col(0) = (corners.col(1) - corners.col(0)).normalized();
    H_ME.linear().col(1) = (corners.col(0) - corners.col(3)).normalized();
    H_ME.linear().col(2) = H_ME.linear().col(0).cross(H_ME.linear().col(1));
    const Eigen::Isometry3d H_MW = H_EW * H_ME;
    mjData* d = scene.data();
    const int mocap = scene.model()->body_mocapid[marker_body_];
    const Eigen::Quaterniond q(H_MW.linear());
    for (int a = 0; a < 3; ++a) d->mocap_pos[3 * mocap + a] = H_MW.translation()[a];
    d->mocap_quat[4 * mocap] = q.w();
    d->mocap_quat[4 * mocap + 1] = q.x();
    d->mocap_quat[4 * mocap + 2] = q.y();
    d->mocap_quat[4 * mocap + 3] = q.z();
  }

  // Joint states at state_rate_hz from the latest simulated configuration.
  void publish_states(const std::atomic<bool>& stop) {
    ros::JointStateMessage arm, hand;
    for (int k = 0; k < arm_map_.size(); ++k) arm.name.push_back(ros::to_ros_string(arm_map_.driver_name(k)));
    for (int k = 1; k <= 3; ++k) arm.name.push_back(ros::to_ros_string("j2n6s300_joint_finger_" + std::to_string(k)));  // the JACO's fingers
    for (int k = 0; k < hand_map_.size(); ++k) hand.name.push_back(ros::to_ros_string(hand_map_.driver_name(k)));
    arm.position.assign(arm.name.size(), 0.0);
    hand.position.assign(hand.name.size(), 0.0);
    auto next = std::chrono::steady_clock::now();
    const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(1.0 / options_.state_rate_hz));
    while (!stop && ::ros::ok()) {
      {
        std::lock_guard lock(mutex_);
        for (int k = 0; k < arm_map_.size(); ++k) arm.position[static_cast<std::size_t>(k)] = q_shared_[arm_map_.model_index(k)];
        for (int k = 0; k < hand_map_.size(); ++k) hand.position[static_cast<std::size_t>(k)] = q_shared_[hand_map_.model_index(k)];
      }
      arm.header.stamp = hand.header.stamp = ::ros::Time::now();
      if (!quiet_arm_) arm_state_.publish(arm);
      if (!quiet_hand_) hand_state_.publish(hand);
      next += period;
      std::this_thread::sleep_until(next);
    }
  }

  void loop(SimRobotReport& report) {
    using Clock = std::chrono::steady_clock;
    const auto start = Clock::now();
    auto next = start;
    const auto tick = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(k_tick_s));
    double next_camera_s = 0, next_marker_s = 0, next_trace_s = 0, last_report_s = 0;
    SplitMix64 noise(options_.seed + 1);
    Eigen::VectorXd arm_target(arm_map_.size());
    for (int k = 0; k < arm_map_.size(); ++k) arm_target[k] = q_target_[arm_map_.model_index(k)];
    while (!stop_requested() && ::ros::ok()) {
      const double now_s = clock_.now();
      // The arm: the position target moves at the streamed velocity while the stream is live.
      {
        std::lock_guard lock(mutex_);
        if (now_s - velocity_received_ <= options_.driver_timeout_s)
          for (int k = 0; k < arm_map_.size(); ++k) arm_target[k] += arm_velocity_[static_cast<std::size_t>(k)] * k_tick_s;
        for (int k = 0; k < arm_map_.size(); ++k) {
          const auto i = static_cast<std::size_t>(arm_map_.model_index(k));
          arm_target[k] = std::clamp(arm_target[k], Robot::lower_limits[i], Robot::upper_limits[i]);
          q_target_[arm_map_.model_index(k)] = arm_target[k];
        }
        command_ = q_target_;
      }
      env_.send_joint_targets(command_);
      place_hand_marker();
      report.simulated_s += k_tick_s;
      {
        std::lock_guard lock(mutex_);
        q_shared_ = env_.scene().joint_positions();
      }
      if (recording_ && env_.time_s() >= next_trace_s - 1e-9) {
        trace_.push_back(task_->observe(env_.scene()));
        next_trace_s = env_.time_s() + options_.trace_period_s;
      }
      answer_requests(report, next_trace_s);
      if (playing_) play_demonstration(now_s);
      else if (options_.demonstrate && run_ && !report.demonstrated && tips_pub_.getNumSubscribers() > 0) {
        playing_ = true;
        report.demonstrated = true;
        play_start_s_ = now_s;
        play_stamp_ = ::ros::Time::now();
        next_tip_ = next_frame_ = 0;
        std::cerr << "hudor-sim-robot: a recorder listens on " << options_.topics.fingertips << ": the scripted human does the task ("
                  << run_->demonstration.fingertips.time_s.back() << " s)" << std::endl;
      }
      if (!playing_ && now_s >= next_camera_s) {
        next_camera_s = now_s + 1.0 / options_.camera_rate_hz;
        env_.render_now(frame_);
        publish_frame(frame_, ::ros::Time::now());
      }
      if (now_s >= next_marker_s) {
        next_marker_s = now_s + 1.0 / options_.headset_marker_rate_hz;
        publish_headset_marker(noise);
      }
      report.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
      if (report.wall_s - last_report_s > 10.0) {
        last_report_s = report.wall_s;
        if (report.simulated_s < 0.9 * report.wall_s)
          std::cerr << "hudor-sim-robot: real-time factor " << std::setprecision(2) << report.simulated_s / report.wall_s
                    << " (the machine is slower than real time)\n";
      }
      next += tick;
      if (next < Clock::now() - 10 * tick) next = Clock::now();  // fell behind: restart the schedule
      std::this_thread::sleep_until(next);
    }
  }

  void publish_frame(const env::RgbImage& image, const ::ros::Time& stamp) {
    if (quiet_camera_) return;
    ros::ImageMessage m;
    m.header.stamp = stamp;
    m.height = static_cast<unsigned>(image.height);
    m.width = static_cast<unsigned>(image.width);
    m.encoding = "rgb8";
    m.step = static_cast<unsigned>(3 * image.width);
    m.data.assign(image.data.begin(), image.data.end());
    const env::CameraIntrinsics k = env_.camera().intrinsics;
    ros::CameraInfoMessage info;
    info.header.stamp = stamp;
    info.width = static_cast<unsigned>(k.width_px);
    info.height = static_cast<unsigned>(k.height_px);
    info.K = {k.fx_px, 0.0, k.cx_px, 0.0, k.fy_px, k.cy_px, 0.0, 0.0, 1.0};
    info.distortion_model = "plumb_bob";
    info.D.assign(5, 0.0);
    image_pub_.publish(m);
    info_pub_.publish(info);
  }

  // The table marker as the headset sees it (marker -> headset): its estimate of H_OW in the
  // marker's frame, inverted, with a little noise per sample.
  void publish_headset_marker(SplitMix64& rng) {
    const auto draw3 = [&rng] {  // in order: the arguments of a constructor are evaluated in no fixed order
      Eigen::Vector3d v;
      for (int a = 0; a < 3; ++a) v[a] = standard_normal(rng);
      return v;
    };
    const Eigen::Isometry3d H_MW = env_.scene().marker_pose();
    Eigen::Isometry3d H_MO = headset_errors_.H_OW_estimated.inverse() * H_MW;
    const Eigen::Vector3d axis = draw3();
    const double angle = options_.headset_marker_noise_rad * standard_normal(rng);
    H_MO.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix() * H_MO.linear();
    H_MO.translation() += options_.headset_marker_noise_m * draw3();
    ros::PoseStampedMessage m;
    m.header.stamp = ::ros::Time::now();
    m.header.frame_id = "headset";
    const Eigen::Quaterniond q(H_MO.linear());
    m.pose.position.x = H_MO.translation().x();
    m.pose.position.y = H_MO.translation().y();
    m.pose.position.z = H_MO.translation().z();
    m.pose.orientation.w = q.w();
    m.pose.orientation.x = q.x();
    m.pose.orientation.y = q.y();
    m.pose.orientation.z = q.z();
    marker_pub_.publish(m);
  }

  // The demonstration's samples and frames due by now, stamped at their simulated instants.
  void play_demonstration(double now_s) {
    const retarget::Demonstration& demo = run_->demonstration;
    const double t = now_s - play_start_s_;
    while (next_tip_ < demo.fingertips.size() && demo.fingertips.time_s[static_cast<std::size_t>(next_tip_)] <= t) {
      // The headset streams the hand while the human does the task (the demonstration's pinch):
      // not the scripted hand parked out of reach before and after it.
      const double sample_s = demo.fingertips.time_s[static_cast<std::size_t>(next_tip_)];
      if (sample_s >= demo.pinch.start_s && sample_s <= demo.pinch.end_s) {
        ros::PoseArrayMessage m;
        m.header.stamp = play_stamp_ + ::ros::Duration(sample_s);
        m.header.frame_id = "headset";
        for (int f = 0; f < retarget::k_num_fingertips; ++f) {
          geometry_msgs::Pose_<ros::RosAllocator<void>> p;
          p.position.x = demo.fingertips.position_m(3 * f, next_tip_);
          p.position.y = demo.fingertips.position_m(3 * f + 1, next_tip_);
          p.position.z = demo.fingertips.position_m(3 * f + 2, next_tip_);
          p.orientation.w = 1.0;
          m.poses.push_back(p);
        }
        tips_pub_.publish(m);
      }
      ++next_tip_;
    }
    while (next_frame_ < static_cast<int>(run_->frames.size()) && demo.frames.time_s[static_cast<std::size_t>(next_frame_)] <= t) {
      publish_frame(run_->frames[static_cast<std::size_t>(next_frame_)], play_stamp_ + ::ros::Duration(demo.frames.time_s[static_cast<std::size_t>(next_frame_)]));
      ++next_frame_;
    }
    if (next_tip_ >= demo.fingertips.size() && next_frame_ >= static_cast<int>(run_->frames.size())) {
      playing_ = false;
      std::cerr << "hudor-sim-robot: the demonstration is over (" << demo.fingertips.size() << " fingertip samples, " << run_->frames.size()
                << " frames)" << std::endl;
    }
  }

  // The operator's questions: a reset places the objects (the arm is home) and starts the ground
  // truth's trace; a judgement applies the task's success measure to it.
  void answer_requests(SimRobotReport& report, double& next_trace_s) {
    std::vector<std::string> requests;
    {
      std::lock_guard lock(mutex_);
      requests.swap(requests_);
    }
    const std::string& topic = options_.topics.operator_topics.request;
    for (const std::string& text : requests) {
      std::string answer;
      int id = 0;
      try {
        const nlohmann::json request = nlohmann::json::parse(text);
        id = request.at("id").get<int>();
        const std::string kind = request.at("kind").get<std::string>();
        if (kind == "reset") {
          for (const env::ObjectPose& o : ros::objects_from_operator_json(request, topic)) env_.scene().set_free_body_pose(o.name, o.H_OW);
          env_.scene().forward();
          trace_.clear();
          trace_.push_back(task_->observe(env_.scene()));
          next_trace_s = env_.time_s() + options_.trace_period_s;
          recording_ = true;
          ++report.resets;
          answer = "ready";
        } else if (kind == "judge") {
          recording_ = false;
          trace_.push_back(task_->observe(env_.scene()));
          answer = judgement_line(task_->success(trace_));
          ++report.judgements;
        } else {
          std::cerr << "hudor-sim-robot: " << topic << ": question " << id << ": unknown kind '" << kind << "'\n";
          continue;
        }
      } catch (const std::exception& e) {
        std::cerr << "hudor-sim-robot: " << topic << ": cannot answer '" << printable(text, 120) << "': " << e.what() << "\n";
        continue;
      }
      ros::StringMessage reply;
      reply.data = ros::to_ros_string(std::to_string(id) + " " + answer);
      reply_pub_.publish(reply);
      std::cerr << "hudor-sim-robot: operator: question " << id << ": " << answer << std::endl;
    }
  }

  SimRobotOptions options_;
  std::unique_ptr<sim::SimTask> task_;
  sim::MujocoEnvironment<Robot> env_;
  ros::JointNameMap<Robot> arm_map_, hand_map_;
  ros::SteadySeconds clock_;
  Configuration<Robot> q_home_;
  int marker_body_ = -1, end_effector_ = -1;
  std::optional<HumanDemoRun> run_;
  sim::HeadsetModel headset_;
  sim::HeadsetErrors headset_errors_;
  std::vector<env::ObjectPose> start_objects_;

  // Shared with the ROS callbacks and the state thread.
  std::mutex mutex_;
  Configuration<Robot> q_target_, command_, q_shared_;
  std::array<double, 7> arm_velocity_{};
  double velocity_received_ = -1e9;
  std::vector<std::string> requests_;
  std::atomic<bool> quiet_arm_{false}, quiet_hand_{false}, quiet_camera_{false};

  // The physics thread's own.
  env::RgbImage frame_;
  env::TaskTrace trace_;
  bool recording_ = false;
  bool playing_ = false;
  double play_start_s_ = 0;
  ::ros::Time play_stamp_;
  int next_tip_ = 0, next_frame_ = 0;

  ::ros::Publisher arm_state_, hand_state_, image_pub_, info_pub_, tips_pub_, marker_pub_, reply_pub_;
};

}  // namespace hudor::sim
