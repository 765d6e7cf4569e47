# formats: the files bullseye reads and writes (plan, results, meshes, exports), the
# planning options' one declaration, and the one output-folder policy.
# versions.cpp asks ITK and VTK for their version numbers only; no ITK or VTK type
# appears here.
bullseye_pipeline_room(bullseye_formats
  staged_output.cpp
  file_names.cpp
  plan_options.cpp
  plan_json.cpp
  versions.cpp
  result_json.cpp
  results_document.cpp
  mesh_io.cpp
  exports.cpp
  exports_meshes.cpp
)
target_include_directories(bullseye_formats SYSTEM PRIVATE ${ITK_INCLUDE_DIRS})
target_link_libraries(bullseye_formats
  PUBLIC bullseye_core nlohmann_json::nlohmann_json
  PRIVATE ITKCommon VTK::CommonCore assimp::assimp yaml-cpp spdlog::spdlog)
