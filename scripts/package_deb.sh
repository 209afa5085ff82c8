#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Copyright (c) 2026 the limo-calib authors
# Builds the Debian packages limo-calib (the CLI, the data, config/, the Python module) and
# limo-calib-dev (headers, static libraries, CMake package) with `cpack -G DEB`
# (cmake/LimoPackage.cmake) from an already configured and built build directory, into
# <build dir>/packages/, and prints each package's control fields. Builds nothing: cpack only
# installs the targets already built (scripts/test.sh builds them all; at least
# `cmake --build <build dir> --target limo_cli` and, if configured, the Python module).
# Needs dpkg-dev (dpkg-shlibdeps) and file (scripts/install_deps.sh installs both).
# Usage: scripts/package_deb.sh [<build dir>]   (default: build)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
fail() { echo "package_deb.sh: $*" >&2; exit 1; }

[[ -f $build/CPackConfig.cmake ]] ||
  fail "$build is not a configured build directory (no CPackConfig.cmake): run scripts/test.sh" \
    "or cmake -S . -B $build first"
[[ -x $build/bin/limo ]] ||
  fail "$build/bin/limo is not built: cmake --build $build --target limo_cli (or scripts/test.sh)"
for tool in cpack dpkg-deb dpkg-shlibdeps file; do
  command -v "$tool" >/dev/null || fail "$tool not found: run scripts/install_deps.sh"
done

build=$(cd "$build" && pwd -P)
out=$build/packages
rm -rf "$out"
mkdir -p "$out"
# cpack's own staging tree (_CPack_Packages) goes to <build>/packages too; it is removed below so
# that only the .deb files remain.
if ! (cd "$build" && cpack -G DEB --config CPackConfig.cmake -B "$out" >"$out/cpack.log" 2>&1);
then
  cat "$out/cpack.log" >&2
  fail "cpack failed (log above)"
fi
rm -rf "$out/_CPack_Packages"

shopt -s nullglob
debs=("$out"/limo-calib_*.deb "$out"/limo-calib-dev_*.deb)
((${#debs[@]} == 2)) || { cat "$out/cpack.log" >&2; fail "expected limo-calib_*.deb and" \
  "limo-calib-dev_*.deb in $out, got: $(ls "$out")"; }
for deb in "${debs[@]}"; do
  echo "== $(basename "$deb") ($(du -h "$deb" | cut -f1), $(dpkg-deb -c "$deb" | grep -vc '/$') files)"
  dpkg-deb -f "$deb" Package Version Architecture Section Installed-Size Depends
done
# What each package must hold (a missing component or a wrong destination fails here).
contents() { dpkg-deb -c "$1" | awk '{print $NF}'; }
expect() { # <deb> <path>...
  local deb=$1 listing p
  listing=$(contents "$deb")
  shift
  for p in "$@"; do
    grep -qx "\./$p" <<<"$listing" || fail "$(basename "$deb") lacks /$p"
  done
}
expect "${debs[0]}" usr/bin/limo usr/share/limo_calib/data/livox/mid360_first10000.csv \
  usr/share/limo_calib/config/default.yaml usr/share/doc/limo-calib/copyright
expect "${debs[1]}" usr/include/limo/limo.hpp usr/share/doc/limo-calib-dev/copyright
contents "${debs[1]}" | grep -q '/cmake/limo_calib/limo_calibConfig\.cmake$' ||
  fail "$(basename "${debs[1]}") lacks the CMake package (limo_calibConfig.cmake)"
if contents "${debs[0]}" | grep -q -e '^\./usr/include/' -e '\.a$'; then
  fail "$(basename "${debs[0]}") holds development files (headers or static libraries)"
fi
echo "package_deb.sh: wrote ${debs[*]}"
