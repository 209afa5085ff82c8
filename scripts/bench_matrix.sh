#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Copyright (c) 2026 the limo-calib authors
#
# The adverse-condition matrix of issue 15 (item 1): limo_matrix runs every named condition
# (speed ripple, motor speed, encoder, beam noise, vibration, hall size, rough surfaces, 100k
# points, far start, the issue's combined case) on the room, pipes, trees, real and corridor
# scenes with SEEDS seeds each, writes every run to docs/matrix.csv and the tables and issue 15's
# bars to docs/matrix.md. About 10-20 minutes on 2 loaded cores.
#   scripts/bench_matrix.sh                               the full matrix
#   SEEDS=1 scripts/bench_matrix.sh                       one seed per cell
#   FROM_CSV=docs/matrix.csv scripts/bench_matrix.sh      re-tabulate a CSV, no runs
#   RESUME=1 scripts/bench_matrix.sh                      keep docs/matrix.csv, run what it lacks
# Every run of it also regenerates src/report/benchmark_calibration.inc, the table of the report's
# calibration plot (scripts/calibration_table.py).
# Everything after the line "<!-- notes -->" in docs/matrix.md (the reading of the numbers,
# written by hand) is kept.
set -euo pipefail
cd "$(dirname "$0")/.."
SEEDS="${SEEDS:-3}"
FROM_CSV="${FROM_CSV:-}"
RESUME="${RESUME:-0}"
BUILD="${BUILD:-build}"
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DLIMO_BUILD_BENCHMARKS=ON >/dev/null
cmake --build "$BUILD" -j"$(nproc)" --target limo_matrix
out=docs/matrix.md
csv=docs/matrix.csv
notes=$(mktemp)
trap 'rm -f "$notes" "$out.tmp"' EXIT
if [[ -f $out ]] && grep -q '^<!-- notes -->$' "$out"; then
  sed -n '/^<!-- notes -->$/,$p' "$out" >"$notes"
else
  printf '<!-- notes -->\n' >"$notes"
fi
if [[ -n $FROM_CSV ]]; then
  cmd="build/bin/limo_matrix --from-csv $FROM_CSV"
  tables=$("$BUILD/bin/limo_matrix" --from-csv "$FROM_CSV")
  csv="$FROM_CSV"
else
  args=(--seeds "$SEEDS" --csv "$csv")
  [[ $RESUME == 1 ]] && args+=(--append)
  cmd="build/bin/limo_matrix ${args[*]}"
  tables=$("$BUILD/bin/limo_matrix" "${args[@]}")
fi
runs=$(($(wc -l <"$csv") - 1))
{
  echo "# Adverse-condition matrix (issue 15)"
  echo
  echo "Produced by \`./scripts/bench_matrix.sh\` (\`$cmd\`) on $(date -u +%Y-%m-%d),"
  echo "$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(nproc) cores; $runs runs, every one in"
  echo "\`$csv\` (one row per run: start offsets, errors, reported 1-sigma, |error|/sigma, verdicts,"
  echo "converged, starts agreed / total, passes per level and their limits, runtime)."
  echo
  echo "Each run: the simulator's scene (seed 101, 102, ...) under one named condition (below; the"
  echo "rest at the simulator's defaults: 500,000 points at 2.51 rad/s, 2 cm range noise, 0.02 deg"
  echo "beam noise, 0.2 % outliers, vibration 0.005 deg / 0.2 mm, 16-bit encoder at 500 Hz, truth"
  echo "uniform within 3 deg / 30 mm of the nominal), calibrated from the nominal with the default"
  echo "method (\`limo calibrate\` without options, scan in memory). Errors are calibrated minus"
  echo "true; sigma is the reported 1-sigma (\`uncertainty.stddev\`); |error|/sigma is taken over the"
  echo "parameters with a finite sigma and a verdict other than unconstrained (zind_*: the same"
  echo "against the independent-residual 1-sigma, \`uncertainty.stddev_independent\`). 'converged' is"
  echo "\`CalibrationResult::converged\` (the last level's last pass moved every parameter by at most"
  echo "its sigma_tolerance of its 1-sigma), 'starts agreed' the share of runs whose starts all agreed"
  echo "(\`starts.agreed == starts.total\`: at the first level, or after the finer levels within"
  echo "\`starts.confirm_sigmas\` of the result's 1-sigma). The runtime is Calibrate()'s"
  echo "wall time on a machine shared with other jobs: compare medians, not single runs."
  echo "Well-posed scenes: room, pipes, trees, real; the corridor is the matrix's weak scene."
  echo
  echo "$tables"
  echo
  cat "$notes"
} >"$out.tmp"
mv "$out.tmp" "$out"
cat "$out"
python3 scripts/calibration_table.py "$csv" src/report/benchmark_calibration.inc # the report's calibration plot
