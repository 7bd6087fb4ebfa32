#pragma once
// The tracking module's exception: bad track files, masks, videos or tracker arguments.

#include "hudor/core/error.hpp"

namespace hudor::tracking {

/// Thrown where tracking input enters (files, command lines); the message names the file, the
/// field and the offending value.
class TrackingError : public hudor::Error {
 public:
  using hudor::Error::Error;
};

}  // namespace hudor::tracking
