#!/usr/bin/env bash
# Installs the dependencies, builds (tests and benchmarks included) and runs the whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install_deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DLIMO_BUILD_TESTS=ON -DLIMO_BUILD_BENCHMARKS=ON \
  -DLIMO_WERROR="${LIMO_WERROR:-ON}" >/dev/null
cmake --build build -j"$(nproc)"
ctest --test-dir build --output-on-failure -j"$(nproc)"
