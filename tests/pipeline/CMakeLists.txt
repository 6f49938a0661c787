add_library(vo_wrong_version_plugin MODULE wrong_version_plugin.cpp)
target_link_libraries(vo_wrong_version_plugin PRIVATE vo::vo)
add_library(vo_old_version_plugin MODULE old_version_plugin.cpp)
target_link_libraries(vo_old_version_plugin PRIVATE vo::vo)
add_library(vo_not_a_plugin MODULE not_a_plugin.cpp)

find_package(OpenCV 4 REQUIRED COMPONENTS video)
vo_add_test_dir()
foreach(t vo_pipeline_pipeline_test vo_pipeline_plugin_test)
  if(TARGET ${t})
    target_link_libraries(${t} PRIVATE opencv_video)
  endif()
endforeach()
if(TARGET vo_pipeline_plugin_test)
  add_dependencies(vo_pipeline_plugin_test vo_wrong_version_plugin vo_old_version_plugin
                   vo_not_a_plugin)
  target_compile_definitions(vo_pipeline_plugin_test PRIVATE
    VO_WRONG_VERSION_PLUGIN="$<TARGET_FILE:vo_wrong_version_plugin>"
    VO_OLD_VERSION_PLUGIN="$<TARGET_FILE:vo_old_version_plugin>"
    VO_NOT_A_PLUGIN="$<TARGET_FILE:vo_not_a_plugin>")
  if(TARGET vo_gftt_plugin)
    add_dependencies(vo_pipeline_plugin_test vo_gftt_plugin)
    target_compile_definitions(vo_pipeline_plugin_test PRIVATE
      VO_GFTT_PLUGIN="$<TARGET_FILE:vo_gftt_plugin>")
  endif()
endif()
