#!/usr/bin/env bash
# Basin benchmark, written to docs/basin.md (and every run of the first section to
# docs/basin_grid.csv):
#  1. issue 15's basin (item 3): on all five scenes (room, pipes, trees, real, corridor) under the
#     conditions issue15 and easy (bench/conditions.hpp), a reference run from the truth, then the
#     16 sign corners of (+-10 deg, +-10 deg, +-10 cm, +-10 cm) and of (+-5 deg, +-5 deg, +-5 cm,
#     +-5 cm) in roll, pitch, x and y at once; success: within 0.01 deg / 0.5 mm of the reference
#     run (`limo_basin --grid`), plus RANDOM_STARTS (8) random starts in that box per scene.
#     410 calibrations of 500k points: about 8 minutes on 2 cores.
#  2. the older tables: errors of several sizes in roll/pitch and x/y in DIRECTIONS directions,
#     success against the truth, with the default three starts and with one start, on the room,
#     trees and pipes sites: 864 calibrations, about 10 minutes on 2 cores.
#  3. the extra starts' cost (fresh `limo calibrate` processes): about 1 minute.
# About 20 minutes in all on 2 cores doing nothing else; run it with `nice -n 10` on a shared
# machine. ONLY_COST=1: only print section 3. LOG=file: append the runs' progress to it.
set -euo pipefail
cd "$(dirname "$0")/.."
DIRECTIONS="${DIRECTIONS:-6}"
RANDOM_STARTS="${RANDOM_STARTS:-8}"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DLIMO_BUILD_BENCHMARKS=ON >/dev/null
cmake --build build -j"$(nproc)" --target limo_basin limo_cli
one=$(mktemp --suffix=.yaml)
tmp_md=$(mktemp)
tmp_csv=$(mktemp)
trap 'rm -f "$one" "$tmp_md" "$tmp_csv"' EXIT
printf 'starts:\n  count: 1\n' > "$one"
out=docs/basin.md
# The extra starts' cost: fresh `limo calibrate` processes on the 500k-point room scene (seed 1),
# one start and three alternately, 7 runs each, calibration time (runtime_s) of each.
cost_of_starts() {
  local tmp
  tmp=$(mktemp -d)
  build/bin/limo simulate --scene room --seed 1 -q --out "$tmp/sim"
  printf 'starts:\n  count: 3\n' > "$tmp/three.yaml"
  for _ in 1 2 3 4 5 6 7; do
    for c in "$one" "$tmp/three.yaml"; do
      build/bin/limo calibrate --points "$tmp/sim/scan.pcd" --encoder "$tmp/sim/encoder.csv" \
        --rig "$tmp/sim/initial.yaml" --config "$c" -q -o "$tmp/r.yaml"
      echo "$([ "$c" = "$one" ] && echo 1 || echo 3) $(awk '/runtime_s:/ {print $2; exit}' "$tmp/r.yaml")"
    done
  done | python3 -c '
import statistics, sys
runs = {"1": [], "3": []}
for line in sys.stdin:
    count, seconds = line.split()
    runs[count].append(float(seconds) * 1e3)
m1, m3 = statistics.median(runs["1"]), statistics.median(runs["3"])
print("| starts | median [ms] | runs [ms] |\n|---:|---:|---|")
for c in ("1", "3"):
    print("| %s | %.0f | %s |" % (c, statistics.median(runs[c]), ", ".join("%.0f" % v for v in runs[c])))
print("\nThree starts cost %.0f ms (%+.0f %%) more than one when every start agrees." % (m3 - m1, 100 * (m3 / m1 - 1)))
'
  rm -rf "$tmp"
}
if [ "${ONLY_COST:-0}" = 1 ]; then cost_of_starts; exit 0; fi
{
  echo "# Basin of convergence"
  echo
  echo "Produced by \`./scripts/bench_basin.sh\` on $(date -u +%Y-%m-%d), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs),"
  echo "$(nproc) cores, with the engine (src/, include/) of commit"
  echo "$(git log -1 --format=%h -- src include 2>/dev/null || echo unknown). Run times come from a machine shared with other"
  echo "work and are indicative only; docs/speed.md has the timed benchmark."
  echo
  echo "## Issue 15's basin: 10 deg / 10 cm in all four parameters at once"
  echo
  echo "\`build/bin/limo_basin --grid --conditions issue15 easy --random $RANDOM_STARTS --csv docs/basin_grid.csv\`. Each"
  echo "condition (bench/conditions.hpp, also used by docs/matrix.md) is applied to the simulator's"
  echo "500,000-point scene of each kind (seed 201; the real scene is built from"
  echo "data/real/pjlab_factory_room_pandar64_1.pcd). The calibration (default method, three starts)"
  echo "first runs from the truth: the *reference run*, whose error against the truth is given."
  echo "Then it runs from the truth displaced in roll, pitch, x and y at once, by every sign"
  echo "combination of (+-a deg, +-a deg, +-b, +-b) for (a, b) = (10 deg, 10 cm) and (5 deg, 5 cm):"
  echo "16 corners each; and from $RANDOM_STARTS starts drawn uniformly in the 10 deg / 10 cm box (column"
  echo "*random*, the same draws on every scene). A run succeeds when it throws nothing, its verdict is not degenerate and its"
  echo "roll and pitch are within 0.01 deg and its x and y within 0.5 mm of the reference run's"
  echo "result. Per magnitude: successes of 16, the largest |deviation| from the reference run over"
  echo "the runs that did not throw (roll/pitch in deg, x/y in mm), the median Calibrate() time, the"
  echo "median number of the first level's three starts that agreed, and how many runs reported"
  echo "\`converged\`. A degenerate verdict counts as a failure by definition (the corridor is the"
  echo "matrix's weakly constrained scene; the summary line also counts the other four alone). One"
  echo "simulation seed per scene: a full score here is a measurement on these ten recordings, not a"
  echo "bound for recordings unlike them. Every run is a row of [basin_grid.csv](basin_grid.csv)."
  build/bin/limo_basin --grid --conditions issue15 easy --random "$RANDOM_STARTS" \
    --csv "$tmp_csv" 2>>"${LOG:-/dev/null}"
  echo
  echo "## Errors of several sizes, against the truth"
  echo
  echo "\`build/bin/limo_basin --directions $DIRECTIONS\`, with the simulator's default conditions only"
  echo "(the \`easy\` condition above): the 500,000-point scene of each site (seed 201, one motor turn,"
  echo "2 cm range noise, outliers, mount vibration). Every run starts from the truth displaced by a"
  echo "rotation error of the given size in roll/pitch and a translation error of the given size in"
  echo "x/y, each in $DIRECTIONS evenly spaced directions (the two turned against each other). A run"
  echo "succeeds when it ends within 0.05 deg (roll, pitch) and 3 mm (x, y) of the truth and its verdict"
  echo "is not degenerate: a looser test than the section above, against the truth rather than the"
  echo "reference run. Each cell: successes, median run time of Calibrate() and the median number of"
  echo "the first level's starts that agreed (\`calibration.starts\` in the result). These tables say"
  echo "nothing about recordings under other conditions (issue 15): the section above does, for the"
  echo "conditions it names."
  echo
  echo "### Default: three starts (the initial guess and two displaced by 5 deg and 5 cm)"
  build/bin/limo_basin --directions "$DIRECTIONS" 2>>"${LOG:-/dev/null}" | sed 's/^### /#### /'
  echo
  echo "### One start (\`starts: {count: 1}\`)"
  build/bin/limo_basin --directions "$DIRECTIONS" --config "$one" 2>>"${LOG:-/dev/null}" | sed 's/^### /#### /'
  echo
  echo "## What the extra starts cost"
  echo
  echo "Fresh \`limo calibrate\` processes on the 500k-point room scene (seed 1), one start and three"
  echo "alternately, 7 runs each; \`calibration.runtime_s\` (Calibrate() alone, no file loading)."
  echo
  cost_of_starts
} > "$tmp_md"
cat "$tmp_csv" > docs/basin_grid.csv
cat "$tmp_md" > "$out"
cat "$out"
