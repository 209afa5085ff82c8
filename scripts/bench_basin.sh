#!/usr/bin/env bash
# Basin benchmark: the success rate of the calibration over a grid of initial errors, with the
# default several starts (starts.count = 3) and with one start, on the simulated room, trees and
# pipes sites; written to docs/basin.md. About 25 minutes on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
DIRECTIONS="${DIRECTIONS:-6}"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DLIMO_BUILD_BENCHMARKS=ON >/dev/null
cmake --build build -j"$(nproc)" --target limo_basin
one=$(mktemp --suffix=.yaml)
trap 'rm -f "$one"' EXIT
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
  echo "Produced by \`./scripts/bench_basin.sh\` (\`build/bin/limo_basin --directions $DIRECTIONS\`) on"
  echo "$(date -u +%Y-%m-%d), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(nproc) cores."
  echo
  echo "Each site: the simulator's 500,000-point scene (seed 201, one motor turn, 2 cm range noise,"
  echo "outliers, mount vibration). Every run starts from the truth displaced by a rotation error of"
  echo "the given size in roll/pitch and a translation error of the given size in x/y, each in"
  echo "$DIRECTIONS evenly spaced directions (the two turned against each other). A run succeeds"
  echo "when it ends within 0.05 deg (roll, pitch) and 3 mm (x, y) of the truth and its verdict is"
  echo "not degenerate (a converged run is within about 0.003 deg and 0.6 mm, docs/benchmark.md)."
  echo "Each cell: successes, median run time of Calibrate() and the median number of the"
  echo "first level's starts that agreed (\`calibration.starts\` in the result). Run times come from"
  echo "a machine doing nothing else; docs/speed.md has the timed benchmark."
  echo
  echo "## Default: three starts (the initial guess and two displaced by 5 deg and 5 cm)"
  build/bin/limo_basin --directions "$DIRECTIONS" 2>/dev/null
  echo
  echo "## One start (\`starts: {count: 1}\`)"
  build/bin/limo_basin --directions "$DIRECTIONS" --config "$one" 2>/dev/null
  echo
  echo "## What the extra starts cost"
  echo
  echo "Fresh \`limo calibrate\` processes on the 500k-point room scene (seed 1), one start and three"
  echo "alternately, 7 runs each; \`calibration.runtime_s\` (Calibrate() alone, no file loading)."
  echo
  cost_of_starts
} > "$out.tmp"
mv "$out.tmp" "$out"
cat "$out"
