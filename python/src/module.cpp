// The compiled part of the hudor Python package (hudor._hudor): one submodule per stage, and every
// hudor exception as a Python exception (hudor.Error, a ValueError, and one subclass per module)
// carrying the C++ message.

#include "bindings.hpp"
#include "hudor/collision/error.hpp"
#include "hudor/core/error.hpp"
#include "hudor/python/numpy.hpp"
#include "hudor/retarget/error.hpp"
#include "hudor/reward/error.hpp"
#include "hudor/tracking/error.hpp"
#ifdef HUDOR_PYTHON_WITH_SIM
#include "hudor/env/environment.hpp"
#include "hudor/experiment/error.hpp"
#include "hudor/pipeline/error.hpp"
#include "hudor/policy/error.hpp"
#include "hudor/sim/error.hpp"
#endif

namespace hudor::python {

void bind_jaco_allegro(py::module_& kinematics);
void bind_allegro_hand_right(py::module_& kinematics);
void bind_kinova_j2n6s300(py::module_& kinematics);
void bind_kinova_j2n6s300_gripper(py::module_& kinematics);
#ifdef HUDOR_PYTHON_WITH_SIM
void bind_env(py::module_& env);  // env.cpp: the task session (with the simulator only)
#endif

void bind_kinematics(py::module_& kinematics) {
  bind_jaco_allegro(kinematics);
  bind_allegro_hand_right(kinematics);
  bind_kinova_j2n6s300(kinematics);
  bind_kinova_j2n6s300_gripper(kinematics);
}

}  // namespace hudor::python

namespace py = pybind11;

PYBIND11_MODULE(_hudor, m) {
  namespace hp = hudor::python;
  m.doc() = "hudor's C++ library: robot models, IK, retargeting, tracking and rewards (the hudor package wraps it).";
  const py::object error = hp::register_base_error(m);
  hp::register_error<hudor::FileError>(m, "FileError", error);
  hp::register_error<hudor::retarget::RetargetError>(m, "RetargetError", error);
  hp::register_error<hudor::collision::CollisionError>(m, "CollisionError", error);
  hp::register_error<hudor::tracking::TrackingError>(m, "TrackingError", error);
  hp::register_error<hudor::reward::RewardError>(m, "RewardError", error);

  py::module_ collision = m.def_submodule("collision", "The table the hand must keep off.");
  hp::bind_collision(collision);
  py::module_ ik = m.def_submodule("ik", "What every model's IK solvers share: IkResult, RestartOptions, TableClearanceOptions.");
  hp::bind_ik_types(ik);
  py::module_ retarget = m.def_submodule("retarget", "Demonstrations, calibration, alignment to the camera frames.");
  hp::bind_retarget_types(retarget);
  py::module_ kinematics = m.def_submodule("kinematics", "The generated robot models: kinematics, limits, IK, retargeting.");
  hp::bind_kinematics(kinematics);
  py::module_ tracking = m.def_submodule("tracking", "Point tracks, masks, query points, the rigid-object tracker.");
  hp::bind_tracking(tracking);
  py::module_ reward = m.def_submodule("reward", "Object motion, HuDOR's reward, Sinkhorn, Point-OT and Image-OT.");
  hp::bind_reward(reward);
#ifdef HUDOR_PYTHON_WITH_SIM
  py::module_ env = m.def_submodule("env", "The task session in its MuJoCo scene, stepped from Python (hudor.env.TaskEnv).");
  hudor::python::register_error<hudor::experiment::ExperimentError>(m, "ExperimentError", error);
  hudor::python::register_error<hudor::pipeline::PipelineError>(m, "PipelineError", error);
  hudor::python::register_error<hudor::policy::PolicyError>(m, "PolicyError", error);
  hudor::python::register_error<hudor::env::EnvError>(m, "EnvError", error);
  hudor::python::register_error<hudor::sim::SimError>(m, "SimError", error);
  hp::bind_env(env);
#endif
}
