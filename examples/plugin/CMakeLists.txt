# The example plugin: a MODULE library linked against the vo shared library.
add_library(vo_gftt_plugin MODULE gftt_detector_plugin.cpp)
target_link_libraries(vo_gftt_plugin PRIVATE vo::vo)
vo_target_flags(vo_gftt_plugin)
