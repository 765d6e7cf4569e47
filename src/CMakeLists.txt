# bullseye_core: pure C++17 + Eigen. No ITK or VTK header may appear here;
# BULLSEYE_CORE_ONLY=ON configures without them to prove it.

set(BULLSEYE_CORE_GEOMETRY_SOURCES
  geometry/frames.cpp
  geometry/pose.cpp
  geometry/arc.cpp
  geometry/plan.cpp
  geometry/steering.cpp
  geometry/triangle_mesh.cpp
  geometry/needle_parameters.cpp
)

set(BULLSEYE_CORE_ENV_SOURCES
)

set(BULLSEYE_CORE_ROBUSTNESS_SOURCES
)

set(BULLSEYE_CORE_PLANNING_SOURCES
)

add_library(bullseye_core STATIC
  version.cpp
  ${BULLSEYE_CORE_GEOMETRY_SOURCES}
  ${BULLSEYE_CORE_ENV_SOURCES}
  ${BULLSEYE_CORE_ROBUSTNESS_SOURCES}
  ${BULLSEYE_CORE_PLANNING_SOURCES}
)
add_library(bullseye::core ALIAS bullseye_core)
target_include_directories(bullseye_core PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(bullseye_core PUBLIC Eigen3::Eigen)
target_compile_definitions(bullseye_core PRIVATE
  BULLSEYE_VERSION="${PROJECT_VERSION}" BULLSEYE_GIT_COMMIT="${BULLSEYE_GIT_COMMIT}")
set_target_properties(bullseye_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
bullseye_set_warnings(bullseye_core)
