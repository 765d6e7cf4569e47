# Run at build time (a custom target), not at configure time: writes OUTPUT, a C++
# file defining bullseye::detail::kGitCommit, with the commit of SOURCE_DIR's HEAD
# ("+dirty" when tracked files differ from it; "unknown" outside a git checkout).
# The file is rewritten only when the text changes, so an unchanged commit costs no
# recompilation.
execute_process(COMMAND git rev-parse --short=12 HEAD
                WORKING_DIRECTORY "${SOURCE_DIR}"
                OUTPUT_VARIABLE commit OUTPUT_STRIP_TRAILING_WHITESPACE
                RESULT_VARIABLE rev_parse_result ERROR_QUIET)
if(NOT rev_parse_result EQUAL 0 OR NOT commit)
  set(commit "unknown")
else()
  execute_process(COMMAND git diff --quiet HEAD --
                  WORKING_DIRECTORY "${SOURCE_DIR}"
                  RESULT_VARIABLE diff_result ERROR_QUIET)
  if(NOT diff_result EQUAL 0)
    string(APPEND commit "+dirty")
  endif()
endif()
set(text "// Generated at build time by cmake/WriteGitCommit.cmake: do not edit.\nnamespace bullseye::detail {\nextern const char* const kGitCommit;\nconst char* const kGitCommit = \"${commit}\";\n}  // namespace bullseye::detail\n")
set(old "")
if(EXISTS "${OUTPUT}")
  file(READ "${OUTPUT}" old)
endif()
if(NOT old STREQUAL text)
  file(WRITE "${OUTPUT}" "${text}")
endif()
