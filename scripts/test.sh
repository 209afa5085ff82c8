#!/usr/bin/env bash
# Installs the dependencies, builds (tests and benchmarks included) and runs the whole test suite.
# Prints how long each step took; with LIMO_PHASE_LOG set (.ci/run) it also appends one
# "<step><TAB><seconds><TAB><load average>" line per step to that file.
set -euo pipefail
cd "$(dirname "$0")/.."
t0=$SECONDS
step() { # <name> <start>: records the step that began at <start>
  local s=$((SECONDS - $2))
  steps+="  $1 ${s} s"
  [[ -z "${LIMO_PHASE_LOG:-}" ]] ||
    printf '%s\t%s\t%s\n' "$1" "$s" "$(cut -d' ' -f1 /proc/loadavg)" >>"$LIMO_PHASE_LOG"
}
steps=""
./scripts/install_deps.sh
step dependencies "$t0"
t1=$SECONDS
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DLIMO_BUILD_TESTS=ON -DLIMO_BUILD_BENCHMARKS=ON \
  -DLIMO_WERROR="${LIMO_WERROR:-ON}" >/dev/null
cmake --build build -j"$(nproc)"
step "Release build" "$t1"
# The tests' independent reference implementations (tests/npm: the MCAP reference library and the
# ROS 2 CDR serializer of the npm registry), exactly as pinned by tests/npm/package-lock.json, into
# the build tree (cmake copied package*.json to build/npm). No package runs an install script.
# Their tests fail, not skip, without them (LIMO_REQUIRE_NPM=1).
tn=$SECONDS
if ! npm ci --prefix build/npm --prefer-offline --no-audit --no-fund --ignore-scripts \
  --loglevel=error; then
  echo "test.sh: npm ci of tests/npm/package-lock.json into build/npm failed" >&2
  exit 1
fi
export LIMO_REQUIRE_NPM=1
step "npm packages" "$tn"
t2=$SECONDS
ctest --test-dir build --output-on-failure -j"$(nproc)"
step "Release tests" "$t2"
echo "test.sh:${steps}"
