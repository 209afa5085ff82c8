# SPDX-License-Identifier: Apache-2.0
# Copyright (c) 2026 the limo-calib authors
# `cpack -G DEB` (scripts/package_deb.sh): one Debian package per install component, installed
# under /usr, from the targets already built (cpack runs the install, it builds nothing):
#   limo-calib      component `runtime`: /usr/bin/limo, the simulator's data, config/ and the
#                   Python module limo_calib -- what a robot installs;
#   limo-calib-dev  component `dev`: the headers, the static libraries and the CMake package
#                   (find_package(limo_calib CONFIG)); depends on limo-calib of the same version
#                   and on the -dev packages limo_calibConfig.cmake's find_dependency asks for.
# Anything installed without one of these two components (the ROS1 nodes of ros/ install
# nothing) is in neither package. The shared libraries the binaries link (Ceres, TBB, yaml-cpp,
# ..., the ROS1 bag libraries when the bag layer is built) become Depends through
# dpkg-shlibdeps (dpkg-dev, with `file`).
# Included from the root CMakeLists.txt after LimoInstall: every component's install() calls
# may come before or after this file, cpack reads them from the build tree.

# Only for limo-calib itself: a project that adds it with add_subdirectory keeps its own CPack.
if(NOT PROJECT_IS_TOP_LEVEL)
  return()
endif()

set(LIMO_PACKAGE_MAINTAINER "the limo-calib authors <limo-calib@example.org>"
    CACHE STRING "Maintainer field of the Debian packages (name <email>)")
set(LIMO_PACKAGE_HOMEPAGE "https://example.org/limo-calib"
    CACHE STRING "Homepage field of the Debian packages")

# Both packages say where their licence is, the Debian way.
install(FILES "${PROJECT_SOURCE_DIR}/cmake/debian/copyright"
        DESTINATION "${CMAKE_INSTALL_DATADIR}/doc/limo-calib" COMPONENT runtime)
install(FILES "${PROJECT_SOURCE_DIR}/cmake/debian/copyright"
        DESTINATION "${CMAKE_INSTALL_DATADIR}/doc/limo-calib-dev" COMPONENT dev)

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME limo-calib)
set(CPACK_PACKAGE_VENDOR "the limo-calib authors")
set(CPACK_PACKAGE_CONTACT "${LIMO_PACKAGE_MAINTAINER}")
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
set(CPACK_PACKAGE_HOMEPAGE_URL "${LIMO_PACKAGE_HOMEPAGE}")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_PACKAGE_DIRECTORY "${PROJECT_BINARY_DIR}/packages")
set(CPACK_STRIP_FILES ON)  # the executables and shared objects (static libraries keep symbols)
set(CPACK_COMPONENTS_ALL runtime dev)
set(CPACK_DEB_COMPONENT_INSTALL ON)

set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # limo-calib_0.1.0_amd64.deb, limo-calib-dev_0.1.0_...
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${LIMO_PACKAGE_MAINTAINER}")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
# gzip: xz would make limo-calib 1.2 MB smaller (1.7 MB) but double cpack's time in CI.
set(CPACK_DEBIAN_COMPRESSION_TYPE gzip)

# limo-calib: the CLI (its shared-library Depends from dpkg-shlibdeps), the data, config/ and
# the Python module, built for Debian 12's Python 3.11.
set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME limo-calib)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SECTION science)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_DEPENDS "python3 (>= 3.11), python3 (<< 3.12), python3-numpy")
set(CPACK_DEBIAN_RUNTIME_DESCRIPTION
    "calibration of a LiDAR on a spinning motor
Targetless, on-site calibration of a LiDAR on a spinning motor (a Livox
Mid-360 on a single-axis motor) from one short scan of whatever is around.
.
This package has the command-line tool limo (calibrate from point files and
an encoder CSV or from ROS 1 and ROS 2 bags, simulate, evaluate, export the
result for URDF, xacro or a static transform, HTML reports), the data of
its ground-truth simulator, the default configuration and the Python
module limo_calib.")

# limo-calib-dev: the static libraries link, even privately, the libraries below, so a
# find_package(limo_calib) consumer needs their -dev packages (cmake/limo_calibConfig.cmake.in).
set(limo_dev_depends
    "limo-calib (= ${PROJECT_VERSION})" libeigen3-dev libceres-dev libtbb-dev libyaml-cpp-dev
    liblzf-dev libzstd-dev liblz4-dev libsqlite3-dev zlib1g-dev pkg-config)
if(LIMO_HAVE_ROSBAG)
  # cmake/FindRosbagStorage.cmake, installed next to the package's config file.
  list(APPEND limo_dev_depends librosbag-storage-dev libsensor-msgs-dev libstd-msgs-dev)
endif()
list(JOIN limo_dev_depends ", " CPACK_DEBIAN_DEV_PACKAGE_DEPENDS)
set(CPACK_DEBIAN_DEV_PACKAGE_NAME limo-calib-dev)
set(CPACK_DEBIAN_DEV_PACKAGE_SECTION libdevel)
set(CPACK_DEBIAN_DEV_PACKAGE_RECOMMENDS "cmake, g++")
set(CPACK_DEBIAN_DEV_DESCRIPTION
    "calibration of a LiDAR on a spinning motor (development files)
Targetless, on-site calibration of a LiDAR on a spinning motor (a Livox
Mid-360 on a single-axis motor) from one short scan of whatever is around.
.
This package has the C++17 headers (the umbrella header limo/limo.hpp), the
static libraries of every layer and the CMake package:
find_package(limo_calib CONFIG) gives the targets limo::limo, limo::sim,
limo::eval, limo::report and limo::bag.")

include(CPack)
