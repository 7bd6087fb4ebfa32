#pragma once
// The policy module's exception: bad schedule strings, bad configurations and refused
// checkpoints. Thrown where input enters (strings, files), never inside act() or update().

#include "hudor/core/error.hpp"

namespace hudor::policy {

/// Raised for invalid policy input: a configuration, a schedule string or a checkpoint file.
class PolicyError : public hudor::Error {
 public:
  using hudor::Error::Error;
};

}  // namespace hudor::policy
