# pytest files of the Python module, one ctest each, run with the interpreter
# the module was built for and the build's package folder first on the path.
if(NOT VO_PYTHON_ENABLED OR NOT VO_BUILD_EXAMPLES)
  return()
endif()
set(_env
  "PYTHONPATH=${VO_PYTHON_DIR}"
  "PYTHONDONTWRITEBYTECODE=1"
  "VO_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  "VO_RUN=$<TARGET_FILE:vo_run_program>"
  "VO_EVAL=$<TARGET_FILE:vo_eval_program>")
if(TARGET vo_gftt_plugin)
  list(APPEND _env "VO_GFTT_PLUGIN=$<TARGET_FILE:vo_gftt_plugin>")
endif()
file(GLOB _tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
foreach(t ${_tests})
  get_filename_component(stem ${t} NAME_WE)
  add_test(NAME python.${stem}
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${t}
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(python.${stem} PROPERTIES ENVIRONMENT "${_env}" TIMEOUT 300 LABELS python)
endforeach()
