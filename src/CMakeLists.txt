# bullseye_core: pure C++17 + Eigen. No ITK or VTK header may appear here;
# BULLSEYE_CORE_ONLY=ON configures without them to prove it.

set(BULLSEYE_CORE_GEOMETRY_SOURCES
  geometry/frames.cpp
  geometry/pose.cpp
  geometry/arc.cpp
  geometry/plan.cpp
  geometry/steering.cpp
  geometry/triangle_mesh.cpp
  geometry/mesh_refinement.cpp
  geometry/needle_parameters.cpp
)

set(BULLSEYE_CORE_ENV_SOURCES
  env/voxel_grid.cpp
  env/surface_point_sampler.cpp
  env/volume_ops.cpp
  env/distance_field.cpp
  env/morphology.cpp
  env/brute_force_clearance.cpp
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
  robustness/valid_insertion_surface.cpp
  robustness/robustness_metric.cpp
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
)

add_library(bullseye_core STATIC
  version.cpp
  file_output.cpp
  ${BULLSEYE_CORE_GEOMETRY_SOURCES}
  ${BULLSEYE_CORE_ENV_SOURCES}
  ${BULLSEYE_CORE_ROBUSTNESS_SOURCES}
  ${BULLSEYE_CORE_PLANNING_SOURCES}
)
add_library(bullseye::core ALIAS bullseye_core)
target_include_directories(bullseye_core PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(bullseye_core PUBLIC Eigen3::Eigen Threads::Threads)
if(nanoflann_FOUND)
  # Public define so that tests and users can tell whether KdTreeClearance exists;
  # nanoflann itself is an implementation detail (the header does not include it).
  target_link_libraries(bullseye_core PRIVATE nanoflann::nanoflann)
  target_compile_definitions(bullseye_core PUBLIC BULLSEYE_HAVE_NANOFLANN)
endif()
target_compile_definitions(bullseye_core PRIVATE
  BULLSEYE_VERSION="${PROJECT_VERSION}" BULLSEYE_GIT_COMMIT="${BULLSEYE_GIT_COMMIT}")
set_target_properties(bullseye_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
bullseye_set_warnings(bullseye_core)
