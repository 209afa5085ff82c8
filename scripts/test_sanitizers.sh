#!/usr/bin/env bash
# Runs the test suite, but for the tests labelled `slow`, under AddressSanitizer +
# UndefinedBehaviorSanitizer, in the Clang build that the fuzzers use too
# (scripts/build_sanitize.sh: built first if it is not there or not up to date). Any sanitizer
# report fails the test that hit it. Needs the dependencies of scripts/install_deps.sh.
#
# Left out: the 26 tests labelled `slow` (SLOW in tests/CMakeLists.txt; `ctest -L slow -N` lists
# them). Each is a whole calibration run again -- or several -- on a path the kept tests already
# run under the sanitizers, so the sanitizers would see nothing new, and together they were 3/4 of
# the suite's time here (about 620 of 830 test-seconds). The Release suite (scripts/test.sh) runs
# them all.
#   test_trust       every test but Degenerate.AMotorThatDoesNotMoveIsAClearError (an error
#                    path, kept): convergence basin, three starts from near and far, determinism,
#                    degenerate scenes (the calibration of each is the same code under the
#                    sanitizers; only the verdicts differ). With LIMO_SANITIZE_ALL=1,
#                    Degenerate.LessThanAQuarterTurnIsWeakAndSaysWhy fails: it fails in any Clang
#                    build, sanitized or not, as the simulator's scenes depend on the order in
#                    which the compiler evaluates function arguments that draw random numbers
#                    (src/sim/scene.cpp, simulate.cpp; GCC and Clang draw them in opposite orders)
#   test_calibrate   Calibrate.VanillaBaselineRunsOnTheSameData (the paper's one-level setup, a
#                    subset of the default run), Calibrate.IsDeterministic (the same run twice)
#   test_experiments Sweep.*, Stability.* (a calibration per grid point / batch)
#   test_robustness  DisturbedSite.* (two calibrations, clean and disturbed; the disturbances'
#                    simulation is kept in SimulatedDisturbances.*)
#   test_report      Chromium.* (the browser's rendering; the report writer they run is in the
#                    kept Report.* tests)
#   test_eval_cli    EvalCli.EvaluateRanksTheRigsOnTheSameRegions,
#                    EvalCli.SweepAndStabilityWriteTheirFilesAndReport (many calibrations through
#                    the CLI; EvalCli.CalibrateWritesAReportAndReportRebuildsIt is kept)
#   test_bag_cli     BagCli.EveryMessageTypeCalibratesLikeThePlainFiles,
#                    BagCli.Ros2BagsCalibrateInspectExtractAndAssemble (a calibration per message
#                    type / storage; the bag decoding itself is in test_bag and the other BagCli
#                    tests)
#   test_bag         EveryStorage/BagVsFiles.* (a calibration per storage; each storage's reading
#                    is kept in EveryLidarLayout/BagKinds.*)
#   test_bag_independent  IndependentBags.CalibrateLikeThePlainFiles (calibrations of the
#                    independently written bags; reading them exactly is kept)
#   package_consumer the installed CMake package, built and run by a separate project (packaging,
#                    not memory safety; a calibration of its own)
#   test_cli_determinism  CliDeterminism.SameInputAndSeedGiveIdenticalFiles (the same CLI run
#                    twice; CliDeterminism.WithoutTheFlagTheFilesCarryRunTimes is kept)
#   test_readme      Readme.* (the README's example and the CLI on one scan: the default
#                    calibration twice; the example is compiled in every build)
# Kept: every layer's unit tests, the parsers and the fuzz regressions, the bad-input tests, the
# CLI's error paths, and whole calibrations where they take a path of their own: the default
# (Calibrate.RecoversTheTrueMountOfASimulatedRoom), the time offset, a floor-only scene, the Ceres
# refinement (Diagnostics.*), the result file, the report fixture, one CLI run with and one without
# the bag layer. Add SLOW to a new test only if it is such a repeat.
#
# Environment:
#   BUILD_DIR              build directory (default build-sanitize)
#   LIMO_SANITIZE          the -fsanitize= list (default address,undefined; see build_sanitize.sh)
#   LIMO_SANITIZE_ALL      1: run the slow tests too, the whole suite
#   LIMO_SANITIZE_TIMEOUT  per-test timeout in seconds (default 900)
#
# On 2 cores with nothing else running: about 6.5 min to build from scratch, 2.5 min for the
# tests (CI on a fresh clone: 388 s and 159 s); the whole suite (LIMO_SANITIZE_ALL=1) took about
# 7 min. The longest kept tests take 10-30 s here (Diagnostics.* 31 s).
set -euo pipefail
cd "$(dirname "$0")/.."
root="$PWD"
build_dir="${BUILD_DIR:-build-sanitize}"
start=$SECONDS

BUILD_DIR="$build_dir" ./scripts/build_sanitize.sh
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
# The tests' temporary files in a directory of this run's own: some tests use fixed names in the
# temporary directory (test_io: limo_test_io/), which a run in another checkout on the same
# machine would overwrite under them.
tmp="$(mktemp -d "${TMPDIR:-/tmp}/limo-sanitize.XXXXXX")"
trap 'rm -rf "$tmp"' EXIT
export TMPDIR="$tmp" TEST_TMPDIR="$tmp"
# The independent reference packages (tests/npm) as scripts/test.sh installs them, so that the
# bags they write are read under the sanitizers too; without npm those tests skip.
if command -v npm >/dev/null; then
  npm ci --prefix "$build_dir/npm" --prefer-offline --no-audit --no-fund --ignore-scripts \
    --loglevel=error >/dev/null
  export LIMO_REQUIRE_NPM=1
fi
labels=(-LE slow)
[[ "${LIMO_SANITIZE_ALL:-0}" == 1 ]] && labels=()
# The sanitized binaries are several times slower than a Release build: a generous per-test
# timeout replaces the default of gtest_discover_tests.
ctest --test-dir "$build_dir" --output-on-failure -j"$(nproc)" "${labels[@]}" \
  --timeout "${LIMO_SANITIZE_TIMEOUT:-900}"
echo "test_sanitizers: build and tests took $((SECONDS - start)) s"
