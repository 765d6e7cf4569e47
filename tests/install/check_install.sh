#!/bin/sh
# Installs the build tree into a fresh prefix, builds an outside project against it
# with find_package(bullseye), runs it, and runs the installed command from another
# folder. Usage: check_install.sh BUILD_DIR SOURCE_DIR WORK_DIR
set -eu
build=$1
source=$2
work=$3
rm -rf "$work"
mkdir -p "$work"
prefix="$work/prefix"
cmake --install "$build" --prefix "$prefix" > "$work/install.log"

for f in lib/libbullseye_core.a include/bullseye/robustness/plan_evaluation.hpp \
         lib/cmake/bullseye/bullseyeConfig.cmake lib/cmake/bullseye/bullseyeConfigVersion.cmake \
         bin/bullseye; do
  test -e "$prefix/$f" || { echo "not installed: $f" >&2; exit 1; }
done
# Build-tree paths must not leak into the installed package.
if grep -q "$source/src" "$prefix/lib/cmake/bullseye/"*.cmake; then
  echo "the installed package names the source tree" >&2
  exit 1
fi

cmake -S "$source/tests/install/consumer" -B "$work/consumer" -DCMAKE_PREFIX_PATH="$prefix" \
      -DCMAKE_BUILD_TYPE=Release > "$work/consumer-configure.log"
cmake --build "$work/consumer" > "$work/consumer-build.log"
"$work/consumer/score_straight_plan"

# A version this package does not promise to be compatible with is refused.
mkdir -p "$work/too-new"
cat > "$work/too-new/CMakeLists.txt" <<'CMAKE'
cmake_minimum_required(VERSION 3.18)
project(too_new LANGUAGES CXX)
find_package(bullseye 9.0 QUIET)
if(bullseye_FOUND)
  message(FATAL_ERROR "bullseye 9.0 was accepted")
endif()
CMAKE
cmake -S "$work/too-new" -B "$work/too-new/build" -DCMAKE_PREFIX_PATH="$prefix" > /dev/null

# The installed command runs from any folder.
cd "$work"
"$prefix/bin/bullseye" --version
"$prefix/bin/bullseye" phantom --out "$work/phantom" --size small --no-dicom > /dev/null
test -f "$work/phantom/case.yaml"
echo "install tree OK"
