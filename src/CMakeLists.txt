# bullseye_core: pure C++17 + Eigen. No ITK or VTK header may appear here;
# BULLSEYE_CORE_ONLY=ON configures without them to prove it.

include(GNUInstallDirs)

set(BULLSEYE_CORE_GEOMETRY_SOURCES
  geometry/frames.cpp
  geometry/pose.cpp
  geometry/arc.cpp
  geometry/plan.cpp
  geometry/steering.cpp
  geometry/triangle_mesh.cpp
  geometry/mesh_refinement.cpp
  geometry/tube_mesh.cpp
  geometry/needle_parameters.cpp
)

set(BULLSEYE_CORE_ENV_SOURCES
  env/voxel_grid.cpp
  env/surface_point_sampler.cpp
  env/volume_ops.cpp
  env/distance_field.cpp
  env/scope_reach.cpp
  env/wall_routes.cpp
  env/wall_potential.cpp
  env/morphology.cpp
  env/lobes.cpp
  env/airway_tree.cpp
  env/airway_route.cpp
  env/structure_mask.cpp
  env/brute_force_clearance.cpp
  env/voxel_cube_clearance.cpp
  env/insertion_surface.cpp
)
# The k-d tree clearance is optional: the core must configure with Eigen alone.
find_package(nanoflann QUIET)
if(nanoflann_FOUND)
  list(APPEND BULLSEYE_CORE_ENV_SOURCES env/kdtree_clearance.cpp)
endif()
find_package(Threads REQUIRED)

set(BULLSEYE_CORE_ROBUSTNESS_SOURCES
  robustness/funnel_growth.cpp
  robustness/funnel.cpp
  robustness/landing_certificate.cpp
  robustness/heading_certificate.cpp
  robustness/insertion_plane.cpp
  robustness/valid_insertion_surface.cpp
  robustness/robustness_metric.cpp
  robustness/radius_claim.cpp
  robustness/start_region_ceiling.cpp
  robustness/union_region.cpp
  robustness/plan_evaluation.cpp
  robustness/guarantee_check.cpp
)

set(BULLSEYE_CORE_PLANNING_SOURCES
  planning/planner.cpp
  planning/node_index.cpp
  planning/backward_forest.cpp
  planning/needle_rrt.cpp
  planning/anytime_search.cpp
  planning/sampling_evaluator.cpp
  planning/region_members.cpp
  planning/start_region.cpp
  planning/path_risks.cpp
)

# The commit is taken at build time: every build re-reads HEAD, and the file changes
# (and version.cpp's object relinks) only when the commit does.
set(_git_commit_cpp "${CMAKE_CURRENT_BINARY_DIR}/generated/git_commit.cpp")
add_custom_target(bullseye_git_commit
  COMMAND "${CMAKE_COMMAND}" -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${_git_commit_cpp}
          -P "${PROJECT_SOURCE_DIR}/cmake/WriteGitCommit.cmake"
  BYPRODUCTS "${_git_commit_cpp}"
  COMMENT "Recording the git commit"
  VERBATIM)

add_library(bullseye_core STATIC
  version.cpp
  "${_git_commit_cpp}"
  file_output.cpp
  large_buffer.cpp
  parallel_for.cpp
  sha256.cpp
  ${BULLSEYE_CORE_GEOMETRY_SOURCES}
  ${BULLSEYE_CORE_ENV_SOURCES}
  ${BULLSEYE_CORE_ROBUSTNESS_SOURCES}
  ${BULLSEYE_CORE_PLANNING_SOURCES}
)
add_dependencies(bullseye_core bullseye_git_commit)
add_library(bullseye::core ALIAS bullseye_core)
# Installed, the headers are under include/bullseye/ (#include <bullseye/robustness/...>);
# they name each other from that root, so it is on the path too.
target_include_directories(bullseye_core PUBLIC
  "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>"
  "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>"
  "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/bullseye>")
target_link_libraries(bullseye_core PUBLIC Eigen3::Eigen Threads::Threads)
if(nanoflann_FOUND)
  # Public define so that tests and users can tell whether KdTreeClearance exists;
  # nanoflann itself is an implementation detail (header-only, and no installed
  # header includes it), so only its include folder is used, and the installed
  # package does not need it.
  target_include_directories(bullseye_core SYSTEM PRIVATE
    "$<TARGET_PROPERTY:nanoflann::nanoflann,INTERFACE_INCLUDE_DIRECTORIES>")
  target_compile_definitions(bullseye_core PUBLIC BULLSEYE_HAVE_NANOFLANN)
endif()
target_compile_definitions(bullseye_core PRIVATE BULLSEYE_VERSION="${PROJECT_VERSION}")
set_target_properties(bullseye_core PROPERTIES EXPORT_NAME core)
set_target_properties(bullseye_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
bullseye_set_warnings(bullseye_core)
