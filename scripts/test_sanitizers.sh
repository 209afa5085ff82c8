#!/usr/bin/env bash
# Builds the library, the CLI and the tests with AddressSanitizer + UndefinedBehaviorSanitizer
# (LIMO_SANITIZE) and runs the whole test suite; any sanitizer report fails the test that hit it.
# Needs the dependencies of scripts/install_deps.sh (run it first on a fresh machine).
#
# Environment:
#   BUILD_DIR              build directory (default build-asan)
#   LIMO_SANITIZE          the -fsanitize= list (default address,undefined,float-cast-overflow)
#   LIMO_SANITIZE_TIMEOUT  per-test timeout in seconds (default 900)
#
# On 2 cores with nothing else running: about 13 min to build from scratch, 7 min for the tests
# (the slowest, EvalCli.SweepAndStabilityWriteTheirFilesAndReport, about 90 s).
set -euo pipefail
cd "$(dirname "$0")/.."
root="$PWD"
build_dir="${BUILD_DIR:-build-asan}"
start=$SECONDS

# The ROS1 nodes (ros/) are left out: roscpp's own allocations at exit would be LeakSanitizer
# reports in third-party code; the nodes are thin wrappers over the library tested here.
# GCC's -fsanitize=undefined leaves out float-cast-overflow (a double out of range of the integer
# it is cast to, or NaN cast to an integer): it is undefined behaviour all the same, so it is added.
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DLIMO_SANITIZE="${LIMO_SANITIZE:-address,undefined,float-cast-overflow}" \
  -DLIMO_BUILD_TESTS=ON -DLIMO_BUILD_BENCHMARKS=OFF -DLIMO_WERROR=ON -DLIMO_WITH_ROS=OFF >/dev/null
cmake --build "$build_dir" -j"$(nproc)"
echo "test_sanitizers: build done after $((SECONDS - start)) s"

# Every report is fatal: the compiler flags make UBSan stop (-fno-sanitize-recover=all), these
# options make ASan/LSan abort and let no leak, stack use after return or string overread pass.
# abort_on_error=1 for UBSan too: it would otherwise exit with code 1, which a test running the
# CLI could mistake for an ordinary error exit; SIGABRT never is.
# The suppression files may name third-party code only (see their comments); none is needed now.
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:halt_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1:strict_init_order=1"
export LSAN_OPTIONS="suppressions=$root/scripts/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:abort_on_error=1:suppressions=$root/scripts/ubsan.supp"
# apps/limo.cpp re-executes itself with GLIBC_TUNABLES for huge pages: pointless under ASan
# (which has its own allocator), and it doubles the start-up of every CLI run of the tests.
export LIMO_NO_HUGEPAGES=1
# The sanitized binaries are several times slower than a Release build: a generous per-test
# timeout replaces the default of gtest_discover_tests.
ctest --test-dir "$build_dir" --output-on-failure -j"$(nproc)" --timeout "${LIMO_SANITIZE_TIMEOUT:-900}"
echo "test_sanitizers: build and tests took $((SECONDS - start)) s"
