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

add_subdirectory(src)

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
