#!/usr/bin/env bash
# docs/RESULTS.md: the paper's Table I (original cloud, Vanilla v=1.0 m, LiMo-Calib v=1.0 m
# p=0.5, LiMo-Calib v=2.0 m p=0.7, and limo's default) on the three simulated site kinds, with
# plane-fitting errors, ground-truth errors, primitive counts and runtime (bench/results.cpp).
# Takes about a minute.
#   scripts/results.sh [--points N] [--seed S] [--runs R]
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR="${BUILD_DIR:-build}"
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release -DLIMO_BUILD_BENCHMARKS=ON >/dev/null
cmake --build "$BUILD_DIR" -j"$(nproc)" --target limo_results
"$BUILD_DIR/bin/limo_results" --out docs/RESULTS.md "$@"
