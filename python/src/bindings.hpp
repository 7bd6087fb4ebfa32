#pragma once
// The parts of the hudor module, each binding one stage's types and functions into its submodule.

#include <string>

#include <pybind11/pybind11.h>

#include "hudor/tracking/point_tracks.hpp"

namespace hudor::python {

namespace py = pybind11;

void bind_ik_types(py::module_& ik);
void bind_collision(py::module_& collision);
void bind_retarget_types(py::module_& retarget);
void bind_kinematics(py::module_& kinematics);
void bind_tracking(py::module_& tracking);
void bind_reward(py::module_& reward);

/// Positions (T, N, 2) and an optional visibility (T, N) (None: every point visible) as PointTracks,
/// finite; ValueError naming `what` otherwise.
template <class Scalar>
tracking::PointTracks<Scalar> tracks_from(const py::handle& positions, const py::handle& visible, const std::string& what);

}  // namespace hudor::python
