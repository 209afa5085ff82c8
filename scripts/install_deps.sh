#!/usr/bin/env bash
# Installs limo-calib's build and test dependencies from Debian 12 packages (run as root or with
# sudo). Nothing else is downloaded.
set -euo pipefail
SUDO=""
if [ "$(id -u)" != 0 ]; then SUDO=sudo; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends \
  build-essential cmake dpkg-dev file \
  libeigen3-dev libceres-dev libtbb-dev libyaml-cpp-dev libcli11-dev libnanoflann-dev liblzf-dev \
  libgtest-dev libgmock-dev libbenchmark-dev clang-format \
  librosbag-storage-dev libsensor-msgs-dev libstd-msgs-dev \
  python3-rosbag python3-genpy python3-std-msgs \
  libroscpp-dev libtf2-ros-dev libtopic-tools-dev libstd-srvs-dev libdiagnostic-msgs-dev \
  libgeometry-msgs-dev ros-core python3-std-srvs \
  zlib1g-dev libzstd-dev liblz4-dev libsqlite3-dev pkg-config libfastcdr-dev chromium \
  clang libclang-rt-14-dev nodejs \
  pybind11-dev python3-dev python3-numpy python3-pytest \
  cyclonedds-dev cyclonedds-tools libfastrtps-dev fastddsgen >/dev/null
# npm for the tests' reference packages (tests/npm). Debian's npm conflicts with a nodejs that
# brings its own npm (e.g. nodesource's), so it is installed only when there is none.
if ! command -v npm >/dev/null; then
  $SUDO apt-get install -y -qq --no-install-recommends npm >/dev/null
fi
echo "limo-calib dependencies installed"
