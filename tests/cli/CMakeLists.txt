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
    ${CMAKE_CURRENT_BINARY_DIR}/pipeline_tiny ${PROJECT_SOURCE_DIR}/cli/report/make_report.py)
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
janssen_add_catch_test(test_fill_measure SOURCES test_fill_measure.cpp LIBS janssen_cli nlohmann_json::nlohmann_json LABELS validation)
if(JANSSEN_LONG_TESTS)
  # Issue 18's done-when on the quick filling: the width mean of syy matches S(x) (smoothed by the kernel, w = 0.2 R)
  # within 5% from x = 2 to the floor layer, and K = sxx / syy in every row (docs/fields.md: raw S misses 5% at 9% of depths).
  add_test(NAME stress_field_quick_width_integral_matches_S
    COMMAND /bin/sh -c "rm -rf \"$2\" && mkdir -p \"$2\" && \"$0\" fill --scene quick --threads 2 --out \"$2/filling.h5\" && \"$0\" measure \"$2/filling.h5\" --out \"$2/profiles.h5\" --csv-dir \"$2\" --stress-field && /usr/bin/python3 \"$1\" \"$2\" --smooth 0.2"
      $<TARGET_FILE:janssen_cli_main> ${CMAKE_CURRENT_SOURCE_DIR}/check_stress_field.py ${CMAKE_CURRENT_BINARY_DIR}/stress_field_quick)
  set_tests_properties(stress_field_quick_width_integral_matches_S PROPERTIES LABELS "long;fields" TIMEOUT 1800)
endif()

# pipeline over a scene list: each scene complete in DIR/<name>/, and a comparison table row per scene.
add_test(NAME pipeline_scene_list_writes_a_comparison
  COMMAND /bin/sh -c "rm -rf \"$2\" && \"$0\" pipeline --scene \"tiny,$3\" --out \"$2\" && /usr/bin/python3 \"$1\" \"$2/tiny\" && /usr/bin/python3 \"$1\" \"$2/tiny-disks\" && test $(grep -c '^| tiny' \"$2/comparison.md\") -eq 2"
    $<TARGET_FILE:janssen_cli_main> ${CMAKE_CURRENT_SOURCE_DIR}/check_pipeline_output.py ${CMAKE_CURRENT_BINARY_DIR}/pipeline_list
    ${CMAKE_CURRENT_SOURCE_DIR}/data/tiny-disks.toml)
set_tests_properties(pipeline_scene_list_writes_a_comparison PROPERTIES LABELS "validation;pipeline" TIMEOUT 600)

# `janssen ensemble` (docs/ensemble.md): seeds, scenes, rank split and the statistics (unit), then
# the tiny scene end to end: 3 realizations 2 at a time and a rerun that redoes nothing; with
# `mpiexec -np 2` (identical files); an interrupted realization resumed from its checkpoint; the
# report without matplotlib.
janssen_add_catch_test(test_ensemble SOURCES test_ensemble.cpp LIBS janssen_cli LABELS validation)
set(_ens ${CMAKE_CURRENT_BINARY_DIR}/ensemble_tiny)
add_test(NAME ensemble_tiny_local_runs_and_reruns_nothing
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_ensemble.py local $<TARGET_FILE:janssen_cli_main> ${_ens}/local)
set_tests_properties(ensemble_tiny_local_runs_and_reruns_nothing PROPERTIES LABELS "validation;ensemble" TIMEOUT 300
  FIXTURES_SETUP ensemble_tiny)
add_test(NAME ensemble_resumes_an_interrupted_realization
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_ensemble.py resume $<TARGET_FILE:janssen_cli_main> ${_ens}/local ${_ens}/resume)
set_tests_properties(ensemble_resumes_an_interrupted_realization PROPERTIES LABELS "validation;ensemble" TIMEOUT 300
  FIXTURES_REQUIRED ensemble_tiny)
add_test(NAME ensemble_report_without_matplotlib
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_ensemble.py nofigures $<TARGET_FILE:janssen_cli_main> ${_ens}/local ${_ens}/nofigures
    ${CMAKE_CURRENT_SOURCE_DIR}/no_matplotlib)
set_tests_properties(ensemble_report_without_matplotlib PROPERTIES LABELS "validation;ensemble" TIMEOUT 120
  FIXTURES_REQUIRED ensemble_tiny)
if(JANSSEN_HAVE_MPI AND MPIEXEC_EXECUTABLE)
  add_test(NAME ensemble_mpi_two_ranks_match_the_local_run
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_ensemble.py mpi $<TARGET_FILE:janssen_cli_main> ${MPIEXEC_EXECUTABLE} ${_ens}/local ${_ens}/mpi)
  set_tests_properties(ensemble_mpi_two_ranks_match_the_local_run PROPERTIES LABELS "validation;ensemble;mpi" TIMEOUT 300
    FIXTURES_REQUIRED ensemble_tiny)
endif()

# `janssen export` (issue 20): the tiny filling as .vtp, extended XYZ and LAMMPS dump, each read back;
# a disk filling round-tripped through LAMMPS dumps and `janssen import-lammps`.
add_test(NAME export_formats_read_back_and_a_disk_dump_round_trip
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_export.py $<TARGET_FILE:janssen_cli_main>
    ${CMAKE_CURRENT_BINARY_DIR}/pipeline_tiny/filling.h5 ${CMAKE_CURRENT_SOURCE_DIR}/data/tiny-disks.toml
    ${CMAKE_CURRENT_BINARY_DIR}/export)
set_tests_properties(export_formats_read_back_and_a_disk_dump_round_trip PROPERTIES LABELS "validation;export" TIMEOUT 300
  FIXTURES_REQUIRED pipeline_tiny)

# The shipped LAMMPS deck (validation/peers/lammps/) on a 40-disk silo, imported, measured and
# estimated; skipped with a message when lmp is not installed (./run.sh validate installs lammps).
add_test(NAME lammps_deck_silo_imports_with_a_static_balance_below_1e-3_W
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_lammps_import.py $<TARGET_FILE:janssen_cli_main>
    ${PROJECT_SOURCE_DIR}/validation/peers/lammps ${CMAKE_CURRENT_BINARY_DIR}/lammps_import)
set_tests_properties(lammps_deck_silo_imports_with_a_static_balance_below_1e-3_W PROPERTIES
  LABELS "validation;lammps" TIMEOUT 900 SKIP_RETURN_CODE 77)

# `janssen study` (docs/studies.md): --set on an unknown key writes nothing; the tiny scene at two
# tangential-slip levels x 3 realizations, 2 at a time: study.json of the issue's shape, finite
# values, common seeds; a rerun redoes nothing.
add_test(NAME study_tiny_two_levels_writes_study_json_and_reruns_nothing
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_study.py $<TARGET_FILE:janssen_cli_main> ${CMAKE_CURRENT_BINARY_DIR}/study_tiny)
set_tests_properties(study_tiny_two_levels_writes_study_json_and_reruns_nothing PROPERTIES LABELS "validation;study" TIMEOUT 600)

# Progress lines on stderr (cli/src/progress.hpp): a log, --quiet, a terminal, simulate's JSON unchanged.
add_test(NAME progress_lines_in_a_log_on_a_terminal_and_quiet
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_progress.py $<TARGET_FILE:janssen_cli_main>
    ${CMAKE_CURRENT_BINARY_DIR}/progress)
set_tests_properties(progress_lines_in_a_log_on_a_terminal_and_quiet PROPERTIES LABELS "validation;progress" TIMEOUT 300)

# Option messages of every subcommand (cli_common.hpp, check_option).
janssen_add_catch_test(test_option_messages SOURCES test_option_messages.cpp LIBS janssen_cli LABELS cli)

# The tiny pipeline's report.html in headless Chromium (label `browser`; ./run.sh validate runs it,
# installing Debian's chromium). Skipped (exit 77) when Chromium is absent.
add_test(NAME report_renders_in_headless_chromium
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_report_browser.py ${CMAKE_CURRENT_BINARY_DIR}/pipeline_tiny
    --screenshot ${CMAKE_CURRENT_BINARY_DIR}/report_screenshot.png)
set_tests_properties(report_renders_in_headless_chromium PROPERTIES LABELS "browser;pipeline" TIMEOUT 600
  FIXTURES_REQUIRED pipeline_tiny SKIP_RETURN_CODE 77)
