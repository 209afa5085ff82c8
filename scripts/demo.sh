#!/usr/bin/env bash
# Installs the dependencies, builds, simulates a scene with a known mount error and calibrates it
# from the written files, printing the result against the truth.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install_deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target limo_cli
./build/bin/limo demo --scene "${1:-room}" --out build/demo
