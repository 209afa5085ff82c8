#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Copyright (c) 2026 the limo-calib authors
# Installs the Debian packages scripts/package_deb.sh made (apt-get install of the local
# limo-calib_*.deb and limo-calib-dev_*.deb; apt-get fetches a missing dependency from Debian),
# then, from a fresh temporary directory with a clean environment (no LIMO_DATA_DIR, no
# PYTHONPATH, nothing of the source or build tree on any path), checks what a robot would do:
#   limo --version; limo simulate + limo calibrate on a small scan: exit 0 and the result within
#   a tolerance of the simulated truth; python3 -c "import limo_calib" (the installed module,
#   when the package has one; a build with a module whose package lacks it fails); a CMake
#   project's find_package(limo_calib CONFIG) against /usr (configure only); no installed file
#   naming the source or build tree.
# Then removes the packages (apt-get remove; also on failure or interruption) and checks that
# /usr/bin/limo is gone. Refuses to run when limo-calib is already installed, or something else
# owns /usr/bin/limo. Needs root (or sudo).
# Usage: scripts/check_deb.sh [<build dir>]   (default: build; the packages in <build>/packages)
set -euo pipefail
cd "$(dirname "$0")/.."
src=$(pwd -P)
build=${1:-build}
fail() { echo "check_deb.sh: FAILED: $*" >&2; exit 1; }
SUDO=""
if [[ $(id -u) != 0 ]]; then SUDO=sudo; fi
export DEBIAN_FRONTEND=noninteractive

[[ -d $build/packages ]] || fail "no $build/packages: run scripts/package_deb.sh $build first"
build=$(cd "$build" && pwd -P)
shopt -s nullglob
runtime_debs=("$build"/packages/limo-calib_*.deb)
dev_debs=("$build"/packages/limo-calib-dev_*.deb)
shopt -u nullglob
((${#runtime_debs[@]} == 1 && ${#dev_debs[@]} == 1)) ||
  fail "expected one limo-calib_*.deb and one limo-calib-dev_*.deb in $build/packages"
runtime_deb=${runtime_debs[0]}
dev_deb=${dev_debs[0]}
packages=(limo-calib limo-calib-dev)

installed() { # <package>: true when dpkg has it (in any state but "not installed")
  local s
  s=$(dpkg-query -W -f='${db:Status-Status}' "$1" 2>/dev/null) || return 1
  [[ -n $s && $s != not-installed ]]
}
for p in "${packages[@]}"; do
  if installed "$p"; then
    echo "check_deb.sh: refusing to run: $p is already installed" \
      "($(dpkg-query -W -f='${Version}, ${db:Status-Abbrev}' "$p")), so removing it afterwards" \
      "would remove someone else's installation; remove it first (apt-get remove $p)" >&2
    exit 2
  fi
done
if [[ -e /usr/bin/limo ]]; then
  echo "check_deb.sh: refusing to run: /usr/bin/limo exists ($(dpkg -S /usr/bin/limo 2>/dev/null ||
    echo 'no package owns it')); the package would replace it" >&2
  exit 2
fi

work=$(mktemp -d "${TMPDIR:-/tmp}/limo_check_deb.XXXXXX")
did_install=0
cleanup() {
  local rc=$?
  if ((did_install)); then
    echo "check_deb.sh: removing ${packages[*]}"
    if ! $SUDO apt-get remove -y -qq "${packages[@]}" >"$work/remove.log" 2>&1; then
      cat "$work/remove.log" >&2
      echo "check_deb.sh: FAILED: apt-get remove ${packages[*]}" >&2
      rc=1
    fi
    for p in "${packages[@]}"; do
      if installed "$p"; then
        echo "check_deb.sh: FAILED: $p still installed after apt-get remove" >&2
        rc=1
      fi
    done
    if [[ -e /usr/bin/limo ]]; then
      echo "check_deb.sh: FAILED: /usr/bin/limo still there after apt-get remove" >&2
      rc=1
    fi
  fi
  rm -rf "$work"
  if ((rc == 0)); then
    echo "check_deb.sh: passed (packages installed, checked and removed)"
  else
    echo "check_deb.sh: FAILED (exit $rc)" >&2
  fi
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

# The Python module: the package must have it when the build made one.
deb_module=$(dpkg-deb -c "$runtime_deb" | awk '{print $NF}' |
  grep -E '/dist-packages/limo_calib([./]|$)' | head -1 || true)
shopt -s nullglob
build_modules=("$build"/python/limo_calib*.so "$build"/python/limo_calib/*.so)
shopt -u nullglob
build_module=${build_modules[0]:-}
if [[ -n $build_module && -z $deb_module ]]; then
  fail "$build has the Python module ($build_module) but $(basename "$runtime_deb") lacks it" \
    "(install it with COMPONENT runtime to \${LIMO_PYTHON_INSTALL_DIR})"
fi

echo "check_deb.sh: apt-get install $(basename "$runtime_deb") $(basename "$dev_deb")"
did_install=1
if ! $SUDO apt-get install -y -qq --no-install-recommends "$runtime_deb" "$dev_deb" \
  >"$work/install.log" 2>&1; then
  cat "$work/install.log" >&2
  fail "apt-get install of the packages"
fi
for p in "${packages[@]}"; do installed "$p" || fail "$p not installed after apt-get install"; done
[[ -x /usr/bin/limo ]] || fail "/usr/bin/limo not installed"

# No installed file may name the source or build tree (it will not exist on a robot).
mapfile -t files < <(dpkg -L "${packages[@]}" | while read -r f; do [[ -f $f ]] && echo "$f"; done)
if grep -lI -e "$src" -e "$build" "${files[@]}"; then
  fail "the installed files above name the source or build tree ($src, $build)"
fi

# Everything below runs in $work/run, with a clean environment: only the installed files.
mkdir "$work/run"
cd "$work/run"
run() { env -i PATH=/usr/bin:/bin HOME="$work/run" LANG=C.UTF-8 "$@"; }

run limo --version
# The ROS 2 node, when the build has it (Cyclone DDS found): it starts and prints its settings.
if [[ -x $build/bin/limo_ros2 ]]; then
  [[ -x /usr/bin/limo_ros2 ]] || fail "/usr/bin/limo_ros2 not installed"
  run limo simulate --scene room --points 1000 --seed 3 --out ros2sim --quiet
  run limo_ros2 all --rig ros2sim/initial.yaml --print-config | grep -q "^assemble:" ||
    fail "limo_ros2 --print-config printed no settings"
fi

# A small simulated room (known truth, a mount error within the CLI's default bounds), then its
# calibration from the written files: exit 0 and the error against the truth small.
run limo simulate --scene room --points 100000 --speed-rpm 120 --seed 3 --out sim --quiet
rc=0
run limo calibrate --points sim/scan.pcd --encoder sim/encoder.csv --rig sim/initial.yaml \
  --truth sim/truth.yaml --output result.yaml --threads 2 >calibrate.log 2>&1 || rc=$?
cat calibrate.log
((rc == 0)) || fail "limo calibrate exited with $rc (0 expected)"
[[ -s result.yaml ]] || fail "limo calibrate wrote no result.yaml"
# The table's rows "roll [deg] ... error" etc.: the last column is the error against the truth.
awk -v fail=0 '
  function check(name, err, tol) {
    if (err == "" || err !~ /^[-+]?[0-9.]+(e[-+]?[0-9]+)?$/) { print "no error for " name; fail = 1; return }
    err = err + 0; if (err < 0) err = -err
    printf "  %-11s error %.5f (tolerance %g)\n", name, err, tol
    if (err > tol) fail = 1
  }
  /^ *roll \[deg\]/  { check("roll [deg]", $NF, 0.05); n++ }
  /^ *pitch \[deg\]/ { check("pitch [deg]", $NF, 0.05); n++ }
  /^ *x \[m\]/       { check("x [m]", $NF, 0.003); n++ }
  /^ *y \[m\]/       { check("y [m]", $NF, 0.003); n++ }
  END { if (n != 4) { print "expected the roll, pitch, x and y rows"; fail = 1 } exit fail }
' calibrate.log || fail "the calibration is not close to the simulated truth (above)"

# The Python module, from the installed files only.
if [[ -n $deb_module ]]; then
  run python3 -c '
import limo_calib
assert limo_calib.__file__.startswith("/usr/lib/python3/dist-packages/"), limo_calib.__file__
for name in ("Recording", "calibrate", "read_points", "read_encoder", "read_bag", "simulate"):
    assert hasattr(limo_calib, name), "limo_calib has no " + name
print("import limo_calib:", limo_calib.__file__)
' || fail "python3 -c 'import limo_calib' from the installed package"
else
  echo "check_deb.sh: no Python module in this build (python/ not built), import check skipped"
fi

# limo-calib-dev: a CMake project finds the installed package and its targets (configure only;
# tests/package/test_package.sh builds and runs a consumer against an install).
mkdir consumer
cat >consumer/CMakeLists.txt <<'EOF'
cmake_minimum_required(VERSION 3.21)
project(limo_deb_consumer LANGUAGES CXX)
find_package(limo_calib 0.1 CONFIG REQUIRED)
foreach(t limo::limo limo::sim limo::eval limo::report limo::bag)
  if(NOT TARGET ${t})
    message(FATAL_ERROR "no target ${t}")
  endif()
endforeach()
if(NOT limo_calib_DATA_DIR STREQUAL "/usr/share/limo_calib/data")
  message(FATAL_ERROR "limo_calib_DATA_DIR is ${limo_calib_DATA_DIR}")
endif()
message(STATUS "limo_calib ${limo_calib_VERSION} found in ${limo_calib_DIR}")
EOF
run cmake -S consumer -B consumer/build >consumer.log 2>&1 ||
  { cat consumer.log; fail "find_package(limo_calib CONFIG) against the installed -dev package"; }
grep 'limo_calib .* found in' consumer.log
