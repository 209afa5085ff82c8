#!/usr/bin/env bash
# Accuracy benchmark: every scene kind x 3 seeds x {vanilla, paper, limo}, errors against the
# simulator's truth, written to docs/benchmark.md. Takes a few minutes (vanilla is slow).
set -euo pipefail
cd "$(dirname "$0")/.."
SEEDS="${SEEDS:-3}"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DLIMO_BUILD_BENCHMARKS=ON >/dev/null
cmake --build build -j"$(nproc)" --target limo_accuracy
out=docs/benchmark.md
{
  echo "# Accuracy benchmark"
  echo
  echo "Produced by \`./scripts/bench_accuracy.sh\` (\`build/bin/limo_accuracy --seeds $SEEDS"
  echo "--config paper=config/paper.yaml\`) on $(date -u +%Y-%m-%d), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(nproc) cores."
  echo
  echo "Each scene: 500,000 points (about one motor turn at 24 rpm; the real-scan scenes need about"
  echo "two, their scans see less), 2 cm range noise (1 sigma), 0.02 deg angular noise, 0.2 % outliers,"
  echo "mount vibration (0.005 deg, 0.2 mm), 65,536-count encoder at 500 Hz; the truth is drawn"
  echo "uniformly within 3 deg (roll, pitch) and 30 mm (x, y) of the nominal pitch -60 deg, and every"
  echo "method starts from the nominal. Seeds 101, 102, 103. Errors are calibrated minus true"
  echo "(yaw and z are gauges held at the nominal, as in the truth); 'max' is the largest absolute"
  echo "error over the seeds, 'rms' the root mean square. Time is Calibrate() alone (in memory, no"
  echo "file loading), single process, see docs/speed.md for the timed benchmark."
  echo
  echo "Methods: \`vanilla\` = the paper's baseline (\`--method vanilla\`), \`paper\` = the paper's"
  echo "method without refinement (\`config/paper.yaml\`), \`limo\` = the default (paper coarse level +"
  echo "point-to-plane refinement, docs/method.md)."
  echo
  build/bin/limo_accuracy --seeds "$SEEDS" --config paper=config/paper.yaml
  echo
  echo "## Encoder time offset"
  echo
  echo "Speed ripple 30 % at 0.8 Hz and a true encoder time offset of 15 ms, started from 0 (the"
  echo "default \`solver.time_offset: auto\` estimates it because the speed varies); \`dt max\` is the"
  echo "largest time-offset error (\`build/bin/limo_accuracy --seeds $SEEDS --scenes room pipes"
  echo "--no-vanilla --ripple 0.3 --time-offset 0.015\`)."
  echo
  build/bin/limo_accuracy --seeds "$SEEDS" --scenes room pipes --no-vanilla --ripple 0.3 \
    --time-offset 0.015
} > "$out.tmp"
mv "$out.tmp" "$out"
cat "$out"
