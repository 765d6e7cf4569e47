#pragma once

#include <string>
#include <utility>
#include <vector>

namespace bullseye::pipeline {

// Name and version of each library the pipeline was built against (ITK, VTK,
// Eigen, assimp, ...), for `bullseye doctor` and every result file.
std::vector<std::pair<std::string, std::string>> libraryVersions();

}  // namespace bullseye::pipeline
