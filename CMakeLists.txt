cmake_minimum_required(VERSION 3.22)
project(form VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FORM_BUILD_TESTS "Build the tests" ON)
option(FORM_BUILD_BENCH "Build the benchmarks" ON)
option(FORM_NATIVE "Compile for this machine's CPU (-march=native)" OFF)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(tsl-robin-map REQUIRED)

# Warnings as errors on our own code only.
add_library(form_warnings INTERFACE)
target_compile_options(form_warnings INTERFACE -Wall -Wextra -Wpedantic -Werror)
if(FORM_NATIVE)
  add_compile_options(-march=native)
endif()

add_subdirectory(cpp/form)
add_subdirectory(cpp/form_io)
add_subdirectory(cpp/form_eval)
add_subdirectory(cpp/form_sim)
add_subdirectory(apps/form)

if(FORM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FORM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(FORM_FUZZ)  # libFuzzer targets (clang only), see scripts/fuzz.sh
  add_subdirectory(fuzz)
endif()

# Python bindings (python/). AUTO (default): built when pybind11 and Python 3 headers are
# found, re-checked at every configure. Debian's interpreter is preferred, as NumPy and
# pytest come from Debian packages.
set(FORM_BUILD_PYTHON AUTO CACHE STRING "Build the Python bindings: AUTO (when pybind11 is found), ON or OFF")
if(FORM_BUILD_PYTHON)  # AUTO and ON
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 3.8 COMPONENTS Interpreter Development.Module QUIET)
  find_package(pybind11 2.6 CONFIG QUIET)
  if(Python3_FOUND AND pybind11_FOUND)
    add_subdirectory(python)
  elseif(NOT FORM_BUILD_PYTHON STREQUAL "AUTO")
    message(FATAL_ERROR "FORM_BUILD_PYTHON=ON needs pybind11 and Python 3 headers (scripts/install_deps.sh)")
  else()
    message(STATUS "form: Python bindings skipped (pybind11 or Python 3 headers not found)")
  endif()
endif()
