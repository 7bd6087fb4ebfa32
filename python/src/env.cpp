// hudor.env's compiled part: the task session the apps train and evaluate in (TaskSession, in the
// task's MuJoCo scene, the JACO + Allegro), its episodes played step by step through the episode
// engine (TaskSession::SteppedEpisode, pipeline::RolloutStepper) with residuals chosen in Python,
// the evaluation protocol of hudor-eval with a Python policy, and a trained run's policy as a Python
// callable. hudor/env.py builds the gymnasium-style TaskEnv on it.
//
// Observations are the residual policy's, the paper's (policy::ResidualObservation::vector(): the
// replayed targets a_r^t (+ the object's offset), the measured fingertips' change s^t - s^(t-1),
// the object's centroid and motion; float32); residuals are (3 num_tips,) float64, metres, robot
// base frame, stacked per tip. Every command passes the session's safety layer. An episode starts
// from a start of one of the three sets (experiment/start_sets.hpp) or the demonstration's.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "bindings.hpp"
#include "hudor/core/cleanup.hpp"
#include "hudor/experiment/evaluation.hpp"
#include "hudor/experiment/run_config.hpp"
#include "hudor/experiment/sim_session.hpp"
#include "hudor/experiment/start_sets.hpp"
#include "hudor/experiment/training.hpp"
#include "hudor/python/numpy.hpp"
#include "hudor/robots/hand_traits.hpp"
#include "hudor/robots/jaco_allegro.hpp"

namespace hudor::python {

namespace ex = hudor::experiment;
namespace pl = hudor::pipeline;

namespace {

using Robot = robots::JacoAllegro;
using Session = ex::SimTaskSession<Robot>;
using Observation = policy::ResidualObservation<float, Robot::num_tips>;
using Residual = pl::RolloutStepper<Session::Environment, retarget::TableClearanceIk<Robot>, Session::Tracker>::Residual;
using Trainer = pl::ResidualTrainer<Robot::num_tips>;
constexpr int k_axes = 3 * Robot::num_tips;
constexpr int k_obs = policy::residual_obs_dim<Robot::num_tips>;

std::string start_name(const ex::Start& s) {
  return std::string(ex::start_set_name(s.set)) + " start " + std::to_string(s.index) + " (seed " + std::to_string(s.seed) + ")";
}

py::array_t<float> observation_to_numpy(const Observation& o) {
  const Eigen::Matrix<float, k_obs, 1> v = o.vector();
  py::array_t<float> out(k_obs);
  std::copy(v.data(), v.data() + k_obs, out.mutable_data());
  return out;
}

Observation observation_from(const py::handle& obj, const std::string& what) {
  const auto a = to_array<float>(obj, what, {k_obs});
  require_finite(a, what);
  const Eigen::Map<const Eigen::Matrix<float, k_obs, 1>> v(a.data());
  Observation o;
  o.targets = v.head<k_axes>();
  o.fingertip_change = v.segment<k_axes>(k_axes);
  o.object_centroid = v.segment<2>(2 * k_axes);
  o.object_motion = v.tail<3>();
  return o;
}

/// A trained run's policy (its actor's mean action) as a Python callable: obs -> residual.
struct CheckpointPolicy {
  std::unique_ptr<Trainer> trainer;
  std::string checkpoint;
  std::uint64_t training_seed = 0;  ///< the run's seed (run.json)
  /// The run's base correction (run.json 'base_correction_m', hudor-train --base-correction): the
  /// residual corrects the replay plus it, so evaluate() plays it below the residual as hudor-eval does.
  std::optional<Eigen::Vector3d> base_correction_m;
  int grid_episodes = 0;  ///< the replays of the grid that chose it

  py::array_t<double> operator()(const py::handle& obs) {
    trainer->policy().act(observation_from(obs, "CheckpointPolicy: observation"), true);
    return vector_to_numpy(trainer->policy().residual().cast<double>().eval());
  }
};

/// The session of one demonstration and task in its MuJoCo scene, and the episode in progress.
class SimSession {
 public:
  SimSession(const std::filesystem::path& demo_dir, const std::filesystem::path& tasks_dir, const std::filesystem::path& robot_urdf,
             const std::string& task, int grid_size, std::uint64_t start_seed, const std::string& reward)
      : scratch_(std::make_unique<ScratchDirectory>("hudor-python")) {
    ex::TaskSessionOptions options;
    options.demo_dir = demo_dir;
    options.tasks_dir = tasks_dir;
    options.robot_urdf = robot_urdf;
    options.scene_dir = scratch_->path() / "scene";
    options.task = task;
    options.start_seed = start_seed;
    if (grid_size < 2) throw py::value_error("SimSession: grid_size " + std::to_string(grid_size) + " is below 2");
    options.grid_size = grid_size;
    if (!std::filesystem::is_directory(demo_dir)) throw py::value_error("SimSession: demo '" + demo_dir.string() + "' is not a directory");
    session_ = std::make_unique<Session>(ex::make_sim_session<Robot>(options));
    rewarder_.emplace(pl::parse_reward_kind(reward), session_->human_reference(), session_->reward_settings());
    demo_hash_ = ex::demonstration_hash(options.demo_dir, session_->demonstration());
    robot_hash_ = ex::file_hash(options.robot_urdf);
    demo_seed_ = ex::simulated_demo_seed(options.demo_dir);
  }

  Session& session() {
    if (!session_) throw py::value_error("SimSession: closed");
    return *session_;
  }

  /// Starts an episode from the objects of start (drawn from its seed over the task's area) or,
  /// without one, the demonstration's; base_correction_m: a run's base correction (robot base frame,
  /// m; on the task's exploration mask) added below every step's residual, as in hudor-train --base-correction.
  py::array_t<float> begin(const std::optional<ex::Start>& start, double area_scale, bool offset,
                           const std::optional<std::vector<double>>& base_correction_m) {
    if (!(area_scale > 0) || !std::isfinite(area_scale)) throw py::value_error("reset: area_scale " + std::to_string(area_scale) + " must be positive");
    Session& s = session();
    std::optional<Eigen::Vector3d> base;
    if (base_correction_m) {
      if (base_correction_m->size() != 3 || !std::all_of(base_correction_m->begin(), base_correction_m->end(), [](double v) { return std::isfinite(v); }))
        throw py::value_error("reset: options['base_correction_m'] must be 3 finite numbers (x, y, z in metres)");
      base = Eigen::Vector3d((*base_correction_m)[0], (*base_correction_m)[1], (*base_correction_m)[2]);
    }
    episode_.reset();
    const auto objects = start ? s.sample_objects(*start, area_scale) : s.demo_objects();
    episode_ = s.begin_episode(objects, offset, start ? start_name(*start) : "the demonstration's start", base_tips(base));
    return observation_to_numpy(episode_->stepper().observation());
  }

  /// The residual of one step, checked: (3 num_tips,), finite, within +-residual_limit_m on the
  /// explored axes and 0 on the others (the task's residual action space).
  Residual checked_residual(const py::handle& action) {
    const auto a = to_array<double>(action, "step: action", {k_axes});
    require_finite(a, "step: action");
    const Eigen::Matrix<double, k_axes, 1> mask = session().exploration_mask();
    const double limit = session().description().residual_limit_m;
    Residual r;
    for (int i = 0; i < k_axes; ++i) {
      const double bound = mask[i] * limit;
      if (std::abs(a.data()[i]) > bound)
        throw py::value_error("step: action entry " + std::to_string(i) + " (" + std::string(Robot::tip_names[static_cast<std::size_t>(i / 3)]) + " " +
                              "xyz"[i % 3] + ") is " + std::to_string(a.data()[i]) + " m, outside the task's residual bounds [-" +
                              std::to_string(bound) + ", " + std::to_string(bound) + "] (residual_limit_m " + std::to_string(limit) +
                              (mask[i] > 0 ? "" : ", an axis the task does not explore") + "): refused, not clamped");
      r[i] = a.data()[i];
    }
    return r;
  }

  py::tuple step(const py::handle& action) {
    auto& stepper = active().stepper();
    stepper.step(checked_residual(action));
    return py::make_tuple(observation_to_numpy(stepper.observation()), stepper.done());
  }

  /// The episode, judged and scored: every frame's raw reward of the session's reward kind, the
  /// task's success, measure and stages, the IK's and the safety layer's reports.
  py::dict finish() {
    auto episode = active().finish();
    episode_.reset();
    const Eigen::VectorXd rewards =
        rewarder_->raw_rewards(pl::EpisodeObservations{&episode.rollout.frames, &episode.rollout.tracks}, "episode");
    py::dict out;
    out["rewards"] = vector_to_numpy(rewards);
    out["success"] = episode.result.success;
    out["measure"] = episode.result.measure;
    py::list stages;
    for (const auto& stage : episode.result.stages) stages.append(py::make_tuple(stage.name, stage.reached));
    out["stages"] = stages;
    out["ik_not_converged"] = episode.rollout.ik_not_converged;
    out["refusals"] = episode.rollout.refusals;
    out["offset_m"] = vector_to_numpy(episode.offset_m);
    return out;
  }

  [[nodiscard]] bool in_episode() const { return episode_ != nullptr; }
  [[nodiscard]] int next_step() { return active().stepper().next_step(); }

  /// The camera's latest frame, (H, W, 3) uint8 RGB.
  py::array_t<std::uint8_t> frame() {
    const env::RgbImage& image = session().safety().camera_frame().image;
    py::array_t<std::uint8_t> out({static_cast<py::ssize_t>(image.height), static_cast<py::ssize_t>(image.width), py::ssize_t{3}});
    std::copy(image.data.begin(), image.data.end(), out.mutable_data());
    return out;
  }

  /// hudor-eval's protocol with a Python policy (obs -> residual) named method on the starts of the
  /// set named starts ("test" or "dev"): the JSON row's text.
  std::string evaluate(const py::object& policy, const std::string& method, const std::string& starts, int configs, double area_scale,
                       bool offset) {
    const auto set = ex::parse_evaluation_start_set(starts);
    if (!set) throw py::value_error("evaluate: starts '" + starts + "', expected 'test' (hudor-eval's default) or 'dev'");
    if (configs < 1 || static_cast<std::uint64_t>(configs) > ex::k_starts_per_set)
      throw py::value_error("evaluate: configs " + std::to_string(configs) + " must be in 1.." + std::to_string(ex::k_starts_per_set));
    if (!(area_scale > 0) || !std::isfinite(area_scale)) throw py::value_error("evaluate: area_scale must be positive");
    Session& s = session();
    episode_.reset();
    ex::EvaluationRequest request;
    request.methods = {method};
    request.starts = *set;
    request.configs = configs;
    request.area_scale = area_scale;
    request.offset = offset;
    ex::MethodResult r;
    r.method = method;
    r.episodes_trained = py::hasattr(policy, "episodes_trained") ? policy.attr("episodes_trained").cast<int>() : 0;
    if (py::hasattr(policy, "training_seed") && !policy.attr("training_seed").is_none())
      r.training_seed = policy.attr("training_seed").cast<std::uint64_t>();
    const std::string checkpoint = py::hasattr(policy, "checkpoint") ? policy.attr("checkpoint").cast<std::string>() : "best";
    const bool replay = policy.is_none();
    // A trained run's base correction, played below its residual as hudor-eval plays it.
    if (py::isinstance<CheckpointPolicy>(policy)) {
      const auto& trained = policy.cast<const CheckpointPolicy&>();
      r.correction_m = trained.base_correction_m;
      r.grid_episodes = trained.grid_episodes;
    }
    const auto base = base_tips(r.correction_m);
    const auto play = [&](const std::vector<env::ObjectPose>& objects, const std::string& what) {
      const auto episode = s.begin_episode(objects, offset, what, base);
      auto& stepper = episode->stepper();
      if (!replay && py::hasattr(policy, "begin_episode")) policy.attr("begin_episode")();
      while (!stepper.done()) {
        if (replay) stepper.step();
        else stepper.step(checked_residual(policy(observation_to_numpy(stepper.observation()))));
      }
      return episode->finish();
    };
    ex::EvaluationProgress progress;
    progress.total = configs;
    if (!ex::evaluate_method(s, request, r, play, progress)) throw py::value_error("evaluate: stopped by a signal");
    const ex::EvaluationContext context{*set, demo_seed_, area_scale, offset, checkpoint, s.description().variant};
    return ex::summary_row(s.description().task, s.description().success_unit, r, context).dump();
  }

  CheckpointPolicy load_policy(const std::filesystem::path& runs, const std::string& method, const std::string& checkpoint) {
    if (checkpoint != "best" && checkpoint != "last")
      throw py::value_error("checkpoint_policy: checkpoint '" + checkpoint + "', expected 'best' or 'last'");
    auto trainer = ex::load_method(session(), runs, method, checkpoint, demo_hash_, robot_hash_);
    const ex::RunConfig run = ex::RunConfig::read(runs / method / "run.json");
    return {std::move(trainer), checkpoint, run.seed, run.base_correction_m, run.base_correction_episodes};
  }

  void close() {
    episode_.reset();
    session_.reset();
    scratch_.reset();
  }

 private:
  /// A base correction on the session's exploration mask (zero for none; gap_diagnostic.hpp's masking).
  TipPositions<Robot> base_tips(const std::optional<Eigen::Vector3d>& base) {
    return base ? ex::masked_correction<Robot::num_tips>(*base, session().exploration_mask()) : TipPositions<Robot>::Zero();
  }

  Session::SteppedEpisode& active() {
    if (!episode_) throw py::value_error("step: no episode in progress (call reset first)");
    return *episode_;
  }

  std::unique_ptr<ScratchDirectory> scratch_;  // the compiled scene, removed with the session
  std::unique_ptr<Session> session_;
  std::optional<pl::EpisodeRewarder> rewarder_;
  std::string demo_hash_, robot_hash_;
  std::optional<std::uint64_t> demo_seed_;  // simulation.json's (none for a recorded demonstration)
  std::unique_ptr<Session::SteppedEpisode> episode_;  // last: it refers to the session
};

}  // namespace

void bind_env(py::module_& m) {
  // The three start sets (experiment/start_sets.hpp): train (a training episode's), dev (every
  // choice), test (the tables only).
  py::class_<ex::Start>(m, "Start", "An object start: its set ('train', 'dev' or 'test'), its index in the set and its seed.")
      .def_property_readonly("set", [](const ex::Start& s) { return std::string(ex::start_set_name(s.set)); })
      .def_readonly("index", &ex::Start::index)
      .def_readonly("seed", &ex::Start::seed)
      .def("__repr__", [](const ex::Start& s) { return "Start(" + start_name(s) + ")"; });
  m.def("train_start", &ex::train_start, py::arg("run_seed"), py::arg("episode"),
        "The start of training episode `episode` (1-based) of a run with seed run_seed, as hudor-train draws it.");
  m.def("dev_start", &ex::dev_start, py::arg("index"), "Dev start `index` (0-based): for every choice (hudor-eval --starts dev).");
  m.def("test_start", &ex::test_start, py::arg("index"), "Test start `index` (0-based): for the tables only (hudor-eval's default).");
  m.attr("starts_per_set") = ex::k_starts_per_set;
  py::class_<CheckpointPolicy>(m, "CheckpointPolicy", "A trained run's policy (the actor's mean action): policy(obs) -> residual.")
      .def("__call__", &CheckpointPolicy::operator(), py::arg("observation"))
      .def("begin_episode", [](CheckpointPolicy& p) { p.trainer->policy().begin_episode(); },
           "Told of each episode's start (a policy that holds a decision for several steps needs it).")
      .def_property_readonly("episodes_trained", [](const CheckpointPolicy& p) { return p.trainer->episodes_done(); })
      .def_readonly("checkpoint", &CheckpointPolicy::checkpoint)
      .def_readonly("training_seed", &CheckpointPolicy::training_seed)
      .def_property_readonly(
          "base_correction_m",
          [](const CheckpointPolicy& p) -> py::object {
            if (!p.base_correction_m) return py::none();
            return py::make_tuple(p.base_correction_m->x(), p.base_correction_m->y(), p.base_correction_m->z());
          },
          "The run's base correction (x, y, z) in metres, or None: evaluate() plays it below the residual; stepping by hand, "
          "pass it as reset(options={'base_correction_m': ...}).");

  py::class_<SimSession>(m, "SimSession", "A task session in its MuJoCo scene (the JACO + Allegro); hudor.env.TaskEnv wraps it.")
      .def(py::init<const std::filesystem::path&, const std::filesystem::path&, const std::filesystem::path&, const std::string&, int,
                    std::uint64_t, const std::string&>(),
           py::arg("demo"), py::arg("tasks_dir"), py::arg("robot_urdf"), py::arg("task") = "", py::arg("grid_size") = ex::TaskSessionOptions{}.grid_size,
           py::arg("start_seed") = ex::TaskSessionOptions{}.start_seed, py::arg("reward") = "hudor")
      .def_property_readonly("task", [](SimSession& s) { return s.session().description().task; })
      .def_property_readonly("steps", [](SimSession& s) { return s.session().steps(); })
      .def_property_readonly("control_rate_hz", [](SimSession& s) { return s.session().description().control_rate_hz; })
      .def_property_readonly("residual_limit_m", [](SimSession& s) { return s.session().description().residual_limit_m; })
      .def_property_readonly("exploration_mask", [](SimSession& s) { return vector_to_numpy(s.session().exploration_mask()); })
      .def_property_readonly("success_unit", [](SimSession& s) { return s.session().description().success_unit; })
      .def_property_readonly("terminal_episode_end",
                             [](SimSession& s) { return s.session().description().terminal_episode_end.value_or(ex::RunConfig{}.terminal_episode_end); })
      .def_property_readonly("tip_names", [](SimSession&) { return std::vector<std::string>(Robot::tip_names.begin(), Robot::tip_names.end()); })
      .def_property_readonly("observation_size", [](SimSession&) { return k_obs; })
      .def_property_readonly("in_episode", &SimSession::in_episode)
      .def_property_readonly("next_step", &SimSession::next_step)
      .def("begin", &SimSession::begin, py::arg("start"), py::arg("area_scale") = 1.0, py::arg("offset") = true,
           py::arg("base_correction_m") = std::nullopt,
           "Starts an episode from start's objects (a Start; None: the demonstration's), base_correction_m (x, y, z) below every residual: the first observation.")
      .def("step", &SimSession::step, py::arg("action"), "Commands one step: (observation, done).")
      .def("finish", &SimSession::finish, "The ended episode: rewards (per frame, raw), success, measure, stages, ...")
      .def("frame", &SimSession::frame, "The camera's latest frame (H, W, 3) uint8 RGB.")
      .def("evaluate", &SimSession::evaluate, py::arg("policy"), py::arg("method"), py::arg("starts"), py::arg("configs"), py::arg("area_scale"),
           py::arg("offset"), "hudor-eval's protocol with a Python policy on the test or dev starts: its JSON row.")
      .def("checkpoint_policy", &SimSession::load_policy, py::arg("runs"), py::arg("method") = "hudor", py::arg("checkpoint") = "best")
      .def("close", &SimSession::close);
}

}  // namespace hudor::python
