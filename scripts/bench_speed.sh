#!/usr/bin/env bash
# Speed benchmark (bench/bench_speed.cpp, Google Benchmark): `limo calibrate` from files at
# 100k..5M points, file loading alone, Calibrate() in memory on the three analytic scenes, and
# under issue 15's conditions (ripple, time offset estimated) against the floor (read, look up,
# map once); median of 5 repetitions. Then the same 500k-point calibration as 5 fresh `limo
# calibrate` processes (cold heap and thread pool, what a user sees), and on the issue15 room
# case 5 fresh `limo calibrate` and 5 fresh `limo assemble` processes (the fresh-process floor).
# Writes docs/speed.json and, through scripts/speed_table.py, docs/speed.md. Takes a few minutes
# (the 5M-point scene is simulated once per run).
#   scripts/bench_speed.sh [extra benchmark flags, e.g. --benchmark_filter=FromFiles]
# BUILD_DIR overrides the build directory (default build/), OUT_DIR the output directory (default
# docs/: speed.json and speed.md are written there).
set -euo pipefail
cd "$(dirname "$0")/.."
prefix="${BUILD_DIR:+BUILD_DIR=$BUILD_DIR }${OUT_DIR:+OUT_DIR=$OUT_DIR }"
BUILD_DIR="${BUILD_DIR:-build}"
OUT_DIR="${OUT_DIR:-docs}"
load_before_build="$(cut -d' ' -f1-3 /proc/loadavg)"
source_state="$(python3 scripts/speed_table.py --print-source)"  # what the build compiles
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release -DLIMO_BUILD_BENCHMARKS=ON >/dev/null
cmake --build "$BUILD_DIR" -j"$(nproc)" --target limo_bench_speed limo_cli
mkdir -p "$OUT_DIR"
bench="$BUILD_DIR/bin/limo_bench_speed"
cmd=("$bench" --benchmark_out="$OUT_DIR/speed.json" --benchmark_out_format=json "$@")
load1="$(cut -d' ' -f1 /proc/loadavg)"
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
if awk -v l="$load1" 'BEGIN { exit !(l > 0.5) }'; then
  echo "warning: the machine is not idle (1-min load $load1); times will be pessimistic" >&2
fi
echo "+ ${cmd[*]}"
"${cmd[@]}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
limo="$BUILD_DIR/bin/limo"
# Wall seconds of 5 fresh processes of the given command, space separated.
time_runs() {
  local runs="" t0 t1
  for _ in 1 2 3 4 5; do
    t0="$(date +%s.%N)"
    "$@" || echo "warning: $1 $2 exited with $?" >&2
    t1="$(date +%s.%N)"
    runs="$runs $(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.4f", b - a }')"
  done
  echo "$runs"
}
# Cold end to end: one fresh `limo calibrate` process per run on the same 500k-point room scene.
"$limo" simulate --scene room --points 500000 --seed 1 --format pcd-binary --out "$tmp" --quiet
cli_runs="$(time_runs "$limo" calibrate --points "$tmp/scan.pcd" --encoder "$tmp/encoder.csv" \
  --rig "$tmp/initial.yaml" --quiet)"
echo "limo calibrate, 500k points, 5 fresh processes [s]:$cli_runs"
# Issue 15's conditions, fresh processes: the issue15 room case's files (written by the benchmark
# program exactly as its BM_CalibrateFromFiles/issue15/room row uses them), `limo calibrate` and,
# as the floor, `limo assemble` (read, look up, map once, write the cloud).
i15="$tmp/issue15"
"$bench" --write_case=issue15/room/500000 --out="$i15"
i15_cli_runs="$(time_runs "$limo" calibrate --points "$i15/scan.pcd" --encoder "$i15/encoder.csv" \
  --rig "$i15/initial.yaml" --quiet)"
echo "limo calibrate, issue15 room 500k, 5 fresh processes [s]:$i15_cli_runs"
i15_floor_runs="$(time_runs "$limo" assemble --points "$i15/scan.pcd" --encoder "$i15/encoder.csv" \
  --rig "$i15/initial.yaml" --cloud "$i15/assembled.pcd" --quiet)"
echo "limo assemble, issue15 room 500k, 5 fresh processes [s]:$i15_floor_runs"
python3 scripts/speed_table.py "$OUT_DIR/speed.json" "$OUT_DIR/speed.md" \
  --command "${prefix}scripts/bench_speed.sh${*:+ $*} (runs: ${cmd[*]})" --source "$source_state" \
  --load-before-build "$load_before_build" --cli-runs "$cli_runs" \
  --cli-command "limo calibrate --points scan.pcd --encoder encoder.csv --rig initial.yaml --quiet" \
  --issue15-cli-runs "$i15_cli_runs" --issue15-floor-runs "$i15_floor_runs" \
  --issue15-cli-command "limo calibrate --points scan.pcd --encoder encoder.csv --rig initial.yaml --quiet" \
  --issue15-floor-command "limo assemble --points scan.pcd --encoder encoder.csv --rig initial.yaml --cloud assembled.pcd --quiet"
echo "wrote $OUT_DIR/speed.json $OUT_DIR/speed.md"
