#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ with Clang (ASan + UBSan) in a separate build directory
# and runs each for a bounded time on a copy of its seed corpus (fuzz/corpus/<name>/ is never
# modified). Exits non-zero if any fuzzer finds a crash, a hang, a leak, an out-of-memory or a
# sanitizer report, and prints the reproducer's path. No network is needed.
#
# Environment:
#   FUZZ_SECONDS   seconds per target (default 30)
#   FUZZ_TARGETS   space-separated subset (default: every target, see fuzz/README.md)
#   FUZZ_JOBS      targets run at the same time (default: the number of cores)
#   BUILD_DIR      build directory (default build-fuzz)
#   FUZZ_ARTIFACTS where reproducers are kept (default $BUILD_DIR/fuzz-artifacts)
set -euo pipefail
cd "$(dirname "$0")/.."
root="$PWD"
build_dir="${BUILD_DIR:-build-fuzz}"
seconds="${FUZZ_SECONDS:-30}"
targets="${FUZZ_TARGETS:-pcd ply encoder rig config result regions messages}"
jobs="${FUZZ_JOBS:-$(nproc)}"
artifacts="${FUZZ_ARTIFACTS:-$build_dir/fuzz-artifacts}"
start=$SECONDS

command -v clang++ >/dev/null || {
  echo "fuzz.sh: clang++ not found (apt-get install clang libclang-rt-14-dev)" >&2
  exit 2
}
CC=clang CXX=clang++ cmake -S . -B "$build_dir" -DLIMO_BUILD_FUZZERS=ON -DLIMO_BUILD_TESTS=OFF \
  -DLIMO_BUILD_APPS=OFF -DLIMO_BUILD_BENCHMARKS=OFF -DLIMO_WITH_ROSBAG=OFF -DLIMO_WITH_ROS=OFF \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$build_dir" --target limo_fuzzers -j"$(nproc)"
echo "fuzz.sh: build done after $((SECONDS - start)) s"

work="$(mktemp -d "${TMPDIR:-/tmp}/limo-fuzz.XXXXXX")"
trap 'rm -rf "$work"' EXIT
mkdir -p "$artifacts"
artifacts="$(cd "$artifacts" && pwd)"

# Every report is fatal; leaks are reported (LeakSanitizer runs after each input libFuzzer
# suspects of leaking).
export ASAN_OPTIONS="${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1:strict_string_checks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"

dict_of() {
  case "$1" in
    pcd | ply | encoder) echo "$root/fuzz/dict/$1.dict" ;;
    rig | config | result | regions) echo "$root/fuzz/dict/yaml.dict" ;;
    *) echo "" ;;
  esac
}

run_one() {
  local t="$1" bin="$build_dir/fuzz/fuzz_$1" corpus="$work/corpus/$1" log="$work/$1.log"
  mkdir -p "$corpus" "$artifacts/$t"
  cp "$root/fuzz/corpus/$t/"* "$corpus/"
  local dict args=()
  dict="$(dict_of "$t")"
  [[ -n "$dict" ]] && args+=("-dict=$dict")
  local rc=0
  "$bin" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$artifacts/$t/" "${args[@]}" "$corpus" >"$log" 2>&1 || rc=$?
  echo "$rc" >"$work/$t.rc"
}

# Runs the targets, at most $jobs at a time.
running=0
for t in $targets; do
  [[ -x "$build_dir/fuzz/fuzz_$t" ]] || { echo "fuzz.sh: no target fuzz_$t" >&2; exit 2; }
  rm -rf "$artifacts/$t"
  run_one "$t" &
  running=$((running + 1))
  if ((running >= jobs)); then
    wait -n || true
    running=$((running - 1))
  fi
done
wait

failed=0
printf '%-10s %10s %10s %8s %8s %s\n' target runs exec/s corpus rss_mb result
for t in $targets; do
  log="$work/$t.log"
  rc="$(cat "$work/$t.rc")"
  stat_of() { sed -n "s/^stat::$1: *//p" "$log" | tail -1; }
  result=ok
  reproducers="$(find "$artifacts/$t" -type f \( -name 'crash-*' -o -name 'timeout-*' \
    -o -name 'oom-*' -o -name 'leak-*' \) 2>/dev/null || true)"
  if [[ "$rc" != 0 || -n "$reproducers" ]]; then
    result="FAILED (exit $rc)"
    failed=1
  fi
  printf '%-10s %10s %10s %8s %8s %s\n' "$t" "$(stat_of number_of_executed_units)" \
    "$(stat_of average_exec_per_sec)" "$(find "$work/corpus/$t" -type f | wc -l)" \
    "$(stat_of peak_rss_mb)" "$result"
  if [[ "$result" != ok ]]; then
    grep -E -m 20 'ERROR|SUMMARY|runtime error|invariant failed|Test unit written' "$log" |
      sed 's/^/    /' || true
    for r in $reproducers; do
      echo "    reproducer: $r (replay: $build_dir/fuzz/fuzz_$t $r)"
    done
    cp "$log" "$artifacts/$t/fuzz.log"
    echo "    full log: $artifacts/$t/fuzz.log"
  fi
done
echo "fuzz.sh: $((SECONDS - start)) s in total (${seconds} s per target)"
exit "$failed"
