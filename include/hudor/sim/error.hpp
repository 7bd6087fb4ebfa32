#pragma once
// The simulation module's exception: a model that does not compile, a missing file, a bad option.

#include "hudor/core/error.hpp"

namespace hudor::sim {

class SimError : public hudor::Error {
 public:
  using hudor::Error::Error;
};

}  // namespace hudor::sim
