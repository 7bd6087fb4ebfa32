// hudor.kinematics.JacoAllegro: the generated model robots/jaco_allegro.hpp bound by hudor::python::bind_robot.

#include "bindings.hpp"
#include "hudor/python/robot.hpp"
#include "hudor/robots/hand_traits.hpp"
#include "hudor/robots/jaco_allegro.hpp"

namespace hudor::python {

void bind_jaco_allegro(py::module_& kinematics) { bind_robot<robots::JacoAllegro>(kinematics, "JacoAllegro"); }

}  // namespace hudor::python
