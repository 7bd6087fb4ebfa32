// hudor.kinematics.KinovaJ2n6s300Gripper: the generated model robots/kinova_j2n6s300_gripper.hpp bound by hudor::python::bind_robot.

#include "bindings.hpp"
#include "hudor/python/robot.hpp"
#include "hudor/robots/hand_traits.hpp"
#include "hudor/robots/kinova_j2n6s300_gripper.hpp"

namespace hudor::python {

void bind_kinova_j2n6s300_gripper(py::module_& kinematics) { bind_robot<robots::KinovaJ2n6s300Gripper>(kinematics, "KinovaJ2n6s300Gripper"); }

}  // namespace hudor::python
