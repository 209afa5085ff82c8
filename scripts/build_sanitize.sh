#!/usr/bin/env bash
# Configures (only if needed) and builds the one sanitizer build that scripts/test_sanitizers.sh
# and scripts/fuzz.sh share: Clang, AddressSanitizer + UndefinedBehaviorSanitizer on every target
# (LIMO_SANITIZE), the fuzzers with libFuzzer's coverage instrumentation on the layers they parse
# with (LIMO_BUILD_FUZZERS, fuzz/CMakeLists.txt), the tests, the `limo` CLI (the CLI tests run
# it) and the bag layer if librosbag-storage-dev is there; no benchmarks, no ROS nodes. Run again,
# it builds nothing. Needs the dependencies of scripts/install_deps.sh (clang, libclang-rt-14-dev).
#
# Usage: scripts/build_sanitize.sh [target...]    (default: everything; fuzz.sh: limo_fuzzers)
#
# Environment:
#   BUILD_DIR      build directory (default build-sanitize)
#   LIMO_SANITIZE  the -fsanitize= list (default address,undefined: Clang's `undefined` includes
#                  float-cast-overflow, which GCC's leaves out)
#   LIMO_WERROR    warnings are errors (default ON: Clang 14 finds nothing GCC 12 does not, but
#                  for one probe in test_config, see tests/CMakeLists.txt)
#
# Flags: -O2 -gline-tables-only -DNDEBUG. Line tables (with the inlined frames) are all a
# sanitizer report needs for file:line; RelWithDebInfo's full -g costs 20-25 % more compile time
# and objects 4-7 times larger to link (test_residuals.cpp: 16.2 s and 12 MB against 12.9 s and
# 1.8 MB). -O2 rather than -O1: on ten of the heaviest sources 3 % more compile time, but whole
# calibrations run 25-40 % faster (Eigen's small fixed-size code needs the inlining). NDEBUG as
# in Release: the suite tests what ships.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir="${BUILD_DIR:-build-sanitize}"
start=$SECONDS

command -v clang++ >/dev/null || {
  echo "build_sanitize.sh: clang++ not found (apt-get install clang libclang-rt-14-dev)" >&2
  exit 2
}
# The ROS1 nodes (ros/) are left out: roscpp's own allocations at exit would be LeakSanitizer
# reports in third-party code; the nodes are thin wrappers over the library tested here. So is
# the ROS 2 layer (ros2/): its tests run two uninstrumented DDS stacks (Cyclone DDS, Fast DDS)
# with their own threads and exit-time allocations; the Release suite runs them.
args=(-DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -gline-tables-only -DNDEBUG"
  "-DLIMO_SANITIZE=${LIMO_SANITIZE:-address,undefined}" -DLIMO_BUILD_FUZZERS=ON
  -DLIMO_BUILD_TESTS=ON -DLIMO_BUILD_APPS=ON -DLIMO_BUILD_BENCHMARKS=OFF -DLIMO_WITH_ROS=OFF
  -DLIMO_WITH_ROS2=OFF -DLIMO_WITH_ROSBAG=AUTO "-DLIMO_WERROR=${LIMO_WERROR:-ON}")
# Configured already with the same options: the build below re-runs CMake by itself if a
# CMakeLists.txt changed, so configuring again would only cost time.
stamp="$build_dir/limo-configure-args"
if [[ ! -f "$build_dir/CMakeCache.txt" || ! -f "$stamp" || "$(cat "$stamp")" != "${args[*]}" ]]; then
  CC=clang CXX=clang++ cmake -S . -B "$build_dir" "${args[@]}" >/dev/null
  echo "${args[*]}" >"$stamp"
fi
targets=()
for t in "$@"; do targets+=(--target "$t"); done
cmake --build "$build_dir" -j"$(nproc)" "${targets[@]}"
echo "build_sanitize.sh: $build_dir up to date after $((SECONDS - start)) s"
