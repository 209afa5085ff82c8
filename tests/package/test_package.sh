#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Installs the build tree into a fresh prefix, builds the separate project tests/package/consumer
# against the installed CMake package (find_package(limo_calib CONFIG)), installs it under the
# same prefix and runs it away from the source and build trees (LIMO_DATA_DIR unset), so the
# simulator must find the installed data. Also checks that no installed file names the source or
# build tree, and runs the installed CLI and (when it was built) the installed Python module.
# Usage: test_package.sh <build dir> <source dir> <cmake> <c++ compiler> [<extra flags>]
set -euo pipefail
build=$(cd "$1" && pwd -P)
src=$(cd "$2" && pwd -P)
cmake=$3
cxx=$4
flags=${5:-}
work=$(mktemp -d "${TMPDIR:-/tmp}/limo_package.XXXXXX")
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix

"$cmake" --install "$build" --prefix "$prefix" > "$work/install.log"
for f in lib/cmake/limo_calib/limo_calibConfig.cmake lib/cmake/limo_calib/limo_calibConfigVersion.cmake \
         include/limo/limo.hpp share/limo_calib/data/livox/mid360_first10000.csv \
         share/limo_calib/config/default.yaml; do
  [[ -f $prefix/$f ]] || { echo "not installed: $f"; exit 1; }
done
if grep -rlI -e "$src" -e "$build" "$prefix"; then
  echo "the installed files above name the source or build tree"
  exit 1
fi

"$cmake" -S "$src/tests/package/consumer" -B "$work/consumer" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="$flags" \
  -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_INSTALL_PREFIX="$prefix" > "$work/configure.log" ||
  { cat "$work/configure.log"; exit 1; }
"$cmake" --build "$work/consumer" -j2 > "$work/build.log" || { cat "$work/build.log"; exit 1; }
"$cmake" --install "$work/consumer" > /dev/null

cd "$work"
if [[ -x $prefix/bin/limo ]]; then
  env -u LIMO_DATA_DIR "$prefix/bin/limo" --version
fi
env -u LIMO_DATA_DIR "$prefix/bin/limo_consumer"
# The Python module, when it was built: imported from the prefix (no build tree on the path),
# finding the installed data next to it.
if compgen -G "$build/python/limo_calib*.so" > /dev/null; then
  python=python3
  [[ -x /usr/bin/python3 ]] && python=/usr/bin/python3  # the interpreter CMake built it for
  site=$prefix/lib/python3/dist-packages
  [[ -f $site/limo_calib.pyi ]] || { echo "not installed: lib/python3/dist-packages/limo_calib.pyi"; exit 1; }
  env -u LIMO_DATA_DIR PYTHONPATH="$site" "$python" -c "
import limo_calib
assert limo_calib.__file__.startswith('$site'), limo_calib.__file__
sim = limo_calib.simulate(points=2000, seed=1)
print('python:', limo_calib.__file__, len(sim.recording), 'points simulated')"
fi
