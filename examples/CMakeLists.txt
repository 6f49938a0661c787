# Each examples/<name>.cpp is a program linked against vo::vo. Targets are
# named <name>_program (component libraries own names like vo_eval); the
# executables keep the plain name.
file(GLOB _programs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(p ${_programs})
  get_filename_component(stem ${p} NAME_WE)
  add_executable(${stem}_program ${p})
  set_target_properties(${stem}_program PROPERTIES OUTPUT_NAME ${stem})
  target_link_libraries(${stem}_program PRIVATE vo::vo)
  target_include_directories(${stem}_program PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  vo_target_flags(${stem}_program)
  install(TARGETS ${stem}_program RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endforeach()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/plugin/CMakeLists.txt)
  add_subdirectory(plugin)
endif()
