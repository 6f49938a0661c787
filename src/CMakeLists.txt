# One OBJECT component per folder; `vo` (shared) is their union.
# Folders owned as a whole: one component each. Stage folders (one file per
# implementation) and geometry: one component per file.
foreach(dir core camera io sim eval correlation pipeline app)
  vo_add_component(${dir} ${dir})
endforeach()
foreach(dir geometry detector stereo_matcher tracker outlier_rejector motion_solver refiner)
  vo_add_file_components(${dir})
endforeach()
get_property(_components GLOBAL PROPERTY VO_COMPONENTS)
set(_objects "")
foreach(c ${_components})
  list(APPEND _objects $<TARGET_OBJECTS:${c}>)
endforeach()
add_library(vo SHARED ${_objects})
add_library(vo::vo ALIAS vo)
set_target_properties(vo PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
                                    EXPORT_NAME vo)
target_include_directories(vo PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(vo PUBLIC Eigen3::Eigen ${OpenCV_LIBS} PRIVATE Threads::Threads ${CMAKE_DL_LIBS})
vo_target_flags(vo)
# Only the public API leaves libvo.so (cmake/vo.map; issue 13). GNU ld and lld
# read version scripts; elsewhere everything stays exported as before.
if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
  target_link_options(vo PRIVATE "LINKER:--version-script=${PROJECT_SOURCE_DIR}/cmake/vo.map")
  set_property(TARGET vo APPEND PROPERTY LINK_DEPENDS ${PROJECT_SOURCE_DIR}/cmake/vo.map)
endif()
# Every component as one static archive, for the tests and benchmarks that
# exercise vo::internal helpers libvo.so no longer exports ("// vo-test-libs:
# vo_objects"); built only when one of them asks for it.
add_library(vo_objects STATIC EXCLUDE_FROM_ALL ${_objects})
target_include_directories(vo_objects PUBLIC ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(vo_objects PUBLIC Eigen3::Eigen ${OpenCV_LIBS} Threads::Threads ${CMAKE_DL_LIBS})
