#pragma once
// Turns a validated URDF into the text of a self-contained C++ header with a RobotModel type.

#include <string>
#include <vector>

#include "urdf_model.hpp"

namespace hudor::codegen {

struct GenerateOptions {
  std::string class_name;                 // e.g. JacoAllegro
  std::string name_space = "hudor::robots";
  std::vector<std::string> tips;          // tip links, in the order of the model's tips
  std::string root;                       // empty: the URDF's root link
  bool collision = true;                  // false: emit no collision shapes (--no-collision)
};

/// The header text; throws CodegenError (one line) for a model it cannot represent correctly.
std::string generate_header(const UrdfModel& urdf, const GenerateOptions& options);

}  // namespace hudor::codegen
