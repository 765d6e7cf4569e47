# The parsers of untrusted input, fuzzed with libFuzzer (BULLSEYE_FUZZ, clang; the
# parsers are built on their own, without ITK or VTK) or, in every build with tests,
# replayed over the seed corpus and the regression inputs in fuzz/corpus/.
set(BULLSEYE_FUZZ_TARGETS case_file plan_json results_json seg_header)

if(BULLSEYE_FUZZ)
  find_package(yaml-cpp REQUIRED)
  find_package(nlohmann_json 3.10 REQUIRED)
  add_library(bullseye_input_parsers STATIC
    ../pipeline/ingest/case_file.cpp
    ../pipeline/formats/plan_json.cpp
    ../pipeline/formats/plan_options.cpp
    ../pipeline/formats/results_document.cpp
    ../pipeline/formats/staged_output.cpp
    ../pipeline/ingest/seg_nrrd_header.cpp
  )
  target_include_directories(bullseye_input_parsers PUBLIC "${PROJECT_SOURCE_DIR}/pipeline")
  target_link_libraries(bullseye_input_parsers PUBLIC bullseye_core nlohmann_json::nlohmann_json
                                               PRIVATE yaml-cpp)
  foreach(name IN LISTS BULLSEYE_FUZZ_TARGETS)
    add_executable(fuzz_${name} fuzz_${name}.cpp)
    target_link_libraries(fuzz_${name} PRIVATE bullseye_input_parsers)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  endforeach()
elseif(BULLSEYE_BUILD_TESTS AND NOT BULLSEYE_CORE_ONLY)
  foreach(name IN LISTS BULLSEYE_FUZZ_TARGETS)
    add_executable(replay_${name} fuzz_${name}.cpp replay_main.cpp)
    target_link_libraries(replay_${name} PRIVATE bullseye_pipeline)
    bullseye_set_warnings(replay_${name})
    add_test(NAME fuzz_corpus_${name}
             COMMAND replay_${name} "${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}")
    set_tests_properties(fuzz_corpus_${name} PROPERTIES LABELS unit)
  endforeach()
endif()
