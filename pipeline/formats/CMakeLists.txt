# formats: the files bullseye reads and writes (plan, results, meshes, exports), the
# planning options' one declaration, and the one output-folder policy.
bullseye_pipeline_room(bullseye_formats
  staged_output.cpp
  file_names.cpp
  plan_options.cpp
  plan_json.cpp
  result_json.cpp
  results_document.cpp
  mesh_io.cpp
  exports.cpp
  exports_meshes.cpp
)
target_link_libraries(bullseye_formats
  PUBLIC bullseye_core nlohmann_json::nlohmann_json
  PRIVATE assimp::assimp)
