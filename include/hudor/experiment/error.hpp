#pragma once
// The experiment stage's exception: thrown where an experiment's inputs enter (a run folder that does
// not match, an output that would overwrite one the user did not ask to replace, a demonstration or
// task the task session, the replay or the gap diagnostic cannot use), naming the file, the field
// and the value. Command-line errors are its ArgumentError (core/arguments.hpp).

#include "hudor/core/error.hpp"

namespace hudor::experiment {

class ExperimentError : public hudor::Error {
 public:
  using hudor::Error::Error;
};

}  // namespace hudor::experiment
