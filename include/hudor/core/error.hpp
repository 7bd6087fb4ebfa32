#pragma once
// The root of hudor's exceptions. Each module derives its own type from hudor::Error and throws
// it at the boundary where input enters (files, command lines, hardware), naming the file, the
// field and the offending value. Hot paths take validated input and never throw.

#include <stdexcept>
#include <string>

namespace hudor {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace hudor
