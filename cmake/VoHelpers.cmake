# Helpers shared by src/, tests/, examples/ and benchmarks/.

# Flags applied per target (never globally).
function(vo_target_flags target)
  target_compile_features(${target} PUBLIC cxx_std_17)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wno-unused-parameter)
    if(VO_NATIVE)
      target_compile_options(${target} PRIVATE -march=native)
    endif()
    if(VO_SANITIZE)
      target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
      target_link_options(${target} PUBLIC -fsanitize=address,undefined)
    endif()
  endif()
endfunction()

# vo_add_component(<name> <dir>): an OBJECT library of <dir>/*.cpp. The shared
# library `vo` is the union of all components; tests of one area may link just
# the components they need.
function(vo_add_component name dir)
  file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  if(NOT _srcs)
    return()
  endif()
  add_library(vo_${name} OBJECT ${_srcs})
  set_target_properties(vo_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON
                                              CXX_VISIBILITY_PRESET default)
  target_include_directories(vo_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>)
  target_link_libraries(vo_${name} PUBLIC Eigen3::Eigen ${OpenCV_LIBS} Threads::Threads ${CMAKE_DL_LIBS})
  target_include_directories(vo_${name} SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
  vo_target_flags(vo_${name})
  set_property(GLOBAL APPEND PROPERTY VO_COMPONENTS vo_${name})
endfunction()

# vo_add_test(<name> SOURCES ... LIBS ...): a GoogleTest executable registered
# with ctest (gtest_discover_tests). LIBS defaults to the shared library vo::vo.
function(vo_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  if(NOT T_LIBS)
    set(T_LIBS vo::vo)
  endif()
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main GTest::gmock)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests ${PROJECT_SOURCE_DIR}/src)
  target_compile_definitions(${name} PRIVATE VO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  vo_target_flags(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()
