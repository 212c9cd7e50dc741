# Tests of this area are added here.
# `janssen moments`: spawns the built executable.
janssen_add_catch_test(test_cmd_moments
  SOURCES test_cmd_moments.cpp
  LIBS janssen::core LABELS validation)
add_dependencies(test_cmd_moments janssen_cli_main)

# fill/measure
janssen_add_catch_test(test_scene SOURCES test_scene.cpp LIBS janssen_cli LABELS validation)

# pipeline: the tiny scene end to end (default run), the quick scene as a long validation run.
add_test(NAME pipeline_tiny_scene_end_to_end
  COMMAND /bin/sh -c "rm -rf \"$2\" && \"$0\" pipeline --scene tiny --out \"$2\" && \"$0\" pipeline --scene tiny --out \"$2\" | grep -q 'stage fill: up to date' && /usr/bin/python3 \"$1\" \"$2\" --janssen \"$0\""
    $<TARGET_FILE:janssen_cli_main> ${CMAKE_CURRENT_SOURCE_DIR}/check_pipeline_output.py ${CMAKE_CURRENT_BINARY_DIR}/pipeline_tiny)
set_tests_properties(pipeline_tiny_scene_end_to_end PROPERTIES LABELS "validation;pipeline" TIMEOUT 600
  FIXTURES_SETUP pipeline_tiny)
add_test(NAME pipeline_report_without_matplotlib
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_report_without_matplotlib.py
    ${CMAKE_CURRENT_BINARY_DIR}/pipeline_tiny ${PROJECT_SOURCE_DIR}/validation/report/make_report.py)
set_tests_properties(pipeline_report_without_matplotlib PROPERTIES LABELS "validation;pipeline" TIMEOUT 120
  FIXTURES_REQUIRED pipeline_tiny)
if(JANSSEN_LONG_TESTS)
  add_test(NAME pipeline_quick_scene_end_to_end
    COMMAND /bin/sh -c "rm -rf \"$2\" && \"$0\" pipeline --scene quick --threads 2 --out \"$2\" && /usr/bin/python3 \"$1\" \"$2\""
      $<TARGET_FILE:janssen_cli_main> ${CMAKE_CURRENT_SOURCE_DIR}/check_pipeline_output.py ${CMAKE_CURRENT_BINARY_DIR}/pipeline_quick)
  set_tests_properties(pipeline_quick_scene_end_to_end PROPERTIES LABELS "long;pipeline" TIMEOUT 1800)
endif()

# `janssen estimate` (the command's CSV readers, JSON writer and error messages).
janssen_add_catch_test(test_cmd_estimate
  SOURCES test_cmd_estimate.cpp
  LIBS janssen_cli nlohmann_json::nlohmann_json LABELS estimation)
janssen_add_catch_test(test_fill_measure SOURCES test_fill_measure.cpp LIBS janssen_cli LABELS validation)

# pipeline over a scene list: each scene complete in DIR/<name>/, and a comparison table row per scene.
add_test(NAME pipeline_scene_list_writes_a_comparison
  COMMAND /bin/sh -c "rm -rf \"$2\" && \"$0\" pipeline --scene \"tiny,$3\" --out \"$2\" && /usr/bin/python3 \"$1\" \"$2/tiny\" && /usr/bin/python3 \"$1\" \"$2/tiny-disks\" && test $(grep -c '^| tiny' \"$2/comparison.md\") -eq 2"
    $<TARGET_FILE:janssen_cli_main> ${CMAKE_CURRENT_SOURCE_DIR}/check_pipeline_output.py ${CMAKE_CURRENT_BINARY_DIR}/pipeline_list
    ${CMAKE_CURRENT_SOURCE_DIR}/data/tiny-disks.toml)
set_tests_properties(pipeline_scene_list_writes_a_comparison PROPERTIES LABELS "validation;pipeline" TIMEOUT 600)
