cmake_minimum_required(VERSION 3.25)
project(vo VERSION 0.1.0 LANGUAGES CXX)

# Top-level builds default to Release; no global compiler flags are set.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(VO_IS_TOP_LEVEL ${PROJECT_IS_TOP_LEVEL})
option(VO_BUILD_TESTS "Build the unit tests" ${VO_IS_TOP_LEVEL})
option(VO_BUILD_EXAMPLES "Build the example programs" ${VO_IS_TOP_LEVEL})
option(VO_BUILD_BENCHMARKS "Build the Google benchmarks" ${VO_IS_TOP_LEVEL})
option(VO_NATIVE "Compile for the build machine's CPU (-march=native); off = portable x86-64" OFF)
option(VO_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(VO_TSAN "Build with ThreadSanitizer (scripts/tsan.sh; not with VO_SANITIZE)" OFF)
if(VO_TSAN AND VO_SANITIZE)
  message(FATAL_ERROR "VO_TSAN and VO_SANITIZE cannot be combined (one sanitizer runtime per build)")
endif()
option(VO_PCH "Precompile the Eigen/OpenCV/STL (and GoogleTest) headers (faster builds)" ON)

include(GNUInstallDirs)
list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(VoHelpers)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d features2d)
find_package(Threads REQUIRED)
if(VO_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
vo_add_pch_owners()

# The Python module (python/): on when pybind11 and a Python with its
# development files are found. Debian's /usr/bin/python3 is preferred: it is
# the interpreter that sees Debian's numpy, pytest and distributed (a pyenv
# or venv python3 earlier on PATH usually does not). Override with
# -DPython3_EXECUTABLE=...
if(VO_IS_TOP_LEVEL AND NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python for the vo module and its tests")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
if(Python3_FOUND)
  find_package(pybind11 CONFIG QUIET)
endif()
# AUTO (the default) decides at every configure, so a build folder configured
# before pybind11 was installed picks the module up later.
set(VO_BUILD_PYTHON AUTO CACHE STRING
    "Build the Python module vo (pybind11): ON, OFF, or AUTO = ON when pybind11 and the Python development files are found")
set_property(CACHE VO_BUILD_PYTHON PROPERTY STRINGS AUTO ON OFF)
if(VO_BUILD_PYTHON STREQUAL "AUTO")
  set(VO_PYTHON_ENABLED OFF)
  if(VO_IS_TOP_LEVEL AND Python3_FOUND AND pybind11_FOUND)
    set(VO_PYTHON_ENABLED ON)
  endif()
elseif(VO_BUILD_PYTHON)
  set(VO_PYTHON_ENABLED ON)
else()
  set(VO_PYTHON_ENABLED OFF)
endif()

add_subdirectory(src)
if(VO_PYTHON_ENABLED)
  add_subdirectory(python)
endif()

if(VO_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(VO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(VO_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

include(VoInstall)
