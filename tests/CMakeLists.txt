find_package(GTest REQUIRED)
include(GoogleTest)

# Each folder of tests/ mirrors a folder of src/. A folder with its own
# CMakeLists.txt defines its tests; otherwise all its *_test.cpp files form one
# executable vo_<folder>_test linked against vo::vo.
file(GLOB _dirs LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT _dirs)
foreach(d ${_dirs})
  if(NOT IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${d} OR d STREQUAL "consumer" OR d STREQUAL "support")
    continue()
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${d}/CMakeLists.txt)
    add_subdirectory(${d})
  else()
    file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${d}/*_test.cpp)
    if(_srcs)
      vo_add_test(vo_${d}_test SOURCES ${_srcs})
    endif()
  endif()
endforeach()
