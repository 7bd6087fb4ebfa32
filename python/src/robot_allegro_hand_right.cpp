// hudor.kinematics.AllegroHandRight: the generated model robots/allegro_hand_right.hpp bound by hudor::python::bind_robot.

#include "bindings.hpp"
#include "hudor/python/robot.hpp"
#include "hudor/robots/hand_traits.hpp"
#include "hudor/robots/allegro_hand_right.hpp"

namespace hudor::python {

void bind_allegro_hand_right(py::module_& kinematics) { bind_robot<robots::AllegroHandRight>(kinematics, "AllegroHandRight"); }

}  // namespace hudor::python
