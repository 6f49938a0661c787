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
  vo_add_object_library(${name} ${_srcs})
endfunction()

# vo_add_file_components(<dir>): one OBJECT component vo_<dir>_<stem> per
# <dir>/<stem>.cpp (stage folders, where each file is one implementation).
function(vo_add_file_components dir)
  file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  foreach(src ${_srcs})
    get_filename_component(stem ${src} NAME_WE)
    vo_add_object_library(${dir}_${stem} ${src})
  endforeach()
endfunction()

function(vo_add_object_library name)
  add_library(vo_${name} OBJECT ${ARGN})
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

# vo_add_test_dir(): one test executable per *_test.cpp of the current folder.
# A line "// vo-test-libs: vo_core vo_detector_forstner" in the test source
# links just those components (for isolated development); otherwise vo::vo.
function(vo_add_test_dir)
  file(GLOB _tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
  get_filename_component(_dir ${CMAKE_CURRENT_SOURCE_DIR} NAME)
  foreach(t ${_tests})
    get_filename_component(stem ${t} NAME_WE)
    file(STRINGS ${t} _line REGEX "^// vo-test-libs:")
    if(_line)
      string(REGEX REPLACE "^// vo-test-libs:" "" _libs "${_line}")
      separate_arguments(_libs)
    else()
      set(_libs vo::vo)
    endif()
    vo_add_test(vo_${_dir}_${stem} SOURCES ${t} LIBS ${_libs})
  endforeach()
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
