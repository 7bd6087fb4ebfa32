#pragma once
// hudor::collision: distances between a robot's collision primitives (FCL), for collision-aware IK.

#include "hudor/collision/error.hpp"           // IWYU pragma: export
#include "hudor/collision/self_collision.hpp"  // IWYU pragma: export
#include "hudor/collision/shape_distance.hpp"  // IWYU pragma: export
#include "hudor/collision/table.hpp"           // IWYU pragma: export
