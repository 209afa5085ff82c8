# SPDX-License-Identifier: Apache-2.0
# `cmake --install <build> [--prefix <dir>]`: the libraries, the headers, config/ and the CMake
# package limo_calib (find_package(limo_calib CONFIG), targets limo::<layer> and limo::limo);
# the CLI and the data install from their own folders. Nothing installed refers to the source
# or build tree (tests/package/test_package.sh checks it). Components (cmake/LimoPackage.cmake
# makes one Debian package of each): `runtime` (the CLI, the data, config/, the Python module)
# and `dev` (the headers, the static libraries, the CMake package).
include(CMakePackageConfigHelpers)

set(LIMO_INSTALL_CMAKE_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/limo_calib")
set(LIMO_INSTALL_DATA_DIR "${CMAKE_INSTALL_DATADIR}/limo_calib/data")
set(limo_layers limo_core limo_pipeline limo_io limo_sim limo_eval limo_report limo_bag_messages
                limo_bag_storage limo_bag limo)
install(TARGETS ${limo_layers}
  EXPORT limo_calibTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT dev
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY "${PROJECT_SOURCE_DIR}/include/limo" DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        COMPONENT dev)
install(DIRECTORY "${PROJECT_SOURCE_DIR}/config/"
        DESTINATION "${CMAKE_INSTALL_DATADIR}/limo_calib/config" COMPONENT runtime
        FILES_MATCHING PATTERN "*.yaml")
install(EXPORT limo_calibTargets NAMESPACE limo:: DESTINATION ${LIMO_INSTALL_CMAKE_DIR}
        COMPONENT dev)

configure_package_config_file("${PROJECT_SOURCE_DIR}/cmake/limo_calibConfig.cmake.in"
  "${PROJECT_BINARY_DIR}/limo_calibConfig.cmake"
  INSTALL_DESTINATION ${LIMO_INSTALL_CMAKE_DIR}
  PATH_VARS LIMO_INSTALL_DATA_DIR)
write_basic_package_version_file("${PROJECT_BINARY_DIR}/limo_calibConfigVersion.cmake"
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
set(limo_package_files "${PROJECT_BINARY_DIR}/limo_calibConfig.cmake"
                       "${PROJECT_BINARY_DIR}/limo_calibConfigVersion.cmake")
if(LIMO_HAVE_ROSBAG)
  list(APPEND limo_package_files "${PROJECT_SOURCE_DIR}/cmake/FindRosbagStorage.cmake")
endif()
install(FILES ${limo_package_files} DESTINATION ${LIMO_INSTALL_CMAKE_DIR} COMPONENT dev)
