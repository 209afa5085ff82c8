# SPDX-License-Identifier: Apache-2.0
# limo_require(<Package> <version or ""> <debian-package> [extra find_package args])
# find_package with a failure message that names the Debian package to install.
macro(limo_require pkg version debian)
  if("${version}" STREQUAL "")
    find_package(${pkg} QUIET ${ARGN})
  else()
    find_package(${pkg} ${version} QUIET ${ARGN})
  endif()
  if(NOT ${pkg}_FOUND)
    message(FATAL_ERROR "limo-calib needs ${pkg} ${version}: apt-get install ${debian} "
                        "(or run scripts/install_deps.sh)")
  endif()
endmacro()

# Warnings applied PRIVATE to every target of the project.
function(limo_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow
                                           -Wnon-virtual-dtor -Wcast-align -Wunused)
  if(LIMO_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# limo_add_layer(<layer> SOURCES <files...> [PUBLIC <targets...>] [PRIVATE <targets...>])
# One layer of the library: the target limo_<layer> (alias limo::<layer>) from src/<layer>/.
# Public headers live in include/limo/<layer>/; the layer's private headers stay in src/<layer>/
# and are reachable only from the project's own sources (PRIVATE include path, never PUBLIC).
function(limo_add_layer layer)
  cmake_parse_arguments(L "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(limo_${layer} ${L_SOURCES})
  add_library(limo::${layer} ALIAS limo_${layer})
  target_compile_features(limo_${layer} PUBLIC cxx_std_17)
  set_target_properties(limo_${layer} PROPERTIES CXX_EXTENSIONS OFF POSITION_INDEPENDENT_CODE ON
                                                 EXPORT_NAME ${layer})
  target_include_directories(limo_${layer}
    PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
    PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(limo_${layer} PUBLIC ${L_PUBLIC} PRIVATE ${L_PRIVATE})
  limo_set_warnings(limo_${layer})
endfunction()
