find_package(GTest REQUIRED)
include(GoogleTest)

# bullseye_add_test(NAME <target> LABELS <labels...> SOURCES <files...> LIBS <targets...>)
# Each test case becomes its own CTest test carrying the given labels, so a user can
# run a subset with `ctest -L unit` (labels: unit, integration, golden, slow).
function(bullseye_add_test)
  cmake_parse_arguments(ARG "" "NAME" "LABELS;SOURCES;LIBS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(${ARG_NAME} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  target_compile_definitions(${ARG_NAME} PRIVATE
    BULLSEYE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    BULLSEYE_TEST_OUTPUT_DIR="${PROJECT_BINARY_DIR}/test-output")
  bullseye_set_warnings(${ARG_NAME})
  gtest_discover_tests(${ARG_NAME}
    WORKING_DIRECTORY "${PROJECT_BINARY_DIR}"
    PROPERTIES LABELS "${ARG_LABELS}"
    DISCOVERY_TIMEOUT 60)
endfunction()

# --- core (pure Eigen) -------------------------------------------------------
bullseye_add_test(NAME test_geometry LABELS unit
  SOURCES
    geometry/test_frames.cpp
    geometry/test_pose.cpp
    geometry/test_arc.cpp
    geometry/test_plan.cpp
    geometry/test_steering.cpp
    geometry/test_triangle_mesh.cpp
  LIBS bullseye_core)

# --- env (pure Eigen) --------------------------------------------------------
bullseye_add_test(NAME test_env LABELS unit
  SOURCES
    env/test_volume_ops.cpp
    env/test_distance_field.cpp
    env/test_kdtree_clearance.cpp
    env/test_insertion_surface.cpp
  LIBS bullseye_core)

# --- robustness (pure Eigen) -------------------------------------------------
bullseye_add_test(NAME test_robustness LABELS unit
  SOURCES
    robustness/test_funnel_growth.cpp
    robustness/test_funnel.cpp
    robustness/test_valid_surface.cpp
  LIBS bullseye_core)

# --- planning (pure Eigen) ---------------------------------------------------
bullseye_add_test(NAME test_planning LABELS unit
  SOURCES
    planning/test_node_index.cpp
    planning/test_planner_contract.cpp
    planning/test_sampling_evaluator.cpp
  LIBS bullseye_core)

# --- core boundary: no ITK or VTK header in src/ ---------------------------------
add_test(NAME core_has_no_itk_or_vtk
  COMMAND "${CMAKE_COMMAND}" -DSOURCE_DIR=${PROJECT_SOURCE_DIR}/src
          -P "${PROJECT_SOURCE_DIR}/cmake/CheckCoreIncludes.cmake")
set_tests_properties(core_has_no_itk_or_vtk PROPERTIES LABELS unit)

if(NOT BULLSEYE_CORE_ONLY)
  # --- render (VTK + EGL) ----------------------------------------------------
  bullseye_add_test(NAME test_render LABELS integration
    SOURCES render/test_offscreen.cpp
    LIBS bullseye_render)

  # --- pipeline and CLI -------------------------------------------------------
  add_test(NAME cli_doctor_writes_png
    COMMAND "${CMAKE_COMMAND}" -E env --unset=DISPLAY
            $<TARGET_FILE:bullseye> doctor --out "${PROJECT_BINARY_DIR}/test-output/doctor.png")
  set_tests_properties(cli_doctor_writes_png PROPERTIES LABELS integration)
endif()
