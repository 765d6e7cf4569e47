cmake_minimum_required(VERSION 3.18)

# C is enabled because Debian's VTK config pulls in an MPI target that needs it.
project(bullseye VERSION 0.1.0 DESCRIPTION "Robust start positions for steerable-needle lung biopsy"
        LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BULLSEYE_CORE_ONLY "Build and test only bullseye_core (needs Eigen alone)" OFF)
option(BULLSEYE_BUILD_TESTS "Build the GoogleTest suites" ON)
option(BULLSEYE_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(BULLSEYE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(BULLSEYE_FUZZ "Build the libFuzzer harnesses of the input parsers (clang; core and parsers only)" OFF)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(BullseyeWarnings)
include(BullseyeCompilerCache)

if(BULLSEYE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "BULLSEYE_FUZZ needs clang (CXX=clang++): libFuzzer")
  endif()
  # The parsers are built on their own: no ITK, VTK, renderer or tests.
  set(BULLSEYE_CORE_ONLY ON CACHE BOOL "" FORCE)
  set(BULLSEYE_BUILD_TESTS OFF CACHE BOOL "" FORCE)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(BULLSEYE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

add_subdirectory(src)

if(NOT BULLSEYE_CORE_ONLY)
  add_subdirectory(render)
  add_subdirectory(pipeline)
endif()

if(BULLSEYE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
add_subdirectory(fuzz)

include(BullseyeInstall)

if(BULLSEYE_BUILD_BENCHMARKS AND NOT BULLSEYE_CORE_ONLY)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  endif()
endif()
