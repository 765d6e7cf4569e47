# Fails when a routine or constant the project keeps once is written again
# (docs/architecture.md, "One of each"), naming the file and the line:
#   pi           M_PI or a literal 3.14159... outside src/geometry/angles.hpp
#   colours      a literal colour (three numbers in braces, one with a fraction)
#                outside src/palette.hpp
#   insertion    a second declaration of the insertion-angle limits outside
#                src/env/insertion_limits.hpp
#   results      the results format's name outside its one reader's header
# Run as `cmake -DROOT=<source dir> -P CheckOneOfEach.cmake`; -DPLANT="<file>:<line>"
# adds one line to that file, in memory (a self-test of the check).

cmake_minimum_required(VERSION 3.16)

# rule name, the file that may hold it, the pattern
set(rules
  "pi|src/geometry/angles.hpp|M_PI|3\\.14159"
  "colour|src/palette.hpp|{ ?-?[0-9]*\\.[0-9]*[1-9][0-9]*f?, ?-?[0-9.]+f?, ?-?[0-9.]+f? ?}|{ ?-?[0-9.]+f?, ?-?[0-9]*\\.[0-9]*[1-9][0-9]*f?, ?-?[0-9.]+f? ?}|{ ?-?[0-9.]+f?, ?-?[0-9.]+f?, ?-?[0-9]*\\.[0-9]*[1-9][0-9]*f? ?}"
  "insertion limit|src/env/insertion_limits.hpp|double (max_insertion_angle_deg|aiming_max_angle_deg)"
  "results format name|pipeline/formats/results_document.hpp|\"bullseye-results/[0-9]+\"")

if(PLANT)
  string(FIND "${PLANT}" ":" colon)
  string(SUBSTRING "${PLANT}" 0 ${colon} plant_file)
  math(EXPR after "${colon} + 1")
  string(SUBSTRING "${PLANT}" ${after} -1 plant_line)
endif()

file(GLOB_RECURSE sources RELATIVE "${ROOT}"
     "${ROOT}/src/*.hpp" "${ROOT}/src/*.cpp" "${ROOT}/render/*.hpp" "${ROOT}/render/*.cpp"
     "${ROOT}/pipeline/*.hpp" "${ROOT}/pipeline/*.cpp")
list(SORT sources)
set(problems "")
foreach(relative IN LISTS sources)
  file(STRINGS "${ROOT}/${relative}" lines)
  if(PLANT AND relative STREQUAL plant_file)
    list(APPEND lines "${plant_line}")
  endif()
  set(number 0)
  foreach(line IN LISTS lines)
    math(EXPR number "${number} + 1")
    string(REGEX REPLACE "//.*$" "" code "${line}")  # comments may say anything
    foreach(rule IN LISTS rules)
      string(FIND "${rule}" "|" first)
      string(SUBSTRING "${rule}" 0 ${first} name)
      math(EXPR rest "${first} + 1")
      string(SUBSTRING "${rule}" ${rest} -1 rule_rest)
      string(FIND "${rule_rest}" "|" second)
      string(SUBSTRING "${rule_rest}" 0 ${second} home)
      math(EXPR rest "${second} + 1")
      string(SUBSTRING "${rule_rest}" ${rest} -1 pattern)
      if(NOT relative STREQUAL home AND code MATCHES "${pattern}")
        string(APPEND problems "${relative}:${number}: a second ${name} (keep it in ${home}): ${line}\n")
      endif()
    endforeach()
  endforeach()
endforeach()
if(problems)
  message(FATAL_ERROR "one of each, written again:\n${problems}")
endif()
list(LENGTH sources count)
message(STATUS "one of each: ${count} files checked")
