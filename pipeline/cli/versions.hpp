#pragma once

#include "formats/result_json.hpp"

namespace bullseye::cli {

// Name and version of each library bullseye was built against (ITK, VTK, Eigen,
// assimp, ...), for `bullseye doctor` and every result file the commands write. Here,
// in the command, so that the rooms below it link none of these libraries for it.
pipeline::LibraryVersions libraryVersions();

}  // namespace bullseye::cli
