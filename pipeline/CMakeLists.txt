# bullseye_pipeline: case files, ITK ingest, meshes, results, reports, and the CLI.
# ITK types never leave the ingest files.

find_package(ITK 5.2 REQUIRED COMPONENTS
  ITKCommon ITKIOImageBase ITKIONIFTI ITKIONRRD ITKIOMeta ITKIOGDCM)
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel FiltersCore FiltersGeneral)
find_package(assimp REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_path(KAINJOW_MUSTACHE_INCLUDE_DIR kainjow/mustache.hpp REQUIRED)

add_library(bullseye_pipeline STATIC
  versions.cpp
  itk_bridge.cpp
  image_io.cpp
  case_file.cpp
  stage_stats.cpp
  resample.cpp
  surface_tools.cpp
  airway_surface.cpp
  mesh_io.cpp
  targets.cpp
  environment_builder.cpp
  phantom.cpp
  inspect_report.cpp
  staged_output.cpp
  plan_json.cpp
  result_json.cpp
  planning_job.cpp
)
add_library(bullseye::pipeline ALIAS bullseye_pipeline)
target_include_directories(bullseye_pipeline PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_include_directories(bullseye_pipeline SYSTEM PRIVATE ${ITK_INCLUDE_DIRS}
                                                            "${KAINJOW_MUSTACHE_INCLUDE_DIR}")
target_link_libraries(bullseye_pipeline
  PUBLIC bullseye_core nlohmann_json::nlohmann_json
  PRIVATE ${ITK_LIBRARIES} ${VTK_LIBRARIES} assimp::assimp yaml-cpp spdlog::spdlog)
target_compile_definitions(bullseye_pipeline PRIVATE BULLSEYE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
bullseye_set_warnings(bullseye_pipeline)

add_executable(bullseye
  cli/main.cpp
  cli/command_doctor.cpp
  cli/command_phantom.cpp
  cli/command_inspect.cpp
  cli/command_plan.cpp
  cli/command_evaluate.cpp
  cli/command_verify.cpp
)
target_link_libraries(bullseye PRIVATE bullseye_pipeline bullseye_render CLI11::CLI11 spdlog::spdlog)
bullseye_set_warnings(bullseye)
