#pragma once
// The pipeline module's exception: thrown where a run's inputs enter (options, files, a mask that
// finds no object, a checkpoint that belongs to another run), naming the field and the value.

#include "hudor/core/error.hpp"

namespace hudor::pipeline {

class PipelineError : public hudor::Error {
 public:
  using hudor::Error::Error;
};

}  // namespace hudor::pipeline
