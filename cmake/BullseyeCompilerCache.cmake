# Compiles through ccache when it is installed (BULLSEYE_CCACHE, default ON), so that a
# second build of the same sources — another build tree, or a fresh clone of the same
# commit in another folder, as CI makes — reuses the object files instead of compiling
# them again. base_dir makes the paths inside this source tree relative before hashing,
# and hash_dir off leaves the build folder out of the hash; the cost is that debug
# information of a cache hit names the folder of the build that first compiled it.
# A launcher set by the user (CMAKE_CXX_COMPILER_LAUNCHER) is kept as it is.
option(BULLSEYE_CCACHE "Compile through ccache when it is installed" ON)
if(BULLSEYE_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  find_program(BULLSEYE_CCACHE_PROGRAM ccache)
  if(BULLSEYE_CCACHE_PROGRAM)
    set(_bullseye_launcher "${CMAKE_COMMAND}" -E env "CCACHE_BASEDIR=${PROJECT_SOURCE_DIR}"
                           CCACHE_NOHASHDIR=1 "${BULLSEYE_CCACHE_PROGRAM}")
    set(CMAKE_C_COMPILER_LAUNCHER ${_bullseye_launcher})
    set(CMAKE_CXX_COMPILER_LAUNCHER ${_bullseye_launcher})
    message(STATUS "bullseye: compiling through ${BULLSEYE_CCACHE_PROGRAM} (base_dir ${PROJECT_SOURCE_DIR})")
  endif()
endif()
