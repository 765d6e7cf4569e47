# Warnings for project targets only; third-party headers come in as SYSTEM includes.
# BULLSEYE_WERROR makes them errors; a new build tree takes its default from the
# environment variable of the same name (.ci/run sets it to ON for every tree it
# configures: no warnings in project code).
set(_bullseye_werror_default OFF)
if("$ENV{BULLSEYE_WERROR}" STREQUAL "ON")
  set(_bullseye_werror_default ON)
endif()
option(BULLSEYE_WERROR "Treat warnings in project code as errors" ${_bullseye_werror_default})
function(bullseye_set_warnings target)
  if(BULLSEYE_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wnon-virtual-dtor
                                           -Wold-style-cast)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(${target} PRIVATE -Wshadow=local)
  else()
    target_compile_options(${target} PRIVATE -Wshadow)
  endif()
endfunction()
