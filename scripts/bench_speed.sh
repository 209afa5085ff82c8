#!/usr/bin/env bash
# Speed benchmark (bench/bench_speed.cpp, Google Benchmark): `limo calibrate` from files at
# 100k..5M points, file loading alone, and Calibrate() in memory on the three analytic scenes;
# median of 5 repetitions. Then the same 500k-point calibration as 5 fresh `limo calibrate`
# processes (cold heap and thread pool, what a user sees). Writes docs/speed.json and, through
# scripts/speed_table.py, docs/speed.md. Takes a few minutes (the 5M-point scene is simulated
# once per run).
#   scripts/bench_speed.sh [extra benchmark flags, e.g. --benchmark_filter=FromFiles]
# BUILD_DIR overrides the build directory (default build/).
set -euo pipefail
cd "$(dirname "$0")/.."
prefix="${BUILD_DIR:+BUILD_DIR=$BUILD_DIR }"
BUILD_DIR="${BUILD_DIR:-build}"
load_before_build="$(cut -d' ' -f1-3 /proc/loadavg)"
source_state="$(python3 scripts/speed_table.py --print-source)"  # what the build compiles
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release -DLIMO_BUILD_BENCHMARKS=ON >/dev/null
cmake --build "$BUILD_DIR" -j"$(nproc)" --target limo_bench_speed limo_cli
mkdir -p docs
cmd=("$BUILD_DIR/bin/limo_bench_speed" --benchmark_out=docs/speed.json
     --benchmark_out_format=json "$@")
load1="$(cut -d' ' -f1 /proc/loadavg)"
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
if awk -v l="$load1" 'BEGIN { exit !(l > 0.5) }'; then
  echo "warning: the machine is not idle (1-min load $load1); times will be pessimistic" >&2
fi
echo "+ ${cmd[*]}"
"${cmd[@]}"
# Cold end to end: one fresh `limo calibrate` process per run on the same 500k-point room scene.
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
limo="$BUILD_DIR/bin/limo"
"$limo" simulate --scene room --points 500000 --seed 1 --format pcd-binary --out "$tmp" --quiet
cli=("$limo" calibrate --points "$tmp/scan.pcd" --encoder "$tmp/encoder.csv"
     --rig "$tmp/initial.yaml" --quiet)
cli_runs=""
for _ in 1 2 3 4 5; do
  t0="$(date +%s.%N)"
  "${cli[@]}" || echo "warning: limo calibrate exited with $?" >&2
  t1="$(date +%s.%N)"
  cli_runs="$cli_runs $(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.4f", b - a }')"
done
echo "limo calibrate, 500k points, 5 fresh processes [s]:$cli_runs"
python3 scripts/speed_table.py docs/speed.json docs/speed.md \
  --command "${prefix}scripts/bench_speed.sh${*:+ $*} (runs: ${cmd[*]})" --source "$source_state" \
  --load-before-build "$load_before_build" --cli-runs "$cli_runs" \
  --cli-command "limo calibrate --points scan.pcd --encoder encoder.csv --rig initial.yaml --quiet"
echo "wrote docs/speed.json docs/speed.md"
