#pragma once
// The retargeting module's exception: thrown where demonstration data, calibrations or options
// enter (files, command lines), naming the file, the field and the offending value.

#include "hudor/core/error.hpp"

namespace hudor::retarget {

class RetargetError : public hudor::Error {
 public:
  using hudor::Error::Error;
};

}  // namespace hudor::retarget
