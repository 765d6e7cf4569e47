# ingest: reading and checking the inputs (case files, images through ITK, meshes)
# and building the planning environment. The only room that sees ITK.
bullseye_pipeline_room(bullseye_ingest
  itk_bridge.cpp
  compressed_stream.cpp
  image_completeness.cpp
  seg_nrrd_header.cpp
  image_io.cpp
  case_file.cpp
  lobe_maps.cpp
  stage_stats.cpp
  resample.cpp
  surface_tools.cpp
  airway_surface.cpp
  targets.cpp
  cache_codec.cpp
  environment_cache.cpp
  environment_builder.cpp
  phantom.cpp
  inspect_report.cpp
)
target_include_directories(bullseye_ingest SYSTEM PRIVATE ${ITK_INCLUDE_DIRS})
target_link_libraries(bullseye_ingest
  PUBLIC bullseye_core bullseye_formats
  PRIVATE ${ITK_LIBRARIES} ${VTK_LIBRARIES} yaml-cpp ZLIB::ZLIB
          PkgConfig::LIBDEFLATE)
# The Med-RAD data lies beside the checkout (../shared/data); case files may name it.
target_compile_definitions(bullseye_ingest PRIVATE BULLSEYE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
