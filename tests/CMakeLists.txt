find_package(GTest REQUIRED)
include(GoogleTest)

# Tests never read or fill the user's environment cache: theirs is in the build tree.
set(BULLSEYE_TEST_ENVIRONMENT "XDG_CACHE_HOME=${PROJECT_BINARY_DIR}/test-output/xdg-cache")

# bullseye_add_test(NAME <target> LABELS <labels...> SOURCES <files...> LIBS <targets...>)
# Each test case becomes its own CTest test carrying the given labels, so a user can
# run a subset with `ctest -L unit` (labels: unit, integration, golden, slow).
function(bullseye_add_test)
  cmake_parse_arguments(ARG "" "NAME" "LABELS;SOURCES;LIBS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(${ARG_NAME} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}"
                                                 "${CMAKE_CURRENT_SOURCE_DIR}/pipeline")
  target_compile_definitions(${ARG_NAME} PRIVATE
    BULLSEYE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    BULLSEYE_TEST_OUTPUT_DIR="${PROJECT_BINARY_DIR}/test-output")
  bullseye_set_warnings(${ARG_NAME})
  gtest_discover_tests(${ARG_NAME}
    WORKING_DIRECTORY "${PROJECT_BINARY_DIR}"
    DISCOVERY_TIMEOUT 60)
  # Labels and environment are set on the discovered tests by a file of our own:
  # gtest_discover_tests' PROPERTIES flattens a list, so "golden;integration" made
  # "integration" a property name and dropped ENVIRONMENT. CTest reads this file
  # after the one that adds the tests (and names them in ${ARG_NAME}_TESTS).
  set(properties_file "${CMAKE_CURRENT_BINARY_DIR}/${ARG_NAME}_properties.cmake")
  file(WRITE "${properties_file}"
    "if(${ARG_NAME}_TESTS)\n"
    "  set_tests_properties(\${${ARG_NAME}_TESTS} PROPERTIES\n"
    "    LABELS \"${ARG_LABELS}\" ENVIRONMENT \"${BULLSEYE_TEST_ENVIRONMENT}\")\n"
    "endif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${properties_file}")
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
    geometry/test_mesh_refinement.cpp
    geometry/test_tube_mesh.cpp
  LIBS bullseye_core)

# src/ root: file output, the thread pool.
bullseye_add_test(NAME test_core_services LABELS unit
  SOURCES test_file_output.cpp test_parallel_for.cpp test_sha256.cpp test_large_buffer.cpp
  LIBS bullseye_core)

# --- env (pure Eigen) --------------------------------------------------------
bullseye_add_test(NAME test_env LABELS unit
  SOURCES
    env/test_volume_ops.cpp
    env/test_distance_field.cpp
    env/test_morphology.cpp
    env/test_lobes.cpp
    env/test_airway_tree.cpp
    env/test_scope_reach.cpp
    env/test_wall_potential.cpp
    env/test_surface_point_sampler.cpp
    env/test_kdtree_clearance.cpp
    env/test_voxel_cube_clearance.cpp
    env/test_insertion_surface.cpp
  LIBS bullseye_core)

# --- robustness (pure Eigen) -------------------------------------------------
bullseye_add_test(NAME test_robustness LABELS unit
  SOURCES
    robustness/test_funnel_growth.cpp
    robustness/test_funnel.cpp
    robustness/test_funnel_certificate.cpp
    robustness/test_heading_certificate.cpp
    robustness/test_scope_axis_aiming.cpp
    robustness/test_valid_surface.cpp
    robustness/test_union_region.cpp
    robustness/test_start_region_ceiling.cpp
  LIBS bullseye_core)

# --- planning (pure Eigen) ---------------------------------------------------
bullseye_add_test(NAME test_planning LABELS unit
  SOURCES
    planning/test_node_index.cpp
    planning/test_planner_contract.cpp
    planning/test_sampling_evaluator.cpp
    planning/test_path_risks.cpp
    planning/test_region_members.cpp
  LIBS bullseye_core)

# --- core boundary: no ITK or VTK header in src/ ---------------------------------
add_test(NAME core_has_no_itk_or_vtk
  COMMAND "${CMAKE_COMMAND}" -DSOURCE_DIR=${PROJECT_SOURCE_DIR}/src
          -P "${PROJECT_SOURCE_DIR}/cmake/CheckCoreIncludes.cmake")
set_tests_properties(core_has_no_itk_or_vtk PROPERTIES LABELS unit)

# --- the rooms' order: no include of a room above (docs/architecture.md) --------
add_test(NAME rooms_keep_their_order
  COMMAND "${CMAKE_COMMAND}" -DROOT=${PROJECT_SOURCE_DIR}
          -P "${PROJECT_SOURCE_DIR}/cmake/CheckRoomIncludes.cmake")
# The check itself: an upward include planted (in memory) into jobs/ must be named.
add_test(NAME rooms_check_names_an_upward_include
  COMMAND "${CMAKE_COMMAND}" -DROOT=${PROJECT_SOURCE_DIR}
          "-DPLANT=pipeline/jobs/experiment.cpp:report/render_results.hpp"
          -P "${PROJECT_SOURCE_DIR}/cmake/CheckRoomIncludes.cmake")
set_tests_properties(rooms_keep_their_order rooms_check_names_an_upward_include
                     PROPERTIES LABELS unit)
set_tests_properties(rooms_check_names_an_upward_include PROPERTIES
  PASS_REGULAR_EXPRESSION "experiment.cpp includes report/render_results.hpp: room jobs may not")

# --- one of each: pi, the palette, the insertion limits, the results format's name
add_test(NAME one_of_each_stays_one
  COMMAND "${CMAKE_COMMAND}" -DROOT=${PROJECT_SOURCE_DIR}
          -P "${PROJECT_SOURCE_DIR}/cmake/CheckOneOfEach.cmake")
# The check itself: a colour and a pi planted (in memory) into the views must be named.
add_test(NAME one_of_each_names_a_second_colour
  COMMAND "${CMAKE_COMMAND}" -DROOT=${PROJECT_SOURCE_DIR}
          "-DPLANT=render/bullseye_view.cpp:const Rgb kOrange = {1.0, 0.55, 0.0};"
          -P "${PROJECT_SOURCE_DIR}/cmake/CheckOneOfEach.cmake")
add_test(NAME one_of_each_names_a_second_pi
  COMMAND "${CMAKE_COMMAND}" -DROOT=${PROJECT_SOURCE_DIR}
          "-DPLANT=pipeline/jobs/path_report.cpp:const double half_turn = M_PI;"
          -P "${PROJECT_SOURCE_DIR}/cmake/CheckOneOfEach.cmake")
set_tests_properties(one_of_each_stays_one one_of_each_names_a_second_colour
                     one_of_each_names_a_second_pi PROPERTIES LABELS unit)
set_tests_properties(one_of_each_names_a_second_colour PROPERTIES
  PASS_REGULAR_EXPRESSION "render/bullseye_view.cpp:[0-9]+: a second colour")
set_tests_properties(one_of_each_names_a_second_pi PROPERTIES
  PASS_REGULAR_EXPRESSION "pipeline/jobs/path_report.cpp:[0-9]+: a second pi")

if(NOT BULLSEYE_CORE_ONLY)
  find_package(ZLIB REQUIRED)  # test_itk_bridge writes gzip NIfTI files byte by byte

  # --- render (VTK + EGL) ----------------------------------------------------
  bullseye_add_test(NAME test_render LABELS integration
    SOURCES render/test_offscreen.cpp
    LIBS bullseye_render)

  # --- render: golden images of the planning views (tests/golden/, scripts/update-golden)
  bullseye_add_test(NAME test_render_golden LABELS "golden;integration"
    SOURCES render/test_golden.cpp render/golden_compare.cpp
    LIBS bullseye_pipeline bullseye_render)
  bullseye_add_test(NAME test_render_results LABELS integration
    SOURCES render/test_render_results.cpp
    LIBS bullseye_pipeline bullseye_render)
  add_test(NAME cli_render_missing_result_exits_2
    COMMAND "${CMAKE_COMMAND}" "-DCOMMAND=$<TARGET_FILE:bullseye>;render;${PROJECT_BINARY_DIR}/test-output/no-such-results.json;--out;${PROJECT_BINARY_DIR}/test-output/cli-render"
            -DEXPECT_CODE=2 "-DEXPECT_TEXT=no-such-results.json"
            -P "${CMAKE_CURRENT_SOURCE_DIR}/pipeline/cli/cli_expect.cmake")
  set_tests_properties(cli_render_missing_result_exits_2 PROPERTIES LABELS integration)

  # --- pipeline and CLI -------------------------------------------------------
  add_test(NAME cli_doctor_writes_png
    COMMAND "${CMAKE_COMMAND}" -DBULLSEYE=$<TARGET_FILE:bullseye>
            "-DOUT=${PROJECT_BINARY_DIR}/test-output/doctor.png"
            -P "${CMAKE_CURRENT_SOURCE_DIR}/pipeline/cli/cli_doctor_png.cmake")
  set_tests_properties(cli_doctor_writes_png PROPERTIES LABELS integration)
  # No EGL vendor at all (glvnd finds none): one clear line and exit 1, no PNG.
  add_test(NAME cli_doctor_without_egl_is_a_clear_error
    COMMAND "${CMAKE_COMMAND}" "-DCOMMAND=${CMAKE_COMMAND};-E;env;__EGL_VENDOR_LIBRARY_FILENAMES=/nonexistent.json;$<TARGET_FILE:bullseye>;doctor;--out;${PROJECT_BINARY_DIR}/test-output/no-egl/doctor.png"
            -DEXPECT_CODE=1 "-DEXPECT_TEXT=cannot create an off-screen OpenGL context"
            -P "${CMAKE_CURRENT_SOURCE_DIR}/pipeline/cli/cli_expect.cmake")
  set_tests_properties(cli_doctor_without_egl_is_a_clear_error PROPERTIES LABELS integration)

  # --- pipeline: one test program per room (tests/pipeline/<room>/), each linked
  # against its own room's library alone, so a test needs nothing above what it tests.
  find_package(assimp REQUIRED)
  bullseye_add_test(NAME test_formats LABELS integration
    SOURCES
      pipeline/formats/test_plan_json.cpp
      pipeline/formats/test_results_document.cpp
      pipeline/formats/test_file_names.cpp
      pipeline/formats/test_staged_output.cpp
      pipeline/formats/test_exports.cpp
    LIBS bullseye_formats assimp::assimp)
  bullseye_add_test(NAME test_ingest LABELS integration
    SOURCES
      pipeline/ingest/test_case_file.cpp
      pipeline/ingest/test_image_io.cpp
      pipeline/ingest/test_phantom.cpp
      pipeline/ingest/test_environment_builder.cpp
      pipeline/ingest/test_lobe_lung.cpp
      pipeline/ingest/test_airway_tree_anatomy.cpp
      pipeline/ingest/test_airway_surface.cpp
      pipeline/ingest/test_itk_bridge.cpp
      pipeline/ingest/test_environment_cache.cpp
    LIBS bullseye_ingest ZLIB::ZLIB)
  bullseye_add_test(NAME test_planning_job LABELS integration
    SOURCES pipeline/jobs/test_planning_job.cpp pipeline/jobs/test_plan_options.cpp
    LIBS bullseye_jobs)
  bullseye_add_test(NAME test_experiment LABELS integration
    SOURCES pipeline/jobs/test_experiment.cpp pipeline/jobs/test_experiment_parts.cpp
    LIBS bullseye_jobs)
  bullseye_add_test(NAME test_medrad_planning LABELS "integration;slow"
    SOURCES pipeline/jobs/test_medrad_planning.cpp
    LIBS bullseye_jobs)
  bullseye_add_test(NAME test_outputs LABELS integration
    SOURCES pipeline/outputs/test_case_outputs.cpp
    LIBS bullseye_outputs)
  bullseye_add_test(NAME test_report LABELS integration
    SOURCES pipeline/report/test_report.cpp
    LIBS bullseye_report)
  bullseye_add_test(NAME test_scene_3d LABELS unit
    SOURCES pipeline/report/test_scene_3d.cpp
    LIBS bullseye_report)
  bullseye_add_test(NAME test_report_browser LABELS integration
    SOURCES pipeline/report/test_report_browser.cpp
    LIBS bullseye_report)
  add_test(NAME cli_demo_writes_report_and_exports
    COMMAND sh -c "rm -rf \"$2\" && \"$1\" demo --out \"$2\" --budget 1 --image-size 256 > \"$2.path\" && grep -q \"$2/report.html\" \"$2.path\" && grep -q 'For research use only' \"$2/report.html\" && test -f \"$2/exports/airway.ply\""
            sh $<TARGET_FILE:bullseye> "${PROJECT_BINARY_DIR}/test-output/cli-demo")
  set_tests_properties(cli_demo_writes_report_and_exports PROPERTIES LABELS integration)
  # verify checks U(alpha) and R(alpha) too: recomputed, and witnesses from headings
  # within alpha of the certified one at sampled points (issue 18).
  add_test(NAME cli_plan_then_verify_heading_errors
    COMMAND sh -c "rm -rf \"$2\" && \"$1\" phantom --out \"$2/case\" > /dev/null && \"$1\" plan \"$2/case/case.yaml\" --out \"$2/out\" --budget 1 --iterations 3000 > /dev/null && \"$1\" verify \"$2/out/results.json\" --samples 60 --rim-samples 20 --monte-carlo --monte-carlo-headings 4 > \"$2/verify.txt\" && grep -q 'R(2 deg) .* 80 of 80 sampled points of U(alpha) have a witness from every heading' \"$2/verify.txt\" && grep -q 'R(5 deg)' \"$2/verify.txt\" && grep -q 'Monte-Carlo R(5 deg) .* mm, area .* certified R' \"$2/verify.txt\""
            sh $<TARGET_FILE:bullseye> "${PROJECT_BINARY_DIR}/test-output/cli-verify-heading")
  set_tests_properties(cli_plan_then_verify_heading_errors PROPERTIES LABELS integration TIMEOUT 300)
  # verify checks the circle of R itself (issue 31).
  add_test(NAME cli_verify_circle
    COMMAND sh "${CMAKE_CURRENT_SOURCE_DIR}/pipeline/cli/cli_verify_circle.sh"
            $<TARGET_FILE:bullseye> "${PROJECT_BINARY_DIR}/test-output/cli-verify-circle")
  set_tests_properties(cli_verify_circle PROPERTIES LABELS integration TIMEOUT 300
                       ENVIRONMENT "${BULLSEYE_TEST_ENVIRONMENT}")
  bullseye_add_test(NAME test_ingest_medrad LABELS "integration;slow"
    SOURCES pipeline/ingest/test_medrad.cpp
    LIBS bullseye_ingest)
  add_test(NAME cli_inspect_bad_case_exits_2
    COMMAND "${CMAKE_COMMAND}" "-DCOMMAND=$<TARGET_FILE:bullseye>;inspect;${CMAKE_CURRENT_SOURCE_DIR}/pipeline/cli/data/typo-case.yaml"
            -DEXPECT_CODE=2 "-DEXPECT_TEXT=unknown key 'segmentaions' (did you mean 'segmentations'?)"
            -P "${CMAKE_CURRENT_SOURCE_DIR}/pipeline/cli/cli_expect.cmake")
  add_test(NAME cli_inspect_missing_case_exits_2
    COMMAND "${CMAKE_COMMAND}" "-DCOMMAND=$<TARGET_FILE:bullseye>;inspect;${PROJECT_BINARY_DIR}/test-output/no-such-case.yaml"
            -DEXPECT_CODE=2 "-DEXPECT_TEXT=no-such-case.yaml: case file not found"
            -P "${CMAKE_CURRENT_SOURCE_DIR}/pipeline/cli/cli_expect.cmake")
  add_test(NAME cli_output_policy
    COMMAND sh "${CMAKE_CURRENT_SOURCE_DIR}/pipeline/cli/cli_output_policy.sh"
            $<TARGET_FILE:bullseye> "${PROJECT_BINARY_DIR}/test-output/cli-output-policy")
  set_tests_properties(cli_output_policy PROPERTIES LABELS integration TIMEOUT 300)
  if(NOT BULLSEYE_SANITIZE)  # a preloaded library cannot come before the ASan runtime
    add_library(enospc_preload MODULE support/enospc_preload.cpp)
    target_link_libraries(enospc_preload PRIVATE ${CMAKE_DL_LIBS})
    bullseye_set_warnings(enospc_preload)
    add_test(NAME cli_disk_faults
      COMMAND sh "${CMAKE_CURRENT_SOURCE_DIR}/pipeline/cli/cli_disk_faults.sh"
              $<TARGET_FILE:bullseye> $<TARGET_FILE:enospc_preload>
              "${PROJECT_BINARY_DIR}/test-output/cli-disk-faults")
    set_tests_properties(cli_disk_faults PROPERTIES LABELS integration TIMEOUT 600)
  endif()
  set(_phantom_cli_dir "${PROJECT_BINARY_DIR}/test-output/cli-phantom")
  add_test(NAME cli_phantom_refuses_foreign_folder_without_leftovers
    COMMAND "${CMAKE_COMMAND}" "-DCOMMAND=$<TARGET_FILE:bullseye>;phantom;--out;${_phantom_cli_dir}/not-a-phantom;--no-dicom"
            -DEXPECT_CODE=2 "-DEXPECT_TEXT=holds files bullseye did not write" "-DSETUP_DIR=${_phantom_cli_dir}"
            "-DCHECK_DIR=${_phantom_cli_dir}"
            -P "${CMAKE_CURRENT_SOURCE_DIR}/pipeline/cli/cli_expect.cmake")
  add_test(NAME cli_phantom_then_inspect
    COMMAND sh -c "\"$1\" phantom --out \"$2\" --seed 3 --no-dicom && \"$1\" inspect --json \"$2/case.yaml\" > \"$2.json\""
            sh $<TARGET_FILE:bullseye> "${PROJECT_BINARY_DIR}/test-output/cli-phantom-seed3")
  set_tests_properties(cli_inspect_bad_case_exits_2 cli_inspect_missing_case_exits_2
    cli_phantom_refuses_foreign_folder_without_leftovers cli_phantom_then_inspect PROPERTIES LABELS integration)

  add_test(NAME cli_environment_cache
    COMMAND sh "${CMAKE_CURRENT_SOURCE_DIR}/pipeline/cli/cli_environment_cache.sh"
            $<TARGET_FILE:bullseye> "${PROJECT_BINARY_DIR}/test-output/cli-environment-cache")
  set_tests_properties(cli_environment_cache PROPERTIES LABELS integration)

  add_test(NAME cli_experiment_shards
    COMMAND sh "${CMAKE_CURRENT_SOURCE_DIR}/pipeline/cli/cli_experiment_shards.sh"
            $<TARGET_FILE:bullseye> "${PROJECT_BINARY_DIR}/test-output/cli-experiment-shards")
  set_tests_properties(cli_experiment_shards PROPERTIES LABELS integration)

  # The cohort workflow needs snakemake (scripts/install-deps installs it); without it
  # the test is registered and fails, so a missing tool is never a silent pass.
  add_test(NAME workflow_cohort
    COMMAND sh "${CMAKE_CURRENT_SOURCE_DIR}/workflow/cohort_workflow.sh"
            $<TARGET_FILE:bullseye> "${PROJECT_SOURCE_DIR}" "${PROJECT_BINARY_DIR}/test-output/workflow-cohort")
  set_tests_properties(workflow_cohort PROPERTIES LABELS integration)

  # --- install tree: find_package(bullseye) from an outside project, the command from
  # any folder (tests/install/). Not under the sanitizers: the outside project is not.
  if(NOT BULLSEYE_SANITIZE)
    add_test(NAME install_tree_serves_an_outside_project
      COMMAND sh "${CMAKE_CURRENT_SOURCE_DIR}/install/check_install.sh" "${PROJECT_BINARY_DIR}"
              "${PROJECT_SOURCE_DIR}" "${PROJECT_BINARY_DIR}/test-output/install-tree")
    set_tests_properties(install_tree_serves_an_outside_project PROPERTIES LABELS integration)
  endif()
endif()

# The same for the tests that run the command (add_test above).
get_property(_bullseye_command_tests DIRECTORY PROPERTY TESTS)
foreach(_test IN LISTS _bullseye_command_tests)
  set_property(TEST ${_test} APPEND PROPERTY ENVIRONMENT "${BULLSEYE_TEST_ENVIRONMENT}")
endforeach()
