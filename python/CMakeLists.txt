# SPDX-License-Identifier: Apache-2.0
# Copyright (c) 2026 the limo-calib authors
# The Python module limo_calib (pybind11 over the library's layers): built into
# <build>/python/ with its stub file limo_calib.pyi, so `PYTHONPATH=<build>/python python3` can
# import it, installed by `cmake --install` (component runtime) into LIMO_PYTHON_INSTALL_DIR,
# and tested by the pytest suite tests/python (ctest test `python_limo_calib`).
# LIMO_BUILD_PYTHON (root CMakeLists.txt): AUTO builds it when pybind11, Python 3 (interpreter
# and development headers) and numpy are found, ON requires them, OFF skips it.

if(LIMO_BUILD_PYTHON STREQUAL "OFF")
  return()
endif()
if(LIMO_SANITIZE)
  # An extension built with the sanitizers cannot be loaded by an uninstrumented python3.
  if(LIMO_BUILD_PYTHON STREQUAL "ON")
    message(FATAL_ERROR "LIMO_BUILD_PYTHON=ON cannot be combined with LIMO_SANITIZE")
  endif()
  message(STATUS "limo: Python module off (sanitizer build)")
  return()
endif()

# Debian's python3-numpy and python3-pytest belong to /usr/bin/python3: prefer it to another
# python3 earlier on PATH (pyenv, a virtualenv) unless one is named with -DPython3_EXECUTABLE.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
set(limo_python_missing "")
if(NOT Python3_Interpreter_FOUND OR NOT Python3_Development.Module_FOUND)
  set(limo_python_missing "python3-dev")
else()
  execute_process(COMMAND "${Python3_EXECUTABLE}" -c "import numpy"
                  RESULT_VARIABLE limo_numpy_rc OUTPUT_QUIET ERROR_QUIET)
  if(NOT limo_numpy_rc EQUAL 0)
    set(limo_python_missing "python3-numpy")
  endif()
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 CONFIG QUIET)
  if(NOT pybind11_FOUND)
    list(APPEND limo_python_missing "pybind11-dev")
  endif()
endif()
if(limo_python_missing)
  list(JOIN limo_python_missing " " limo_python_missing)
  if(LIMO_BUILD_PYTHON STREQUAL "ON")
    message(FATAL_ERROR "LIMO_BUILD_PYTHON=ON needs: apt-get install ${limo_python_missing} "
                        "(or run scripts/install_deps.sh)")
  endif()
  message(STATUS "limo: Python module off (${limo_python_missing} not found)")
  return()
endif()
message(STATUS "limo: Python module limo_calib for ${Python3_EXECUTABLE}")

# NO_EXTRAS: no LTO (its serial link step warns on every build; the layers are not LTO objects)
# and no strip (`cmake --install --strip` does it).
pybind11_add_module(limo_calib_python MODULE NO_EXTRAS src/module.cpp src/convert.cpp)
set_target_properties(limo_calib_python PROPERTIES
  OUTPUT_NAME limo_calib
  LIBRARY_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/python"
  CXX_EXTENSIONS OFF)
target_compile_features(limo_calib_python PRIVATE cxx_std_17)
target_compile_definitions(limo_calib_python PRIVATE LIMO_VERSION="${PROJECT_VERSION}")
target_link_libraries(limo_calib_python PRIVATE limo::limo limo::sim limo::bag yaml-cpp)
limo_set_warnings(limo_calib_python)
# The stub file next to the module, where type checkers and IDEs look for it.
configure_file(limo_calib.pyi "${PROJECT_BINARY_DIR}/python/limo_calib.pyi" COPYONLY)

# Relative to the prefix: Debian's python3 searches /usr/lib/python3/dist-packages (not
# CMAKE_INSTALL_LIBDIR, lib/x86_64-linux-gnu).
set(LIMO_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE STRING
    "Where cmake --install puts the Python module, relative to the prefix")
install(TARGETS limo_calib_python LIBRARY DESTINATION ${LIMO_PYTHON_INSTALL_DIR}
        COMPONENT runtime)
install(FILES limo_calib.pyi DESTINATION ${LIMO_PYTHON_INSTALL_DIR} COMPONENT runtime)

# The pytest suite (python3-pytest): the module from the build tree, the CLI to compare with.
if(LIMO_BUILD_TESTS)
  execute_process(COMMAND "${Python3_EXECUTABLE}" -c "import pytest"
                  RESULT_VARIABLE limo_pytest_rc OUTPUT_QUIET ERROR_QUIET)
  if(limo_pytest_rc EQUAL 0)
    set(limo_python_env "PYTHONPATH=${PROJECT_BINARY_DIR}/python" "MPLBACKEND=Agg"
                        "LIMO_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
    if(TARGET limo_cli)
      list(APPEND limo_python_env "LIMO_CLI=$<TARGET_FILE:limo_cli>")
    endif()
    add_test(NAME python_limo_calib
             COMMAND "${Python3_EXECUTABLE}" -m pytest -q -p no:cacheprovider
                     "${PROJECT_SOURCE_DIR}/tests/python"
             WORKING_DIRECTORY "${PROJECT_BINARY_DIR}")
    set_tests_properties(python_limo_calib PROPERTIES ENVIRONMENT "${limo_python_env}"
                                                      LABELS slow TIMEOUT 600)
  else()
    message(STATUS "limo: the Python tests are off (python3-pytest not found)")
  endif()
endif()
