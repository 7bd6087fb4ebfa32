#pragma once
// Simulated human demonstrations: the scripted hand (human_hand.hpp) performs a task in its
// MuJoCo scene while the robot stays parked; the headset records the fingertips in its own frame
// (~60 Hz) with the errors of HeadsetModel (a depth bias drawn per demonstration, per-finger bias,
// an error correlated in time that grows while a fingertip is occluded from the headset or in
// contact, white noise), the camera films at its own rate, and the result is saved in the
// project's demonstration format (docs/demonstration_format.md) with its calibration, whose world
// frame is the table marker's. simulation.json beside it keeps the ground truth (the seed, the true
// H_OW, the drawn errors, the time-correlated error and each fingertip's occlusion and contact per
// headset sample, the object's trajectory and the success measure) for tests and diagnosis.
// Every draw comes from one SplitMix64 of the seed (core/random.hpp), in this order: the object's
// start, the constant headset errors, the time-correlated error's start, then per headset sample
// its step and the white noise: every platform draws the same demonstration.

#include <cstdint>
#include <filesystem>
#include <array>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "hudor/core/random.hpp"
#include "hudor/core/files.hpp"
#include "hudor/sim/error.hpp"
#include "hudor/retarget/demonstration.hpp"
#include "hudor/sim/human_hand.hpp"
#include "hudor/sim/mujoco_env.hpp"
#include "hudor/sim/tasks.hpp"

namespace hudor::sim {

struct HumanDemoOptions {
  sim::HumanHandSpec hand;
  sim::HeadsetModel headset;
  std::uint64_t seed = 0;  // draws the object's start and the headset errors
  bool render = true;      // false: no video (the trace and the success measure only), much faster
  sim::SceneOptions scene;  // the scene's settings but for the robot and the folder (e.g. the integrator)
};

/// One simulated demonstration, in memory.
struct HumanDemoRun {
  sim::SuccessResult result;
  retarget::Demonstration demonstration;  // frames: images under frames/
  std::vector<env::RgbImage> frames;
  sim::TaskTrace trace;  // one state per frame
  Eigen::Matrix<double, 12, Eigen::Dynamic> fingertips_world_true;  // the true fingertips at each headset sample
  sim::HeadsetErrors headset_errors;
  /// Per headset sample: the time-correlated error (headset frame, m; 3 rows per finger), and per
  /// finger whether the headset's view of it was blocked and whether it touched anything.
  Eigen::Matrix<double, 12, Eigen::Dynamic> drift_headset_m;
  std::vector<std::array<bool, sim::k_human_fingers>> occluded, in_contact;
  std::uint64_t seed = 0;
  Eigen::Isometry3d H_OW_true = Eigen::Isometry3d::Identity();  // headset -> table marker frame
  Eigen::Isometry3d H_MW = Eigen::Isometry3d::Identity();       // table marker -> simulator world
  std::vector<env::ObjectPose> initial_objects;                 // simulator world
};

/// The environment options of a task's scene: the given base options with the task's content.
template <RobotModel Robot>
[[nodiscard]] sim::MujocoEnvironment<Robot> make_task_environment(const sim::SimTask& task, const sim::MujocoEnvOptions& options,
                                                                  const sim::HumanHandSpec& hand = {}) {
  return sim::MujocoEnvironment<Robot>(options, task.demonstration_scene_content(hand));
}

/// Runs the task's scripted human demonstration in env (built with the task's scene content).
template <RobotModel Robot>
[[nodiscard]] HumanDemoRun run_human_demonstration(sim::MujocoEnvironment<Robot>& env, const sim::SimTask& task, const HumanDemoOptions& options) {
  SplitMix64 rng(options.seed);
  HumanDemoRun run;
  run.seed = options.seed;
  run.initial_objects = task.sample_initial_objects(rng);
  run.headset_errors = sim::HeadsetErrors::draw(options.headset, rng);
  sim::FingertipDrift drift(options.headset, rng);
  run.H_MW = env.scene().marker_pose();
  const Eigen::Isometry3d H_WM = run.H_MW.inverse();
  run.H_OW_true = H_WM * options.headset.H_OW;

  env.reset({sim::MujocoEnvironment<Robot>::default_home_configuration(), run.initial_objects});  // the robot parked
  sim::MujocoScene& scene = env.scene();
  const sim::FingertipKeyframes script = task.human_script(scene);
  sim::set_human_fingertips(scene.model(), scene.data(), script.at(0.0));
  env.refresh_frame();

  const Eigen::Isometry3d H_WO = options.headset.H_OW.inverse();  // world -> headset (true)
  const Eigen::Vector3d eye = options.headset.H_OW.translation();
  std::vector<double> sample_times;
  std::vector<Eigen::Matrix<double, 12, 1>> samples;
  std::vector<Eigen::Matrix<double, 12, 1>> samples_true;
  std::vector<sim::FingertipDrift::Errors> drifts;
  double next_sample_s = 0.0;
  double next_frame_s = 0.0;
  auto record = [&] {
    if (scene.time_s() >= next_sample_s - 1e-9) {
      Eigen::Matrix<double, 12, 1> sample;
      Eigen::Matrix<double, 12, 1> sample_true;
      const auto occluded = sim::human_fingertips_occluded(scene.model(), scene.data(), eye, options.hand);
      const auto in_contact = sim::human_fingertips_in_contact(scene.model(), scene.data());
      // The first sample has the drift's start; each later one its step through this sample's state.
      const sim::FingertipDrift::Errors& e = samples.empty() ? drift.value() : drift.step(occluded, in_contact, rng);
      for (int f = 0; f < sim::k_human_fingers; ++f) {
        const Eigen::Vector3d p_w = scene.body_pose(sim::human_fingertip_body(f)).translation();
        sample_true.segment<3>(3 * f) = p_w;
        Eigen::Vector3d noise;
        for (int a = 0; a < 3; ++a) noise[a] = standard_normal(rng);
        sample.segment<3>(3 * f) =
            H_WO * p_w + run.headset_errors.fingertip_offset_headset_m(f) + e.col(f) + options.headset.noise_sigma_m * noise;
      }
      sample_times.push_back(scene.time_s());
      samples.push_back(sample);
      samples_true.push_back(sample_true);
      drifts.push_back(e);
      run.occluded.push_back(occluded);
      run.in_contact.push_back(in_contact);
      next_sample_s += 1.0 / options.headset.rate_hz;
    }
    // The camera's frame instants (the environment keeps the state of the same instants).
    if (scene.time_s() >= next_frame_s - 1e-9) {
      run.demonstration.frames.time_s.push_back(scene.time_s());
      run.trace.push_back(task.observe(scene));
      if (options.render) run.frames.push_back(env.camera_frame().image);
      next_frame_s += env.options().frame_period_s;
    }
  };
  record();
  while (scene.time_s() < script.duration_s() - 1e-9) {
    sim::set_human_fingertips(scene.model(), scene.data(), script.at(scene.time_s() + scene.model()->opt.timestep));
    env.physics_step();
    record();
  }
  run.result = task.success(run.trace);

  retarget::Demonstration& demo = run.demonstration;
  demo.task = task.description().task;
  demo.fingertips.time_s = sample_times;
  demo.fingertips.position_m.resize(12, static_cast<Eigen::Index>(samples.size()));
  run.fingertips_world_true.resize(12, static_cast<Eigen::Index>(samples.size()));
  run.drift_headset_m.resize(12, static_cast<Eigen::Index>(samples.size()));
  for (std::size_t k = 0; k < samples.size(); ++k) {
    demo.fingertips.position_m.col(static_cast<Eigen::Index>(k)) = samples[k];
    run.fingertips_world_true.col(static_cast<Eigen::Index>(k)) = samples_true[k];
    run.drift_headset_m.col(static_cast<Eigen::Index>(k)) = drifts[k].reshaped();
  }
  // The demonstration runs between the first and the last keyframe that moves the hand.
  demo.pinch.start_s = std::max(sample_times.front(), script.time_s[1]);
  demo.pinch.end_s = std::min(sample_times.back(), script.time_s[script.time_s.size() - 2]);
  demo.frames.source = retarget::FrameSource::images;
  demo.frames.path = "frames";
  demo.frames.image_extension = ".png";
  const env::CameraInfo camera = env.camera();
  demo.intrinsics = camera.intrinsics;
  demo.calibration.H_OW = H_WM * run.headset_errors.H_OW_estimated;  // what the user's calibration would give
  demo.calibration.H_RW = H_WM * env.robot_base_pose();
  demo.calibration.H_CW = H_WM * camera.H_CW;
  return run;
}

namespace internal {

inline nlohmann::json pose_json(const Eigen::Isometry3d& h) {
  const Eigen::Quaterniond q(h.linear());
  return {{"translation_m", {h.translation().x(), h.translation().y(), h.translation().z()}},
          {"rotation_wxyz", {q.w(), q.x(), q.y(), q.z()}}};
}

}  // namespace internal

/// Writes the demonstration folder (the project's format), frames/NNNNNN.png and simulation.json.
inline void write_human_demonstration(const std::filesystem::path& dir, const HumanDemoRun& run) {
  retarget::write_demonstration(dir, run.demonstration);
  const std::filesystem::path frames = dir / run.demonstration.frames.path;
  std::filesystem::create_directories(frames);
  for (std::size_t k = 0; k < run.frames.size(); ++k) {
    const env::RgbImage& image = run.frames[k];
    cv::Mat bgr;
    cv::cvtColor(cv::Mat(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.data.data())), bgr, cv::COLOR_RGB2BGR);
    const std::filesystem::path file = frames / retarget::image_frame_name(static_cast<int>(k), ".png");
    std::vector<std::uint8_t> png;
    if (!cv::imencode(".png", bgr, png)) throw SimError(file.string() + ": cannot encode the frame as PNG");
    // In the staged folder: a full disk or a file-size limit is reported with its reason.
    write_file<SimError>(file, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
  }
  nlohmann::json truth;
  truth["format"] = "hudor-simulated-demonstration";
  truth["task"] = run.demonstration.task;
  truth["seed"] = run.seed;
  truth["success"] = run.result.success;
  truth["measure"] = run.result.measure;
  truth["frames"] = "simulator world: table top z = 0; H_MW maps the table marker frame to it";
  truth["H_MW"] = internal::pose_json(run.H_MW);
  truth["H_OW_true"] = internal::pose_json(run.H_OW_true);
  nlohmann::json bias = nlohmann::json::array();
  for (int f = 0; f < sim::k_human_fingers; ++f)
    bias.push_back({run.headset_errors.bias_m(0, f), run.headset_errors.bias_m(1, f), run.headset_errors.bias_m(2, f)});
  truth["fingertip_bias_headset_m"] = bias;
  const Eigen::Vector3d depth = run.headset_errors.depth_bias_headset_m();
  truth["fingertip_depth_bias_headset_m"] = {depth.x(), depth.y(), depth.z()};  // added to every finger, with its own bias
  // Per headset sample: the time-correlated error of each finger (headset frame, m: index x, y, z,
  // middle .., thumb ..), and per finger whether it was occluded from the headset and in contact.
  nlohmann::json drift = nlohmann::json::array(), occluded = nlohmann::json::array(), contact = nlohmann::json::array();
  for (Eigen::Index k = 0; k < run.drift_headset_m.cols(); ++k) {
    nlohmann::json row = nlohmann::json::array(), o = nlohmann::json::array(), c = nlohmann::json::array();
    for (Eigen::Index i = 0; i < 12; ++i) row.push_back(run.drift_headset_m(i, k));
    for (int f = 0; f < sim::k_human_fingers; ++f) {
      o.push_back(run.occluded[static_cast<std::size_t>(k)][static_cast<std::size_t>(f)] ? 1 : 0);
      c.push_back(run.in_contact[static_cast<std::size_t>(k)][static_cast<std::size_t>(f)] ? 1 : 0);
    }
    drift.push_back(row);
    occluded.push_back(o);
    contact.push_back(c);
  }
  truth["fingertip_drift_headset_m"] = drift;
  truth["fingertip_occluded"] = occluded;
  truth["fingertip_in_contact"] = contact;
  nlohmann::json objects = nlohmann::json::array();
  for (const env::ObjectPose& o : run.initial_objects) objects.push_back({{"body", o.name}, {"pose_world", internal::pose_json(o.H_OW)}});
  truth["initial_objects"] = objects;
  nlohmann::json trace = nlohmann::json::array();
  for (const sim::TaskState& s : run.trace) {
    nlohmann::json state = internal::pose_json(s.object_pose);
    state["t"] = s.time_s;
    state["joint_rad"] = s.joint_rad;
    trace.push_back(state);
  }
  truth["object_trace_world"] = trace;
  write_file<SimError>(dir / "simulation.json", truth.dump(1) + "\n");
}

/// Everything hudor-make-demo does: builds the task's scene from the robot URDF (generated files
/// under out_dir/scene), runs the scripted demonstration and writes it to out_dir.
template <RobotModel Robot>
HumanDemoRun make_human_demonstration(const sim::TaskDescription& description, const std::filesystem::path& robot_urdf,
                                      const std::filesystem::path& out_dir, const HumanDemoOptions& demo_options) {
  const std::unique_ptr<sim::SimTask> task = sim::make_task(description);
  sim::MujocoEnvOptions options;
  options.scene = demo_options.scene;
  options.scene.robot_urdf = robot_urdf;
  options.scene.work_dir = out_dir / "scene";
  sim::MujocoEnvironment<Robot> env(options, task->demonstration_scene_content(demo_options.hand));
  HumanDemoRun run = run_human_demonstration(env, *task, demo_options);
  write_human_demonstration(out_dir, run);
  return run;
}

/// As above with the default hand and headset, the errors drawn from seed.
template <RobotModel Robot>
HumanDemoRun make_human_demonstration(const sim::TaskDescription& description, const std::filesystem::path& robot_urdf,
                                      const std::filesystem::path& out_dir, std::uint64_t seed) {
  HumanDemoOptions demo_options;
  demo_options.seed = seed;
  return make_human_demonstration<Robot>(description, robot_urdf, out_dir, demo_options);
}

/// A simulated demonstration's simulation.json (write_human_demonstration writes it: the scene's truth), or
/// nullopt for a recorded demonstration (no such file). Throws SimError naming the file for
/// one that is not a JSON object. The one reader of the file: its fields are read from what it returns.
[[nodiscard]] inline std::optional<nlohmann::json> simulation_truth(const std::filesystem::path& demo_dir) {
  const std::filesystem::path file = demo_dir / "simulation.json";
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) return std::nullopt;
  nlohmann::json j = nlohmann::json::parse(read_file<SimError>(file), nullptr, false);
  if (!j.is_object()) throw SimError(file.string() + ": not a JSON object");
  return j;
}

}  // namespace hudor::sim
