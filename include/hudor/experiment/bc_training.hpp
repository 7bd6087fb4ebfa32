#pragma once
// The offline behaviour-cloning baselines of the paper's Table I (hudor-bc-train, hudor-eval's
// bc_1, bc_30 and pointcloud_bc): VQ-BeT (bc/vqbet.hpp) on the paper's BC inputs, or the same
// policy with a PointNet over the scene's point cloud, trained on simulated human demonstrations
// (hudor-make-demo folders) and played closed loop through the same IK and safety layer as every
// method (pipeline::TargetPolicy).
//
// The data: each demonstration is replayed open loop in its task's scene from its own object start
// (the retargeted fingertip targets, as hudor-replay plays them); at every control step the
// observation (the measured fingertips, the tracked object's centroid and motion) and the target
// that followed it are recorded, with the step's point cloud for the point-cloud policy. The
// frame: a reference demonstration (hudor-bc-train --reference, by default the first of --demos;
// hudor-eval's --demo must be it); every
// episode's fingertips, targets and cloud are shifted by minus the horizontal offset of where its
// object was seen (at home) from where the reference's was seen in its video, which is what
// hudor-eval's detected-object offset is for a start: the policy learns and acts relative to the
// object's detected place, as the replay is shifted for every other method.
//
// The run folder (like hudor-train's): run.json (the settings and the identity hashes: task file,
// robot, the reference and every demonstration), train_log.csv (one row an epoch: a fixed
// number of training steps, the first vqvae_steps of them the autoencoder's), checkpoint.bin
// (bc::VqBet's, the policy's checkpoint format, replaced atomically after every epoch once its log
// row is on disk: a run killed at any instant resumes with --resume to the same log and
// checkpoint), loss.png. SIGINT/SIGTERM stop it after the running epoch.

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hudor/bc/dataset.hpp"
#include "hudor/bc/point_cloud.hpp"
#include "hudor/bc/vqbet.hpp"
#include "hudor/core/cleanup.hpp"
#include "hudor/core/files.hpp"
#include "hudor/experiment/error.hpp"
#include "hudor/experiment/run_config.hpp"
#include "hudor/experiment/run_log.hpp"
#include "hudor/experiment/sim_session.hpp"
#include "hudor/experiment/task_session.hpp"
#include "hudor/experiment/training.hpp"
#include "hudor/pipeline/plot.hpp"
#include "hudor/pipeline/trainer.hpp"

namespace hudor::experiment {

/// Which policy a BC run learns.
enum class BcModel { vqbet, pointcloud };

[[nodiscard]] inline std::string bc_model_name(BcModel m) { return m == BcModel::vqbet ? "vqbet" : "pointcloud"; }
[[nodiscard]] inline std::optional<BcModel> parse_bc_model(const std::string& word) {
  if (word == "vqbet") return BcModel::vqbet;
  if (word == "pointcloud") return BcModel::pointcloud;
  return std::nullopt;
}

/// hudor-eval's behaviour-cloning methods (the run folders of hudor-bc-train under --runs).
[[nodiscard]] inline bool is_bc_method_name(const std::string& method) {
  return method == "bc_1" || method == "bc_30" || method == "pointcloud_bc";
}

/// The files of a BC run folder: a training run's names (RunFiles) and the loss plot.
struct BcRunFiles {
  static constexpr const char* config = RunFiles::config;
  static constexpr const char* checkpoint = RunFiles::checkpoint;
  static constexpr const char* log = RunFiles::log;
  static constexpr const char* plot = "loss.png";
};

/// The settings of a BC run; every field but epochs must match on --resume.
struct BcTrainingConfig {
  BcModel model = BcModel::vqbet;
  std::uint64_t seed = 0;
  int epochs = 50;            ///< train until the checkpoint holds this many
  int steps_per_epoch = 100;  ///< training steps an epoch (a one-demonstration set holds about 30 steps: an epoch is not a pass)
  int vqvae_steps = 2000;     ///< the autoencoder's steps before the transformer's (bc::VqBetConfig::vqvae_steps)
  int batch_size = 0;         ///< transformer sequences a step; 0: 32 for vqbet, 8 for pointcloud (bc::VqBetConfig::batch_size)
  int points = 5000;          ///< cloud points a step (the point-cloud policy; the paper's 5,000)

  [[nodiscard]] int batch() const { return batch_size > 0 ? batch_size : (model == BcModel::vqbet ? 32 : 8); }
  /// Throws ExperimentError naming the first bad field.
  void validate() const {
    const auto bad = [](const std::string& field, long value, const std::string& why) {
      return ExperimentError("BcTrainingConfig." + field + " = " + std::to_string(value) + ": " + why);
    };
    if (epochs < 1) throw bad("epochs", epochs, "must be at least 1");
    if (steps_per_epoch < 1) throw bad("steps_per_epoch", steps_per_epoch, "must be at least 1");
    if (vqvae_steps < 1) throw bad("vqvae_steps", vqvae_steps, "must be at least 1");
    if (batch_size < 0) throw bad("batch_size", batch_size, "must be >= 0");
    if (points < 1) throw bad("points", points, "must be at least 1");
  }
};

/// The learner's configuration for a robot with Tips fingertips.
template <int Tips>
[[nodiscard]] bc::VqBetConfig vqbet_config(const BcTrainingConfig& c) {
  bc::VqBetConfig v;
  v.obs_dim = bc::bc_obs_dim<Tips>;
  v.vqvae.action_dim = 3 * Tips;
  v.vqvae_steps = c.vqvae_steps;
  v.batch_size = c.batch();
  v.seed = c.seed * 2654435761ULL + 1;
  if (c.model == BcModel::pointcloud) v.point_cloud = bc::PointNetConfig{};
  return v;
}

/// What a BC run learnt from (run.json's identity) and its reference demonstration's hash.
struct BcIdentity {
  std::string task, task_hash, robot_hash, reference_hash;
  std::vector<std::string> demo_hashes;
  std::vector<std::string> demo_dirs;  ///< where they were (for the reader; not matched)
};

/// run.json of a BC run.
[[nodiscard]] inline nlohmann::json bc_run_json(const BcTrainingConfig& c, const BcIdentity& id) {
  return {{"kind", "bc"},
          {"version", 1},
          {"model", bc_model_name(c.model)},
          {"seed", c.seed},
          {"steps_per_epoch", c.steps_per_epoch},
          {"vqvae_steps", c.vqvae_steps},
          {"batch_size", c.batch()},
          {"points", c.model == BcModel::pointcloud ? c.points : 0},
          {"task", id.task},
          {"task_hash", id.task_hash},
          {"robot_hash", id.robot_hash},
          {"reference_hash", id.reference_hash},
          {"demo_hashes", id.demo_hashes},
          {"demo_dirs", id.demo_dirs}};
}

/// A BC run.json read back; throws ExperimentError naming the file and the field.
struct BcRun {
  BcTrainingConfig config;
  BcIdentity identity;
  nlohmann::json json;

  static BcRun read(const std::filesystem::path& file) {
    std::error_code ec;
    if (!std::filesystem::exists(file, ec)) throw ExperimentError(file.string() + ": missing");
    const nlohmann::json j = nlohmann::json::parse(read_file<ExperimentError>(file), nullptr, false);
    if (!j.is_object()) throw ExperimentError(file.string() + ": not a JSON object");
    if (j.value("kind", "") != "bc") throw ExperimentError(file.string() + ": field 'kind' is not \"bc\": not a run of hudor-bc-train");
    const auto field = [&](const char* name) -> const nlohmann::json& {
      if (!j.contains(name)) throw ExperimentError(file.string() + ": field '" + name + "' is missing");
      return j[name];
    };
    const auto integer = [&](const char* name, long lo) {
      const nlohmann::json& v = field(name);
      if (!v.is_number_integer() || v.get<long>() < lo)
        throw ExperimentError(file.string() + ": field '" + name + "' = " + v.dump() + " is not an integer >= " + std::to_string(lo));
      return v.get<long>();
    };
    const auto text = [&](const char* name) {
      const nlohmann::json& v = field(name);
      if (!v.is_string()) throw ExperimentError(file.string() + ": field '" + name + "' = " + v.dump() + " is not a string");
      return v.get<std::string>();
    };
    BcRun r;
    r.json = j;
    const std::string model = text("model");
    const auto m = parse_bc_model(model);
    if (!m) throw ExperimentError(file.string() + ": field 'model' = '" + model + "' is neither vqbet nor pointcloud");
    r.config.model = *m;
    if (!field("seed").is_number_unsigned()) throw ExperimentError(file.string() + ": field 'seed' = " + j["seed"].dump() + " is not an unsigned integer");
    r.config.seed = j["seed"].get<std::uint64_t>();
    r.config.steps_per_epoch = static_cast<int>(integer("steps_per_epoch", 1));
    r.config.vqvae_steps = static_cast<int>(integer("vqvae_steps", 1));
    r.config.batch_size = static_cast<int>(integer("batch_size", 1));
    r.config.points = r.config.model == BcModel::pointcloud ? static_cast<int>(integer("points", 1)) : 5000;
    r.identity.task = text("task");
    r.identity.task_hash = text("task_hash");
    r.identity.robot_hash = text("robot_hash");
    r.identity.reference_hash = text("reference_hash");
    const nlohmann::json& hashes = field("demo_hashes");
    if (!hashes.is_array() || hashes.empty()) throw ExperimentError(file.string() + ": field 'demo_hashes' is not a non-empty array");
    for (const nlohmann::json& h : hashes) {
      if (!h.is_string()) throw ExperimentError(file.string() + ": field 'demo_hashes' holds " + h.dump() + ", not a string");
      r.identity.demo_hashes.push_back(h.get<std::string>());
    }
    return r;
  }
};

/// The depth camera's cloud in the policy's frame: the robot base frame shifted by minus the
/// episode's offset (for environments with last_depth_m(), the simulator's).
template <class Env>
class BcCloudSource {
 public:
  BcCloudSource(const Env& env, int points, std::uint64_t seed) : env_(env), sampler_(bc::PointCloudOptions{points}), rng_(seed) {}

  /// The cloud of the frame the rollout grabbed last (valid until the next call).
  const bc::PointCloud& cloud(const Eigen::Vector3d& offset_m) {
    if constexpr (!requires { env_.last_depth_m(); }) {
      throw ExperimentError("pointcloud_bc needs depth images: this environment renders none (the simulator's does)");
    } else {
      const env::CameraInfo camera = env_.camera();
      const std::vector<float>& depth = env_.last_depth_m();
      const auto w = camera.intrinsics.width_px, h = camera.intrinsics.height_px;
      if (static_cast<long>(depth.size()) != static_cast<long>(w) * h)
        throw ExperimentError("the depth image holds " + std::to_string(depth.size()) + " values for a " + std::to_string(w) + " x " + std::to_string(h) + " camera");
      depth_ = Eigen::Map<const bc::DepthImage>(depth.data(), h, w);
      Eigen::Isometry3d H_CF = env_.robot_base_pose().inverse() * camera.H_CW;  // camera to the robot base frame
      H_CF.pretranslate(-offset_m);
      sampler_.back_project(depth_, camera.intrinsics, H_CF);
      sampler_.sample(rng_, cloud_);
      return cloud_;
    }
  }

 private:
  const Env& env_;
  bc::PointCloudSampler sampler_;
  policy::Rng rng_;
  bc::DepthImage depth_;
  bc::PointCloud cloud_;
};

namespace internal {

/// Plays the replay and records what the BC policy learns from (the observation, the target, the cloud), shifted by -shift_m.
template <class Env>
class BcRecorder : public pipeline::TargetPolicy<typename Env::Robot> {
 public:
  using Robot = typename Env::Robot;
  BcRecorder(const std::vector<TipPositions<Robot>>& targets, const Eigen::Vector3d& shift_m, BcCloudSource<Env>* clouds)
      : targets_(targets), shift_m_(shift_m), clouds_(clouds) {}
  void begin_episode(const Eigen::Vector3d&) override {}
  const TipPositions<Robot>& act(const pipeline::TargetObservation<Robot>& obs, int t) override {
    pipeline::TargetObservation<Robot> o = obs;
    for (int i = 0; i < Robot::num_tips; ++i) o.template segment<3>(3 * i) -= shift_m_.cast<float>();
    obs_.push_back(o);
    const TipPositions<Robot>& target = targets_.at(static_cast<std::size_t>(t));
    actions_.push_back(stacked(TipPositions<Robot>(target.colwise() - shift_m_)));
    if (clouds_) episode_clouds_.push_back(clouds_->cloud(shift_m_));
    return target;
  }
  [[nodiscard]] bc::BcEpisode episode() const {
    bc::BcEpisode e;
    e.obs.resize(bc::bc_obs_dim<Robot::num_tips>, static_cast<Eigen::Index>(obs_.size()));
    e.actions.resize(3 * Robot::num_tips, static_cast<Eigen::Index>(obs_.size()));
    for (std::size_t k = 0; k < obs_.size(); ++k) {
      e.obs.col(static_cast<Eigen::Index>(k)) = obs_[k];
      e.actions.col(static_cast<Eigen::Index>(k)) = actions_[k];
    }
    e.clouds = episode_clouds_;
    return e;
  }

 private:
  [[nodiscard]] static Eigen::Matrix<float, 3 * Robot::num_tips, 1> stacked(const TipPositions<Robot>& tips) { return tips.template cast<float>().reshaped(); }
  const std::vector<TipPositions<Robot>>& targets_;
  Eigen::Vector3d shift_m_;
  BcCloudSource<Env>* clouds_;
  std::vector<pipeline::TargetObservation<Robot>> obs_;
  std::vector<Eigen::Matrix<float, 3 * Robot::num_tips, 1>> actions_;
  std::vector<bc::PointCloud> episode_clouds_;
};

}  // namespace internal

/// Where a session's demonstration object was seen at its own start, as an offset (robot base
/// frame, m, horizontal) from where the reference's was seen in its video (reference_location_w,
/// world): the shift of that demonstration's episode in the policy's frame.
template <class Env, class Judge>
[[nodiscard]] Eigen::Vector3d bc_demo_shift(TaskSession<Env, Judge>& session, const Eigen::Vector3d& reference_location_w) {
  Eigen::Vector3d between_w = session.demo_object_location() - reference_location_w;
  between_w.z() = 0.0;
  const std::string what = session.options().demo_dir.string() + " (its object at home)";
  return session.detected_offset(session.demo_objects(), what) + session.environment().robot_base_pose().linear().transpose() * between_w;
}

/// One demonstration as a BC episode: its replay from its own start (see the file comment); with
/// points > 0, each step's cloud of that many points (the session must render depth).
template <class Env, class Judge>
[[nodiscard]] bc::BcEpisode record_bc_episode(TaskSession<Env, Judge>& session, const Eigen::Vector3d& shift_m, int points, std::uint64_t seed) {
  using Robot = typename Env::Robot;
  std::optional<BcCloudSource<Env>> clouds;
  if (points > 0) clouds.emplace(session.environment(), points, seed);
  internal::BcRecorder<Env> recorder(session.replay_targets(), shift_m, clouds ? &*clouds : nullptr);
  const std::string what = session.options().demo_dir.string() + " (replayed for behaviour cloning)";
  const auto episode = session.run(session.demo_objects(), nullptr, pipeline::ResidualMode::replay, false, what, TipPositions<Robot>::Zero(), &recorder);
  if (!episode.rollout.refusals.empty()) throw ExperimentError(what + ": the safety layer refused a command: " + episode.rollout.refusals.front());
  return recorder.episode();
}

/// The demonstrations of a BC run and what it learnt from.
struct BcData {
  bc::BcDataset data;
  BcIdentity identity;
  double seconds = 0;
};

/// Replays every demonstration of demos (hudor-make-demo folders of one task) in the task's MuJoCo
/// scene and records them (record_bc_episode), in the frame of the reference demonstration (the
/// evaluation's --demo; see the file comment); base: the session options but for the
/// demonstration (each gets its own scene folder under base.scene_dir).
template <RobotModel Robot>
[[nodiscard]] BcData record_bc_demonstrations(const TaskSessionOptions& base, const std::filesystem::path& reference,
                                              const std::vector<std::filesystem::path>& demos, BcModel model, int points, std::uint64_t seed,
                                              std::ostream& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  BcData out;
  Eigen::Vector3d reference_w = Eigen::Vector3d::Zero();
  {
    TaskSessionOptions options = base;
    options.demo_dir = reference;
    options.scene_dir = base.scene_dir / "reference";
    const auto session = make_sim_session<Robot>(options);
    reference_w = session.demo_object_location();
    out.identity.task = session.description().task;
    out.identity.task_hash = file_hash(session.task_file());
    out.identity.robot_hash = file_hash(options.robot_urdf);
    out.identity.reference_hash = demonstration_hash(reference, session.demonstration());
  }
  for (std::size_t i = 0; i < demos.size(); ++i) {
    TaskSessionOptions options = base;
    options.demo_dir = demos[i];
    options.scene_dir = base.scene_dir / ("demo_" + std::to_string(i));
    options.render_depth = model == BcModel::pointcloud;
    auto session = make_sim_session<Robot>(options);
    if (session.description().task != out.identity.task)
      throw ExperimentError(demos[i].string() + ": a demonstration of " + session.description().task + ", the reference " + reference.string() + " is of " +
                            out.identity.task);
    out.identity.demo_hashes.push_back(demonstration_hash(demos[i], session.demonstration()));
    out.identity.demo_dirs.push_back(demos[i].string());
    const Eigen::Vector3d shift = bc_demo_shift(session, reference_w);
    out.data.episodes.push_back(record_bc_episode(session, shift, model == BcModel::pointcloud ? points : 0, seed + i));
    progress << "hudor-bc-train [" << out.identity.task << "]: demonstration " << i + 1 << "/" << demos.size() << " " << demos[i].string() << ": "
             << out.data.episodes.back().steps() << " steps, object " << std::fixed << std::setprecision(3) << shift.x() << ", " << shift.y()
             << std::defaultfloat << " m from the reference's\n";
  }
  for (std::size_t i = 0; i < out.identity.demo_hashes.size(); ++i)
    for (std::size_t k = 0; k < i; ++k)
      if (out.identity.demo_hashes[i] == out.identity.demo_hashes[k])
        throw ExperimentError("--demos: '" + demos[i].string() + "' is the same demonstration as '" + demos[k].string() + "'");
  out.seconds = pipeline::seconds_since(t0);
  return out;
}

/// The BC policy played closed loop: VQ-BeT's next fingertip targets for the rollout's
/// observation (and, for the point-cloud policy, the step's cloud in the same frame).
template <class Env>
class BcTargetPolicy : public pipeline::TargetPolicy<typename Env::Robot> {
 public:
  using Robot = typename Env::Robot;
  /// learner: trained (loaded); points: the cloud's (the run's) for the point-cloud policy.
  BcTargetPolicy(bc::VqBet<float>& learner, const Env& env, int points, std::uint64_t seed) : learner_(learner) {
    if (learner_.config().point_cloud) clouds_.emplace(env, points, seed);
  }
  void begin_episode(const Eigen::Vector3d& offset_m) override {
    offset_m_ = offset_m;
    learner_.begin_episode();
  }
  const TipPositions<Robot>& act(const pipeline::TargetObservation<Robot>& obs, int) override {
    const auto& a = clouds_ ? learner_.act(obs, clouds_->cloud(offset_m_)) : learner_.act(obs);
    targets_ = a.template cast<double>().reshaped(3, Robot::num_tips);
    return targets_;
  }

 private:
  bc::VqBet<float>& learner_;
  std::optional<BcCloudSource<Env>> clouds_;
  Eigen::Vector3d offset_m_ = Eigen::Vector3d::Zero();
  TipPositions<Robot> targets_ = TipPositions<Robot>::Zero();
};

inline constexpr const char* k_bc_log_header =
    "epoch,stage,steps,loss,reconstruction,commitment,codebook,code,offset,code_accuracy,action_error,epoch_s";

/// What a BC training run was asked to do.
struct BcTrainingRequest {
  std::filesystem::path out;
  BcTrainingConfig config;
  bool resume = false;
  bool force = false;  ///< start over in an --out that holds a run
  bool quiet = false;  ///< progress only for the last epoch
};

struct BcTrainingOutcome {
  int epochs_done = 0;
  int stopped_by_signal = 0;
  double data_s = 0;   ///< recording the demonstrations
  double train_s = 0;  ///< the epochs this invocation ran
};

/// loss.png of a BC run folder from its log (with its data and gnuplot script beside it): the
/// autoencoder's loss and the transformer's code and offset losses, each epoch's mean.
inline void write_bc_plots(const std::filesystem::path& run_dir, const std::string& title) {
  const std::filesystem::path log_file = run_dir / BcRunFiles::log;
  const LogRows log = read_log(log_file, k_bc_log_header, 1);
  if (log.rows.empty()) return;
  pipeline::PlotSeries vq{"autoencoder", {}}, code{"code (focal)", {}}, offset{"offset (L1)", {}};
  for (std::size_t r = 0; r < log.rows.size(); ++r) {
    const double epoch = log_number(log_file, log, r, 0, "epoch");
    if (log_number(log_file, log, r, 1, "stage") == 1) vq.points.emplace_back(epoch, log_number(log_file, log, r, 3, "loss"));
    else {
      code.points.emplace_back(epoch, log_number(log_file, log, r, 7, "code"));
      offset.points.emplace_back(epoch, log_number(log_file, log, r, 8, "offset"));
    }
  }
  std::vector<pipeline::PlotSeries> series;
  for (const pipeline::PlotSeries* s : {&vq, &code, &offset})
    if (!s->points.empty()) series.push_back(*s);
  pipeline::write_plot_png(run_dir / BcRunFiles::plot, series, {title + ": loss per epoch", "epoch", "loss"});
}

/// Refuses (ExperimentError naming the file) a resume without a run and a new run over a folder
/// that holds one unless force: what can be said before the demonstrations are replayed.
inline void check_bc_run_folder(const BcTrainingRequest& request) {
  namespace fs = std::filesystem;
  const fs::path config_file = request.out / BcRunFiles::config, checkpoint = request.out / BcRunFiles::checkpoint;
  std::error_code ec;
  check_creatable_folder<ExperimentError>(request.out, "--out");
  if (request.resume && !fs::exists(config_file, ec))
    throw ExperimentError(config_file.string() + ": missing: there is no run to resume in " + request.out.string() + " (start it without --resume)");
  if (!request.resume && !request.force && (fs::exists(checkpoint, ec) || fs::exists(config_file, ec)))
    throw ExperimentError(request.out.string() + " holds a run (" + (fs::exists(checkpoint, ec) ? checkpoint : config_file).string() +
                          "): pass --resume to continue it, --force to start it over, or another --out");
}

/// Prepares request.out: check_bc_run_folder's refusals and a resume with other settings (naming
/// the field); writes run.json. Returns whether a checkpoint is there to load.
inline bool open_bc_run_folder(const BcTrainingRequest& request, const nlohmann::json& run) {
  namespace fs = std::filesystem;
  const fs::path& out = request.out;
  check_bc_run_folder(request);
  create_folder<ExperimentError>(out, "--out");
  remove_stale_temporaries(out);
  const fs::path config_file = out / BcRunFiles::config, checkpoint = out / BcRunFiles::checkpoint;
  std::error_code ec;
  if (request.resume) {
    const BcRun saved = BcRun::read(config_file);
    for (const auto& [key, value] : run.items())
      if (key != "demo_dirs" && saved.json.value(key, nlohmann::json()) != value)
        throw ExperimentError(config_file.string() + ": the run to resume differs in '" + key + "': " + saved.json.value(key, nlohmann::json()).dump() +
                              " there, " + value.dump() + " now");
  }
  if (!request.resume)
    for (const char* f : {BcRunFiles::checkpoint, BcRunFiles::log}) fs::remove(out / f, ec);
  write_file_atomically<ExperimentError>(config_file, run.dump(2) + "\n");
  return request.resume && fs::exists(checkpoint, ec);
}

/// Trains a BC policy on the episodes of data (recorded in data_s seconds) into request.out:
/// progress lines, the log, a checkpoint after every epoch, the plot.
template <int Tips>
[[nodiscard]] BcTrainingOutcome train_bc(const BcTrainingRequest& request, const nlohmann::json& run, const bc::BcDataset& data,
                                         const std::string& name, std::ostream& progress) {
  using Clock = std::chrono::steady_clock;
  const BcTrainingConfig& c = request.config;
  bc::VqBet<float> learner(vqbet_config<Tips>(c));
  const bool load = open_bc_run_folder(request, run);
  const std::filesystem::path checkpoint = request.out / BcRunFiles::checkpoint;
  int done = 0;
  if (load) {
    learner.load_checkpoint(checkpoint);
    if (learner.steps() % c.steps_per_epoch != 0)
      throw ExperimentError(checkpoint.string() + ": holds " + std::to_string(learner.steps()) + " steps, not whole epochs of " + std::to_string(c.steps_per_epoch));
    done = static_cast<int>(learner.steps() / c.steps_per_epoch);
  } else {
    learner.fit_normalisation(data);
  }
  EpisodeLog log(request.out / BcRunFiles::log, k_bc_log_header, done, request.resume, {});
  BcTrainingOutcome outcome;
  outcome.epochs_done = done;
  progress << "hudor-bc-train [" << name << "]: " << data.episodes.size() << " demonstrations, " << data.steps() << " steps; epochs " << done + 1 << ".."
           << c.epochs << " of " << c.steps_per_epoch << " steps (the first " << c.vqvae_steps << " steps the autoencoder's)\n";
  const auto start = Clock::now();
  for (int epoch = done + 1; epoch <= c.epochs; ++epoch) {
    if (stop_requested()) {
      outcome.stopped_by_signal = stop_signal();
      break;
    }
    const auto t0 = Clock::now();
    bc::BcStepLosses mean;
    mean.stage = learner.stage();
    int n = 0;
    for (int s = 0; s < c.steps_per_epoch; ++s) {
      const bc::BcStepLosses l = learner.train_step(data);
      if (l.stage != mean.stage) continue;  // an epoch across the stages reports its first stage's steps
      ++n;
      mean.vqvae.reconstruction += l.vqvae.reconstruction;
      mean.vqvae.commitment += l.vqvae.commitment;
      mean.vqvae.codebook += l.vqvae.codebook;
      mean.code += l.code;
      mean.offset += l.offset;
      mean.code_accuracy += l.code_accuracy;
      mean.action_error += l.action_error;
    }
    for (double* v : {&mean.vqvae.reconstruction, &mean.vqvae.commitment, &mean.vqvae.codebook, &mean.code, &mean.offset, &mean.code_accuracy, &mean.action_error})
      *v /= n;
    const double epoch_s = pipeline::seconds_since(t0);
    std::ostringstream row;
    row << epoch << ',' << mean.stage << ',' << learner.steps() << ',' << std::setprecision(9) << mean.total() << ',' << mean.vqvae.reconstruction << ','
        << mean.vqvae.commitment << ',' << mean.vqvae.codebook << ',' << mean.code << ',' << mean.offset << ',' << mean.code_accuracy << ','
        << mean.action_error << ',' << std::setprecision(5) << epoch_s << "\n";
    log.append(row.str());
    learner.save_checkpoint(checkpoint);
    outcome.epochs_done = epoch;
    const double elapsed = pipeline::seconds_since(start);
    if (!request.quiet || epoch == c.epochs) {
      std::ostringstream line;
      line << std::setprecision(4) << "hudor-bc-train [" << name << "] epoch " << epoch << "/" << c.epochs << " ("
           << (mean.stage == 1 ? "autoencoder" : "transformer") << ") loss " << mean.total();
      if (mean.stage == 2) line << " (code " << mean.code << ", offset " << mean.offset << ", codes right " << mean.code_accuracy << ")";
      line << "  " << std::fixed << std::setprecision(2) << epoch_s << " s  ETA " << pipeline::format_duration(elapsed / (epoch - done) * (c.epochs - epoch)) << "\n";
      progress << line.str();
    }
  }
  outcome.train_s = pipeline::seconds_since(start);
  write_bc_plots(request.out, name);
  return outcome;
}

/// A BC method of an evaluation: the run's settings and its loaded learner.
struct BcMethod {
  BcRun run;
  std::unique_ptr<bc::VqBet<float>> learner;
  int epochs_done = 0;
};

/// The BC run of `method` in runs: its folder (missing: an error naming it), run.json checked
/// against the session's task, robot and demonstration (the run's reference), checkpoint loaded.
template <class Env, class Judge>
[[nodiscard]] BcMethod load_bc_method(TaskSession<Env, Judge>& session, const std::filesystem::path& runs, const std::string& method,
                                      const std::string& demo_hash, const std::string& robot_hash) {
  constexpr int tips = Env::Robot::num_tips;
  const std::filesystem::path dir = runs / method;
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec))
    throw ExperimentError("--runs: the run folder '" + dir.string() + "' of method " + method + " is missing (train it with hudor-bc-train --out " +
                          dir.string() + ")");
  const std::filesystem::path file = dir / BcRunFiles::config;
  BcMethod m;
  m.run = BcRun::read(file);
  const BcIdentity& id = m.run.identity;
  if (id.task != session.description().task)
    throw ExperimentError(file.string() + ": field 'task' = '" + id.task + "', the demonstration's task is " + session.description().task);
  if (id.reference_hash != demo_hash)
    throw ExperimentError(file.string() + ": field 'reference_hash' = '" + id.reference_hash + "', but --demo hashes to '" + demo_hash +
                          "': the run's reference demonstration (hudor-bc-train --reference, or its first --demos) must be the evaluation's --demo");
  if (!robot_hash.empty() && id.robot_hash != robot_hash)
    throw ExperimentError(file.string() + ": field 'robot_hash' = '" + id.robot_hash + "', but --robot hashes to '" + robot_hash + "'");
  if (m.run.config.model == BcModel::pointcloud && !session.options().render_depth)
    throw ExperimentError(file.string() + ": field 'model' = 'pointcloud': the session does not render depth (name the method pointcloud_bc)");
  m.learner = std::make_unique<bc::VqBet<float>>(vqbet_config<tips>(m.run.config));
  const std::filesystem::path checkpoint = dir / BcRunFiles::checkpoint;
  if (!std::filesystem::exists(checkpoint, ec)) throw ExperimentError(checkpoint.string() + ": missing (the run has not finished an epoch)");
  m.learner->load_checkpoint(checkpoint);
  if (m.learner->stage() != 2) throw ExperimentError(checkpoint.string() + ": the run is still in its autoencoder stage (" + std::to_string(m.learner->steps()) + " of " +
                                                      std::to_string(m.run.config.vqvae_steps) + " steps): train it further");
  m.epochs_done = static_cast<int>(m.learner->steps() / m.run.config.steps_per_epoch);
  return m;
}

}  // namespace hudor::experiment
