# Each examples/<name>.cpp is a program linked against vo::vo. Targets are
# named <name>_program (component libraries own names like vo_eval); the
# executables keep the plain name.
# Installed programs find libvo relative to themselves (RUNPATH
# $ORIGIN/../lib), so any install prefix works without LD_LIBRARY_PATH.
file(GLOB _programs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
file(RELATIVE_PATH _bin_to_lib ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBDIR})
foreach(p ${_programs})
  get_filename_component(stem ${p} NAME_WE)
  add_executable(${stem}_program ${p})
  set_target_properties(${stem}_program PROPERTIES OUTPUT_NAME ${stem}
                                                   INSTALL_RPATH "$ORIGIN/${_bin_to_lib}")
  target_link_libraries(${stem}_program PRIVATE vo::vo)
  target_include_directories(${stem}_program PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  vo_target_flags(${stem}_program)
  install(TARGETS ${stem}_program RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endforeach()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/plugin/CMakeLists.txt)
  add_subdirectory(plugin)
endif()
