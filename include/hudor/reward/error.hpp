#pragma once
// The reward module's exception: inputs that cannot give a reward (empty or mismatched tracks,
// too few visible points, bad options), named with the field and the value.

#include "hudor/core/error.hpp"

namespace hudor::reward {

/// Thrown by the checked entry points of hudor::reward; the hot paths return a status instead.
class RewardError : public hudor::Error {
 public:
  using hudor::Error::Error;
};

}  // namespace hudor::reward
