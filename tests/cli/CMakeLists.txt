# The vo_run command-line contract, run against the built program (needs the
# examples).
if(VO_BUILD_EXAMPLES)
  add_test(NAME VoRunCli.CommandLineContract
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/vo_run_cli_test.sh $<TARGET_FILE:vo_run_program>
                   ${PROJECT_SOURCE_DIR})
  set_tests_properties(VoRunCli.CommandLineContract PROPERTIES TIMEOUT 300 LABELS cli)
endif()
# vo_run --cahv against calib.txt on KITTI 06 (issue 15; skipped without the data).
if(VO_BUILD_EXAMPLES)
  add_test(NAME VoRunCli.CahvEquivalentToCalibTxt
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/vo_run_cahv_test.sh $<TARGET_FILE:vo_run_program>
                   ${PROJECT_SOURCE_DIR})
  set_tests_properties(VoRunCli.CahvEquivalentToCalibTxt PROPERTIES TIMEOUT 300 LABELS cli
                       SKIP_RETURN_CODE 77)
endif()
