# The pipeline, from case files to reports, in rooms (docs/architecture.md). Each room
# is one static library; dependencies point down this list and never up:
#   cli (the bullseye command) -> outputs -> jobs, report -> ingest -> formats -> bullseye_core
# (jobs and report are side by side: neither includes the other). tests/ checks the
# order of every #include (cmake/CheckRoomIncludes.cmake).
# ITK types never leave ingest/; VTK rendering stays behind bullseye_render.

find_package(ITK 5.2 REQUIRED COMPONENTS
  ITKCommon ITKIOImageBase ITKIONIFTI ITKIONRRD ITKIOMeta ITKIOGDCM)
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel FiltersCore FiltersGeneral)
find_package(assimp REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(ZLIB REQUIRED)
# libdeflate: whole-buffer gzip decoding, 10-30x faster than zlib on label maps.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)
find_path(KAINJOW_MUSTACHE_INCLUDE_DIR kainjow/mustache.hpp REQUIRED)

# Every room's headers are named from here: #include "ingest/case_file.hpp".
function(bullseye_pipeline_room target)
  add_library(${target} STATIC ${ARGN})
  target_include_directories(${target} PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/..")
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  bullseye_set_warnings(${target})
endfunction()

add_subdirectory(formats)
add_subdirectory(ingest)
add_subdirectory(report)
add_subdirectory(jobs)
add_subdirectory(outputs)

# Everything the CLI, the tests and the benchmarks may use, as one name.
add_library(bullseye_pipeline INTERFACE)
target_link_libraries(bullseye_pipeline INTERFACE bullseye_outputs bullseye_jobs bullseye_report
                                                  bullseye_ingest bullseye_formats)
add_library(bullseye::pipeline ALIAS bullseye_pipeline)

add_subdirectory(cli)
