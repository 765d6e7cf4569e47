# Run at build time (a custom target), not at configure time: writes OUTPUT, a C++
# file defining bullseye::detail::kGitCommit, with the commit of SOURCE_DIR's HEAD
# ("+dirty.HASH" when tracked files differ from it, HASH of the difference; "unknown" outside a git checkout).
# The file is rewritten only when the text changes, so an unchanged commit costs no
# recompilation.
execute_process(COMMAND git rev-parse --short=12 HEAD
                WORKING_DIRECTORY "${SOURCE_DIR}"
                OUTPUT_VARIABLE commit OUTPUT_STRIP_TRAILING_WHITESPACE
                RESULT_VARIABLE rev_parse_result ERROR_QUIET)
if(NOT rev_parse_result EQUAL 0 OR NOT commit)
  set(commit "unknown")
else()
  execute_process(COMMAND git diff HEAD --
                  WORKING_DIRECTORY "${SOURCE_DIR}"
                  OUTPUT_VARIABLE diff ERROR_QUIET)
  if(NOT diff STREQUAL "")
    # Which changes: two different dirty trees must not pass for the same code (the
    # environment cache keys on the commit).
    string(SHA256 diff_hash "${diff}")
    string(SUBSTRING "${diff_hash}" 0 8 diff_hash)
    string(APPEND commit "+dirty.${diff_hash}")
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
