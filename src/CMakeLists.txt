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
