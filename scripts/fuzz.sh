#!/usr/bin/env bash
# Runs the libFuzzer targets of fuzz/ for a bounded time each on a copy of its seed corpus
# (fuzz/corpus/<name>/ is never modified), in the Clang ASan + UBSan build that
# scripts/test_sanitizers.sh uses too (scripts/build_sanitize.sh; only the fuzzers and what they
# link are built if it is not there yet). Exits non-zero if any fuzzer finds a crash, a hang, a
# leak, an out-of-memory or a sanitizer report, and prints the reproducer's path. No network.
#
# Environment:
#   FUZZ_SECONDS   seconds for every target (default: 60 for pcd and ply, 40 for mcap, 20 for
#                  the others)
#   FUZZ_TARGETS   space-separated subset (default: every target, see fuzz/README.md)
#   FUZZ_JOBS      targets run at the same time (default: the number of cores)
#   BUILD_DIR      build directory (default build-sanitize)
#   FUZZ_ARTIFACTS where reproducers are kept (default $BUILD_DIR/fuzz-artifacts)
#
# The default times follow what the fuzzers find (measured from the seed corpus, fuzz/README.md
# "How long"): the YAML readers, the encoder CSV, the regions and the message decoders reach by
# 20 s most of the coverage (libFuzzer's cov:) that 90 s reach, while the PCD and PLY readers
# (binary, compressed, many header variants) still gain fast at 20 s and keep gaining past 300 s.
# So the point readers get 60 s and the rest 20 s: on 2 cores 2 minutes in all, as 30 s for
# every target took, spent where new code is still reached. The MCAP reader (records, chunks in
# three compressions, summary or scan) gets 40 s: from its seeds it was still gaining at 20 s.
set -euo pipefail
cd "$(dirname "$0")/.."
root="$PWD"
build_dir="${BUILD_DIR:-build-sanitize}"
seconds_of() {
  if [[ -n "${FUZZ_SECONDS:-}" ]]; then
    echo "$FUZZ_SECONDS"
  else
    case "$1" in
      pcd | ply) echo 60 ;;
      mcap) echo 40 ;;
      *) echo 20 ;;
    esac
  fi
}
targets="${FUZZ_TARGETS:-pcd ply mcap encoder rig config result regions messages transcode rosbag2_metadata}"
jobs="${FUZZ_JOBS:-$(nproc)}"
artifacts="${FUZZ_ARTIFACTS:-$build_dir/fuzz-artifacts}"
start=$SECONDS

BUILD_DIR="$build_dir" ./scripts/build_sanitize.sh limo_fuzzers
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
    pcd | ply | encoder | mcap | transcode | rosbag2_metadata) echo "$root/fuzz/dict/$1.dict" ;;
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
  "$bin" -max_total_time="$(seconds_of "$t")" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$artifacts/$t/" "${args[@]}" "$corpus" >"$log" 2>&1 || rc=$?
  echo "$rc" >"$work/$t.rc"
}

# Runs the targets, at most $jobs at a time.
running=0
for t in $targets; do
  [[ -x "$build_dir/fuzz/fuzz_$t" ]] || { echo "fuzz.sh: no target fuzz_$t" >&2; exit 2; }
  rm -rf "${artifacts:?}/$t"
  run_one "$t" &
  running=$((running + 1))
  if ((running >= jobs)); then
    wait -n || true
    running=$((running - 1))
  fi
done
wait

failed=0
# cov: libFuzzer's covered edges at the start (the seed corpus) and at the end.
printf '%-10s %7s %9s %8s %11s %7s %7s %s\n' target seconds runs exec/s cov corpus rss_mb result
for t in $targets; do
  log="$work/$t.log"
  rc="$(cat "$work/$t.rc")"
  stat_of() { sed -n "s/^stat::$1: *//p" "$log" | tail -1; }
  cov_of() { sed -n "s/.*$1 *cov: \([0-9]*\).*/\1/p" "$log" | tail -1; }
  result=ok
  reproducers="$(find "$artifacts/$t" -type f \( -name 'crash-*' -o -name 'timeout-*' \
    -o -name 'oom-*' -o -name 'leak-*' \) 2>/dev/null || true)"
  if [[ "$rc" != 0 || -n "$reproducers" ]]; then
    result="FAILED (exit $rc)"
    failed=1
  fi
  printf '%-10s %7s %9s %8s %11s %7s %7s %s\n' "$t" "$(seconds_of "$t")" \
    "$(stat_of number_of_executed_units)" "$(stat_of average_exec_per_sec)" \
    "$(cov_of INITED)->$(cov_of DONE)" "$(find "$work/corpus/$t" -type f | wc -l)" \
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
echo "fuzz.sh: $((SECONDS - start)) s in total"
exit "$failed"
