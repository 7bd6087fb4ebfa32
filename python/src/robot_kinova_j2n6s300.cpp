// hudor.kinematics.KinovaJ2n6s300: the generated model robots/kinova_j2n6s300.hpp bound by hudor::python::bind_robot.

#include "bindings.hpp"
#include "hudor/python/robot.hpp"
#include "hudor/robots/hand_traits.hpp"
#include "hudor/robots/kinova_j2n6s300.hpp"

namespace hudor::python {

void bind_kinova_j2n6s300(py::module_& kinematics) { bind_robot<robots::KinovaJ2n6s300>(kinematics, "KinovaJ2n6s300"); }

}  // namespace hudor::python
