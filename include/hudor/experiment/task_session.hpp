#pragma once
// A task's setup for the learning apps (hudor-train, hudor-eval, hudor-gap, hudor-replay), generic
// over the environment, as ros_control's one control loop runs against a real driver or a
// simulator: any env::Environment (the MuJoCo scene, the real JACO + Allegro over ROS) behind a
// SafetyLayer, and an env::TaskJudge that says how an episode's success and measure are obtained
// (the simulator's ground truth, or the operator on the robot). The session holds the
// demonstration and its task description, the replayed fingertip targets a_r (the demonstration
// aligned at the control rate, mapped into the robot base frame), the human reference the rewards
// compare against (the human video's frames at the control steps, tracked from the object's colour
// mask), and where the demonstration's object was seen (for the spatial-generalisation offset).
// run() plays one episode through the episode engine (pipeline::RolloutStepper, played by
// pipeline::play) and asks the judge; begin_episode() hands the same episode out to be stepped.
// The task's geometry (its start area and the support surface the IK keeps the hand off) comes
// from sim::SimTask, the same on the robot as in the simulator. sim_session.hpp builds a session
// in the MuJoCo scene.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "hudor/core/random.hpp"
#include "hudor/env/environment.hpp"
#include "hudor/env/safety.hpp"
#include "hudor/env/task_judge.hpp"
#include "hudor/experiment/error.hpp"
#include "hudor/experiment/replay_pipeline.hpp"
#include "hudor/experiment/start_sets.hpp"
#include "hudor/pipeline/object_observer.hpp"
#include "hudor/pipeline/residual_rollout.hpp"
#include "hudor/pipeline/rewarders.hpp"
#include "hudor/retarget/damped_least_squares_ik.hpp"
#include "hudor/sim/tasks.hpp"
#include "hudor/tracking/mask_guided_tracker.hpp"
#include "hudor/tracking/rigid_tracker.hpp"
#include "hudor/vision/demonstration_frames.hpp"

namespace hudor::experiment {

struct TaskSessionOptions {
  std::filesystem::path demo_dir;
  std::filesystem::path tasks_dir;   ///< holds <task>.json
  std::filesystem::path robot_urdf;  ///< robots/jaco_allegro.urdf (the simulator's robot; the run's identity)
  std::filesystem::path scene_dir;   ///< the simulator's compiled scene goes here (sim_session.hpp)
  std::string task;                  ///< empty: the demonstration's own
  int grid_size = tracking::k_default_grid_size;  ///< query grid of the object tracker
  std::uint64_t start_seed = 0;      ///< draws the demonstration's object start when simulation.json records none
  bool colour_table = true;          ///< the trackers' MaskGuidedOptions::colour_table (false: the reference masks)
  bool render_depth = false;         ///< the camera's depth too (the point-cloud policy; sim_session.hpp)
  /// A new object's task file (tasks/new_objects/<task>_<variant>.json, the paper's Fig. 5): the
  /// robot's scene, its tracking mask and success are that file's, while the human video is still
  /// tracked with the task's own mask (the human handled the task's object). Empty: the task's object.
  std::filesystem::path object_file;
};

/// What a session learns from: the demonstration, its task file and the task's geometry.
struct TaskDefinition {
  retarget::Demonstration demo;
  std::filesystem::path task_file;  ///< the task's own file (a run's identity), also with a new object
  sim::TaskDescription description;  ///< the robot's scene: the task's, or the new object's
  std::unique_ptr<sim::SimTask> task;
  /// The task's own description when description is a new object's (the object the human handled:
  /// its mask and surface height track and locate it in the human video); empty: description.
  std::optional<sim::TaskDescription> human_object;
};

/// Loads the demonstration of options.demo_dir and its task file (options.task, or the one the
/// demonstration names), and options.object_file's new object over it, throwing (the loaders'
/// errors) naming the file and the field.
[[nodiscard]] inline TaskDefinition load_task_definition(const TaskSessionOptions& options) {
  TaskDefinition d;
  d.demo = retarget::load_demonstration(options.demo_dir);
  d.task_file = options.tasks_dir / ((options.task.empty() ? d.demo.task : options.task) + ".json");
  d.description = sim::load_task_description(d.task_file);
  if (!options.object_file.empty()) {
    sim::TaskDescription object = sim::load_task_description(options.object_file);
    if (object.task != d.description.task)
      throw ExperimentError(options.object_file.string() + ": field 'task' = '" + object.task + "': a new object of another task than " +
                            d.task_file.string() + "'s '" + d.description.task + "'");
    if (object.variant.empty())
      throw ExperimentError(options.object_file.string() + ": no field 'variant': not a new object's task file (tasks/new_objects/)");
    d.human_object = std::move(d.description);
    d.description = std::move(object);
  }
  d.task = sim::make_task(d.description);
  return d;
}

/// One episode: the rollout, the judge's outcome of it and what the judge recorded.
template <RobotModel Robot>
struct Episode {
  pipeline::RolloutRecord<Robot> rollout;
  env::SuccessResult result;
  env::TaskTrace trace;  ///< the judge's states (the simulator's ground truth; empty when it sees none)
  Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();  ///< robot base frame
};

template <env::Environment Env, class Judge>
  requires env::TaskJudge<Judge, Env>
class TaskSession {
 public:
  using Robot = typename Env::Robot;
  using Environment = Env;
  /// The object tracker of the human video and every rollout: the rigid tracker, guided by the
  /// object's colour mask where the hand covers it.
  using Tracker = tracking::MaskGuidedTracker<tracking::RigidObjectTracker>;

  /// The session of definition's task in env, judged by judge; q_home: where every episode's reset
  /// starts the robot (the camera sees the object unoccluded from there).
  TaskSession(const TaskSessionOptions& options, TaskDefinition definition, std::unique_ptr<Env> env, Judge judge,
              const Configuration<Robot>& q_home)
      : options_(options),
        demo_(std::move(definition.demo)),
        task_file_(std::move(definition.task_file)),
        description_(std::move(definition.description)),
        task_(std::move(definition.task)),
        env_(std::move(env)),
        judge_(std::move(judge)),
        q_home_(q_home) {
    if (!env_) throw ExperimentError("TaskSession: no environment");
    const std::filesystem::path& object_file = options.object_file.empty() ? task_file_ : options.object_file;
    observer_options_.grid_size = options.grid_size;
    observer_options_.points = reward_settings().points;  // the observation's motion scores the rewards' points
    human_observer_options_ = observer_options_;
    set_masks(observer_options_, description_, object_file);
    human_surface_height_m_ = definition.human_object ? definition.human_object->object_surface_height_m : description_.object_surface_height_m;
    set_masks(human_observer_options_, definition.human_object ? *definition.human_object : description_, task_file_);
    safety_ = std::make_unique<env::SafetyLayer<Env>>(*env_, safety_limits(*env_));
    // a_r: the demonstration aligned at the control rate, in the robot base frame (the rollout
    // solves the IK of each step itself).
    retarget::DemonstrationTargets<Robot> targets = experiment::replay_targets<Robot>(demo_, demo_.calibration, description_.control_rate_hz);
    aligned_ = std::move(targets.aligned);
    targets_ = std::move(targets.trajectory.targets);
    if (aligned_.size() > description_.max_episode_steps)
      throw ExperimentError(options.demo_dir.string() + ": the demonstration has " + std::to_string(aligned_.size()) +
                     " control steps, more than the task's episode.max_steps = " + std::to_string(description_.max_episode_steps));
    const auto objects = load_initial_objects(options.demo_dir);
    if (objects) demo_objects_ = *objects;
    else {
      SplitMix64 rng(options.start_seed);
      demo_objects_ = task_->sample_initial_objects(rng);
    }
    build_human_reference();
  }
  TaskSession(TaskSession&&) = default;  // the environment, the safety layer and the task stay where they are (heap)
  TaskSession(const TaskSession&) = delete;
  TaskSession& operator=(const TaskSession&) = delete;
  TaskSession& operator=(TaskSession&&) = delete;

  [[nodiscard]] const TaskSessionOptions& options() const { return options_; }
  /// The task description file the session read (tasks/<task>.json).
  [[nodiscard]] const std::filesystem::path& task_file() const { return task_file_; }
  [[nodiscard]] const sim::TaskDescription& description() const { return description_; }
  [[nodiscard]] const sim::SimTask& task() const { return *task_; }
  [[nodiscard]] const retarget::Demonstration& demonstration() const { return demo_; }
  [[nodiscard]] const pipeline::HumanReference& human_reference() const { return human_; }
  [[nodiscard]] const std::vector<env::ObjectPose>& demo_objects() const { return demo_objects_; }
  [[nodiscard]] const std::vector<TipPositions<Robot>>& replay_targets() const { return targets_; }
  /// The task's exploration mask (written over the human's fingers, exploration.offset_mask) on
  /// the robot's fingertips: each tip explores the axes of the human fingertip it follows
  /// (HandTraits<Robot>::human_fingers). 1: explored.
  [[nodiscard]] Eigen::Matrix<double, 3 * Robot::num_tips, 1> exploration_mask() const {
    return retarget::robot_tips_from_human<Robot>(description_.exploration_mask).reshaped();
  }
  [[nodiscard]] int steps() const { return static_cast<int>(targets_.size()); }
  /// The human's object centroid trajectory (px), one per control step (for plots).
  [[nodiscard]] const std::vector<Eigen::Vector2d>& human_centroids_px() const { return human_centroids_px_; }
  /// Where the demonstration's object was seen in the video's first frame (world, m, on its surface plane).
  [[nodiscard]] const Eigen::Vector3d& demo_object_location() const { return demo_location_; }
  [[nodiscard]] const Env& environment() const { return *env_; }
  [[nodiscard]] env::SafetyLayer<Env>& safety() { return *safety_; }
  [[nodiscard]] const Judge& judge() const { return judge_; }
  [[nodiscard]] const Configuration<Robot>& home_configuration() const { return q_home_; }
  /// The rollouts' IK for objects at `objects`: fingertip targets with the hand's links kept off
  /// the task's support surface (replay_ik).
  [[nodiscard]] retarget::TableClearanceIk<Robot> ik(const std::vector<env::ObjectPose>& objects) const {
    return replay_ik<Robot>(env_->robot_base_pose(), *task_, objects);
  }
  [[nodiscard]] const pipeline::ObjectObserverOptions& observer_options() const { return observer_options_; }
  /// The object observer of one video: a rollout's, or with human the human video's (the task's own
  /// object when TaskSessionOptions::object_file sets a new one in the robot's scene), with the
  /// support's tracker when the task has one.
  [[nodiscard]] pipeline::ObjectObserver<Tracker> make_observer(int max_frames, bool human = false) const {
    const pipeline::ObjectObserverOptions& observed = human ? human_observer_options_ : observer_options_;
    std::optional<Tracker> support;
    if (observed.support_mask_hsv) support.emplace(tracker_of(*observed.support_mask_hsv));
    return pipeline::ObjectObserver<Tracker>(tracker_of(observed.mask_hsv), observed, max_frames, std::move(support));
  }

  /// The reward settings of the task description.
  [[nodiscard]] pipeline::RewardSettings reward_settings() const {
    pipeline::RewardSettings s;
    s.object.rotation = description_.reward_rotation;
    s.object.last_frames = description_.reward_last_frames;
    s.object.alignment = description_.reward_alignment == "resample" ? reward::Alignment::resample : reward::Alignment::truncate;
    s.axis_importance = description_.reward_axis_importance;
    return s;
  }

  /// Object poses for a start drawn uniformly over the task's area scaled by area_scale about its
  /// centre, from the start's seed (the same start on every platform; experiment/start_sets.hpp).
  [[nodiscard]] std::vector<env::ObjectPose> sample_objects(const Start& start, double area_scale = 1.0) const {
    SplitMix64 rng(start.seed);
    return task_->sample_initial_objects(rng, area_scale);
  }

  /// The offset (robot base frame, m) that moves the demonstration's object location onto where the
  /// object is seen with the scene reset to objects (the robot at home): the spatial generalisation.
  [[nodiscard]] Eigen::Vector3d detected_offset(const std::vector<env::ObjectPose>& objects, const std::string& what) {
    safety_->reset({q_home_, objects});
    cv::Mat bgr;
    pipeline::to_bgr(safety_->camera_frame().image, bgr);
    const Eigen::Vector3d seen = locate(bgr, what);
    Eigen::Vector3d shift_world = seen - demo_location_;
    shift_world.z() = 0.0;  // objects rest on the table: the shift is horizontal
    return env_->robot_base_pose().linear().transpose() * shift_world;
  }

  /// The image position (px) of the task object's centre raised to its visible surface (as high
  /// above the centre as the surface is at rest), for each frame of the episode: the judge's ground
  /// truth for what the tracker follows (empty when the judge recorded no state).
  [[nodiscard]] std::vector<Eigen::Vector2d> true_object_px(const Episode<Robot>& episode) const {
    if (episode.trace.empty()) return {};
    const env::CameraInfo camera = env_->camera();
    const Eigen::Isometry3d H_WC = camera.H_CW.inverse();
    const double raise_m = description_.object_surface_height_m - episode.trace.front().object_pose.translation().z();
    std::vector<Eigen::Vector2d> out;
    for (std::size_t k = 0; k < episode.rollout.frames.size(); ++k) {
      const std::size_t state = k;  // the trace's first state is frame 0's
      Eigen::Vector3d p = episode.trace.at(state).object_pose.translation();
      p.z() += raise_m;
      const Eigen::Vector3d c = H_WC * p;
      const env::CameraIntrinsics& i = camera.intrinsics;
      out.push_back(i.project(c));
    }
    return out;
  }

  /// One episode of the session played step by step: the episode engine (pipeline::RolloutStepper)
  /// with the session's plan, IK, tracker and judge. run() plays it with a residual policy; a caller
  /// that picks every residual itself (hudor's Python environment) steps it. The session must
  /// outlive it, and plays one episode at a time.
  class SteppedEpisode {
   public:
    using Stepper = pipeline::RolloutStepper<Env, retarget::TableClearanceIk<Robot>, Tracker>;

    /// Resets the scene to objects and brings the hand to the first replayed targets (with the
    /// detected object's offset when spatial_offset); correction_m and target_policy as run()'s.
    SteppedEpisode(TaskSession& session, const std::vector<env::ObjectPose>& objects, bool spatial_offset, const std::string& what,
                   const TipPositions<Robot>& correction_m, pipeline::TargetPolicy<Robot>* target_policy = nullptr)
        : session_(session), what_(what) {
      if (spatial_offset) offset_m_ = session.detected_offset(objects, what);
      plan_.q_home = session.q_home_;
      plan_.objects = objects;
      plan_.targets = session.targets_;
      plan_.offset_m = offset_m_;
      plan_.correction_m = correction_m;
      plan_.target_policy = target_policy;
      ik_.emplace(session.ik(objects));
      observer_.emplace(session.make_observer(session.steps()));
      stepper_.emplace(*session.safety_, plan_, *ik_, *observer_, [this](const Env& env) { session_.judge_.observe(env, trace_); }, what_);
    }
    SteppedEpisode(const SteppedEpisode&) = delete;
    SteppedEpisode& operator=(const SteppedEpisode&) = delete;

    [[nodiscard]] Stepper& stepper() { return *stepper_; }
    [[nodiscard]] const Stepper& stepper() const { return *stepper_; }
    /// The offset applied to every replayed target (robot base frame, m).
    [[nodiscard]] const Eigen::Vector3d& offset_m() const { return offset_m_; }
    /// The judge's states so far.
    [[nodiscard]] const env::TaskTrace& trace() const { return trace_; }

    /// Once every step is taken: the episode, judged. Throws pipeline::PipelineError before.
    [[nodiscard]] Episode<Robot> finish() {
      Episode<Robot> out;
      out.rollout = stepper_->finish();
      out.offset_m = offset_m_;
      out.trace = std::move(trace_);
      out.result = session_.judge_.judge(out.trace, env::JudgeRequest{what_, observer_->motion().template cast<double>(),
                                                                       session_.tracked_displacement_m(out.rollout)});
      return out;
    }

   private:
    TaskSession& session_;
    std::string what_;
    Eigen::Vector3d offset_m_ = Eigen::Vector3d::Zero();
    pipeline::RolloutPlan<Robot> plan_;
    env::TaskTrace trace_;
    std::optional<retarget::TableClearanceIk<Robot>> ik_;
    std::optional<pipeline::ObjectObserver<Tracker>> observer_;
    std::optional<Stepper> stepper_;  // last: it refers to the members above
  };

  /// Starts one episode from objects, to be stepped (SteppedEpisode; with a target_policy, step()
  /// plays its targets).
  [[nodiscard]] std::unique_ptr<SteppedEpisode> begin_episode(const std::vector<env::ObjectPose>& objects, bool spatial_offset,
                                                              const std::string& what,
                                                              const TipPositions<Robot>& correction_m = TipPositions<Robot>::Zero(),
                                                              pipeline::TargetPolicy<Robot>* target_policy = nullptr) {
    return std::make_unique<SteppedEpisode>(*this, objects, spatial_offset, what, correction_m, target_policy);
  }

  /// Plays one episode from objects (policy null for the open-loop replay); correction_m: a constant
  /// correction of the fingertip targets from step 1 on (pipeline::RolloutPlan::correction_m);
  /// target_policy: a policy that commands the targets itself (behaviour cloning; policy null).
  [[nodiscard]] Episode<Robot> run(const std::vector<env::ObjectPose>& objects, pipeline::ResidualPolicyFor<Robot>* policy,
                                   pipeline::ResidualMode mode, bool spatial_offset, const std::string& what,
                                   const TipPositions<Robot>& correction_m = TipPositions<Robot>::Zero(),
                                   pipeline::TargetPolicy<Robot>* target_policy = nullptr) {
    pipeline::check_policies(policy, mode, target_policy, what);  // before the scene is reset
    const auto episode = begin_episode(objects, spatial_offset, what, correction_m, target_policy);
    pipeline::play(episode->stepper(), policy, mode, what);
    return episode->finish();
  }

  /// The tracker's estimate of how far the object moved in an episode: its points' centroid in the
  /// first and the last frame, back-projected onto the object's surface plane (world frame, m).
  /// With a support (object.support_mask_hsv) the tracks, and so this, are relative to the support's
  /// image translation: how far the object moved on it.
  [[nodiscard]] Eigen::Vector3d tracked_displacement_m(const pipeline::RolloutRecord<Robot>& rollout) const {
    const tracking::PointTracksf& tracks = rollout.tracks;
    if (tracks.num_frames() < 2 || tracks.num_points() == 0) return Eigen::Vector3d::Zero();
    const env::CameraInfo camera = env_->camera();
    const double z = description_.object_surface_height_m;
    const auto at = [&](int t) {
      return pipeline::back_project_to_plane(camera, tracks.frame(t).rowwise().mean().template cast<double>(), z);
    };
    return at(tracks.num_frames() - 1) - at(0);
  }

  /// The safety limits every command passes (replay, training and evaluation alike): the model's
  /// joint and velocity limits, a fingertip workspace box (robot base frame) whose floor keeps every
  /// fingertip target at most 2 cm into the table below the robot base (its sides and top only bound
  /// the scene, a 2.4 x 2.4 x 1.6 m box of the world: the home pose points up), and the watchdog: an
  /// observation older than one control period is stale. The box is axis-aligned in the robot base
  /// frame, so the base must stand level on the table (a calibrated H_RW within k_max_base_tilt_deg);
  /// any yaw is fine.
  [[nodiscard]] static env::SafetyLimits<Robot> safety_limits(const Env& env) {
    env::SafetyLimits<Robot> limits = env::SafetyLimits<Robot>::from_model(env.control_period_s());
    const Eigen::Isometry3d H_RW = env.robot_base_pose();
    const Eigen::Isometry3d H_WR = H_RW.inverse();
    const double tilt_deg = std::acos(std::clamp(H_RW.linear()(2, 2), -1.0, 1.0)) * 180.0 / std::numbers::pi;
    if (!(tilt_deg <= k_max_base_tilt_deg))
      throw ExperimentError("TaskSession: the robot base is tilted " + std::to_string(tilt_deg) + " deg against the table (H_RW), more than " +
                            std::to_string(k_max_base_tilt_deg) + ": the workspace box's floor assumes a base level with the table");
    limits.workspace_min_m.setConstant(std::numeric_limits<double>::infinity());
    limits.workspace_max_m.setConstant(-std::numeric_limits<double>::infinity());
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d world(corner & 1 ? 1.2 : -1.2, corner & 2 ? 1.2 : -1.2, corner & 4 ? 1.6 : -0.02);
      limits.workspace_min_m = limits.workspace_min_m.cwiseMin(H_WR * world);
      limits.workspace_max_m = limits.workspace_max_m.cwiseMax(H_WR * world);
    }
    // The floor: 2 cm below the table top under the base's own origin.
    limits.workspace_min_m.z() = (H_WR * Eigen::Vector3d(H_RW.translation().x(), H_RW.translation().y(), -0.02)).z();
    limits.max_observation_age_s = env.control_period_s();
    return limits;
  }
  /// How far the robot base may lean against the table for the workspace box (deg).
  static constexpr double k_max_base_tilt_deg = 5.0;

 private:
  [[nodiscard]] Eigen::Vector3d locate(const cv::Mat& bgr, const std::string& what, bool human = false) const {
    const cv::Mat mask = pipeline::object_mask(bgr, human ? human_observer_options_ : observer_options_, what);
    return pipeline::back_project_to_plane(env_->camera(), pipeline::mask_centroid_px(mask),
                                           human ? human_surface_height_m_ : description_.object_surface_height_m);
  }

  /// The tracker of a body of colour hsv.
  [[nodiscard]] Tracker tracker_of(const tracking::HsvRange& hsv) const {
    tracking::MaskGuidedOptions options;
    options.mask_hsv = hsv;
    options.restart_grid = observer_options_.grid_size;
    options.colour_table = options_.colour_table;
    return Tracker(options);
  }

  /// The object's and the support's colour masks of a task description read from file.
  static void set_masks(pipeline::ObjectObserverOptions& options, const sim::TaskDescription& description, const std::filesystem::path& file) {
    try {
      options.mask_hsv = tracking::parse_hsv_range(description.mask_hsv);
    } catch (const hudor::Error& e) {
      throw ExperimentError(file.string() + ": field 'object.mask_hsv': " + e.what());
    }
    options.support_mask_hsv.reset();
    if (!description.support_mask_hsv) return;
    try {
      options.support_mask_hsv = tracking::parse_hsv_range(*description.support_mask_hsv);
    } catch (const hudor::Error& e) {
      throw ExperimentError(file.string() + ": field 'object.support_mask_hsv': " + e.what());
    }
  }

  void build_human_reference() {
    // Every video frame from the first (the hand still away) is tracked; the control steps' frames
    // are kept, the first of them as frame 0.
    vision::DemonstrationFrameReader reader(options_.demo_dir, demo_);
    const std::string what = options_.demo_dir.string() + " (human video)";
    const std::vector<int>& wanted = aligned_.frame_index;
    pipeline::ObjectObserver<Tracker> observer = make_observer(static_cast<int>(wanted.size()), true);
    std::vector<cv::Mat> frames;
    std::size_t next = 0;
    for (int k = 0; next < wanted.size(); ++k) {
      const cv::Mat frame = reader.next();
      if (frame.empty()) throw ExperimentError(options_.demo_dir.string() + ": the video ends before frame " + std::to_string(wanted[next]));
      if (k == 0) {
        demo_location_ = locate(frame, what, true);
        observer.begin(frame, what);
      }
      const bool keep = k == wanted[next];
      if (k > 0) observer.add(frame, keep && next > 0);
      if (keep && next == 0) observer.rebase();
      if (keep) {
        frames.push_back(frame);
        human_centroids_px_.push_back(observer.centroid().cast<double>().cwiseProduct(Eigen::Vector2d(frame.cols, frame.rows)));
        ++next;
      }
    }
    human_.tracks = observer.tracks();
    human_.width_px = frames.front().cols;
    human_.height_px = frames.front().rows;
    human_.features = pipeline::frame_features(frames);
    human_.motion = pipeline::scored_motion(human_.tracks, human_.width_px, human_.height_px, reward_settings(), what);
  }

  TaskSessionOptions options_;
  retarget::Demonstration demo_;
  std::filesystem::path task_file_;
  sim::TaskDescription description_;
  std::unique_ptr<sim::SimTask> task_;
  std::unique_ptr<Env> env_;
  Judge judge_;
  Configuration<Robot> q_home_;
  pipeline::ObjectObserverOptions observer_options_;
  pipeline::ObjectObserverOptions human_observer_options_;  ///< the human video's (its object's mask)
  double human_surface_height_m_ = 0.0;                      ///< the human's object's visible top above the table
  std::unique_ptr<env::SafetyLayer<Env>> safety_;
  retarget::AlignedDemonstration aligned_;
  std::vector<TipPositions<Robot>> targets_;
  std::vector<env::ObjectPose> demo_objects_;
  pipeline::HumanReference human_;
  std::vector<Eigen::Vector2d> human_centroids_px_;
  Eigen::Vector3d demo_location_ = Eigen::Vector3d::Zero();
};

}  // namespace hudor::experiment
