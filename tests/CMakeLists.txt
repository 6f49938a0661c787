find_package(GTest REQUIRED)
include(GoogleTest)

# Each folder of tests/ mirrors a folder of src/ and has a CMakeLists.txt
# (usually just vo_add_test_dir()).
file(GLOB _dirs LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT _dirs)
foreach(d ${_dirs})
  if(NOT IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${d} OR d STREQUAL "consumer" OR d STREQUAL "support")
    continue()
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${d}/CMakeLists.txt)
    add_subdirectory(${d})
  endif()
endforeach()
