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
