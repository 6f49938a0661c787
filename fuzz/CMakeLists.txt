# Standalone libFuzzer project (not part of the default build):
#   CC=clang CXX=clang++ cmake -S fuzz -B build-fuzz && cmake --build build-fuzz -j2
# or simply scripts/fuzz.sh [seconds]. Compiles the vo sources the targets need
# directly with -fsanitize=fuzzer-no-link,address,undefined.
cmake_minimum_required(VERSION 3.25)
project(vo_fuzz LANGUAGES CXX)
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "fuzz/ needs clang (libFuzzer): CXX=clang++")
endif()
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()
set(VO_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/..)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d features2d)
find_package(Threads REQUIRED)

set(_san -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
# Everything but eval/ and sim/ (the readers, the config and every built-in stage).
set(_srcs "")
foreach(dir core camera io pipeline correlation geometry detector stereo_matcher tracker
            outlier_rejector motion_solver)
  file(GLOB _s CONFIGURE_DEPENDS ${VO_ROOT}/src/${dir}/*.cpp)
  list(APPEND _srcs ${_s})
endforeach()
add_library(vo_fuzz_lib STATIC ${_srcs})
target_compile_features(vo_fuzz_lib PUBLIC cxx_std_17)
target_include_directories(vo_fuzz_lib PUBLIC ${VO_ROOT}/include ${VO_ROOT}/src)
target_include_directories(vo_fuzz_lib SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(vo_fuzz_lib PUBLIC Eigen3::Eigen ${OpenCV_LIBS} Threads::Threads ${CMAKE_DL_LIBS})
target_compile_options(vo_fuzz_lib PUBLIC ${_san} -fsanitize=fuzzer-no-link)
target_link_options(vo_fuzz_lib PUBLIC ${_san})

foreach(t fuzz_config fuzz_kitti_calib fuzz_kitti_poses fuzz_euroc fuzz_cahv_file)
  add_executable(${t} ${t}.cpp)
  target_link_libraries(${t} PRIVATE vo_fuzz_lib)
  target_link_options(${t} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${t} PRIVATE VO_EUROC_DIR="${VO_ROOT}/fuzz/data/euroc")
endforeach()
