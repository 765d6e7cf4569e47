#include "cli/versions.hpp"

#include <assimp/version.h>
#include <itkVersion.h>
#include <spdlog/version.h>
#include <vtkVersion.h>
#include <yaml-cpp/yaml.h>
#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace bullseye::cli {

namespace {
std::string dotted(int major, int minor, int patch) {
  return std::to_string(major) + "." + std::to_string(minor) + "." + std::to_string(patch);
}
}  // namespace

pipeline::LibraryVersions libraryVersions() {
  return {
      {"Eigen", dotted(EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION)},
      {"ITK", itk::Version::GetITKVersion()},
      {"VTK", vtkVersion::GetVTKVersion()},
      {"assimp",
       dotted(static_cast<int>(aiGetVersionMajor()), static_cast<int>(aiGetVersionMinor()),
              static_cast<int>(aiGetVersionPatch()))},
      {"nlohmann_json", dotted(NLOHMANN_JSON_VERSION_MAJOR, NLOHMANN_JSON_VERSION_MINOR,
                               NLOHMANN_JSON_VERSION_PATCH)},
      {"spdlog", dotted(SPDLOG_VER_MAJOR, SPDLOG_VER_MINOR, SPDLOG_VER_PATCH)},
  };
}

}  // namespace bullseye::cli
