# The vo_run command-line contract, run against the built program (needs the
# examples): vo_run_cli_test.sh (help, exit codes, output files, ranges) and
# vo_run_bad_frame_test.sh (an unusable image mid-sequence is skipped, issue 14).
if(VO_BUILD_EXAMPLES)
  foreach(t CommandLineContract:vo_run_cli_test UnusableFrameIsSkipped:vo_run_bad_frame_test)
    string(REPLACE ":" ";" t ${t})
    list(GET t 0 name)
    list(GET t 1 script)
    add_test(NAME VoRunCli.${name}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${script}.sh $<TARGET_FILE:vo_run_program>
                     ${PROJECT_SOURCE_DIR})
    set_tests_properties(VoRunCli.${name} PROPERTIES TIMEOUT 300 LABELS cli)
  endforeach()
endif()
# vo_run --cahv against calib.txt on KITTI 06 (issue 15; skipped without the data).
if(VO_BUILD_EXAMPLES)
  add_test(NAME VoRunCli.CahvEquivalentToCalibTxt
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/vo_run_cahv_test.sh $<TARGET_FILE:vo_run_program>
                   ${PROJECT_SOURCE_DIR})
  set_tests_properties(VoRunCli.CahvEquivalentToCalibTxt PROPERTIES TIMEOUT 300 LABELS cli
                       SKIP_RETURN_CODE 77)
endif()
