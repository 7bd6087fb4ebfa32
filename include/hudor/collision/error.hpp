#pragma once
// The collision module's exception: thrown where a robot model or options enter (an unknown link
// name, a degenerate table, a shape FCL cannot build), naming the field and the offending value.

#include "hudor/core/error.hpp"

namespace hudor::collision {

class CollisionError : public hudor::Error {
 public:
  using hudor::Error::Error;
};

}  // namespace hudor::collision
