# Reliability (docs/reliability.md): numerical stress, the DEM near its stability limit, crash and
# resume of `janssen fill`, file errors of fill/measure/estimate/moments.
janssen_add_catch_test(test_numerical_stress SOURCES test_numerical_stress.cpp LIBS janssen::core LABELS reliability)
janssen_add_catch_test(test_dem_stability SOURCES test_dem_stability.cpp LIBS janssen::silo LABELS reliability md)

# LD_PRELOAD shim widening the moment between a checkpoint temporary and its rename.
add_library(janssen_slow_rename SHARED slow_rename.c)
target_link_libraries(janssen_slow_rename PRIVATE ${CMAKE_DL_LIBS})
set_target_properties(janssen_slow_rename PROPERTIES COMPILE_OPTIONS "" LINK_OPTIONS "")  # never instrumented
# SIGKILL at random moments, --resume, final state bit-identical to an uninterrupted run (2 threads).
add_test(NAME crash_and_resume_gives_the_uninterrupted_filling
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/crash_resume.py $<TARGET_FILE:janssen_cli_main>
    ${CMAKE_CURRENT_BINARY_DIR}/crash_resume --scene tiny --threads 2 --kills 5 --preload $<TARGET_FILE:janssen_slow_rename>)
set_tests_properties(crash_and_resume_gives_the_uninterrupted_filling PROPERTIES LABELS "reliability" TIMEOUT 900)
# Unwritable folder, full disk, existing output, truncated/foreign/non-HDF5 input, for every command.
add_test(NAME file_errors_name_the_file_and_leave_no_output
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/file_errors.py $<TARGET_FILE:janssen_cli_main>
    ${CMAKE_CURRENT_BINARY_DIR}/file_errors ${PROJECT_SOURCE_DIR}/cli/scenes/tiny.toml)
set_tests_properties(file_errors_name_the_file_and_leave_no_output PROPERTIES LABELS "reliability" TIMEOUT 900)

# The fuzz targets' seed corpora and crash regressions (fuzz/), replayed without libFuzzer in every
# build: each input must give a result or a clean error naming the file (the target aborts otherwise).
set(_fuzz ${PROJECT_SOURCE_DIR}/fuzz)
set(_replay_scene corpus/scene/tiny.toml corpus/scene/tiny-disks.toml corpus/scene/minimal.toml corpus/scene/engine.toml)
set(_replay_estimate_csv corpus/estimate_csv/wall.csv corpus/estimate_csv/section.csv corpus/estimate_csv/wall_reordered.csv
    regressions/estimate_csv/negative-section-stress)
set(_replay_moments_csv corpus/moments_csv/points.csv corpus/moments_csv/extreme.csv)
set(_replay_state_h5 corpus/state_h5/filling_intact corpus/state_h5/profiles_intact corpus/state_h5/filling_truncated_half
    corpus/state_h5/filling_truncated_superblock corpus/state_h5/filling_superblock_byte corpus/state_h5/profiles_truncated
    corpus/state_h5/filling_scattered_edits corpus/state_h5/values_nan_position corpus/state_h5/values_huge_contact_index
    corpus/state_h5/values_negative_mass
    regressions/state_h5/leak-h5fopen-corrupt-root regressions/state_h5/segv-h5hg-read-corrupt-string-attribute
    regressions/state_h5/ubsan-nan-position-to-int regressions/state_h5/timeout-particle-far-above-pile
    regressions/state_h5/ubsan-huge-silo-width-column-count)
foreach(_t scene estimate_csv moments_csv state_h5)
  add_executable(replay_${_t} ${_fuzz}/fuzz_${_t}.cpp ${_fuzz}/replay_main.cpp)
  target_link_libraries(replay_${_t} PRIVATE janssen_cli janssen::silo)
  set_target_properties(replay_${_t} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  list(TRANSFORM _replay_${_t} PREPEND ${_fuzz}/ OUTPUT_VARIABLE _inputs)
  add_test(NAME fuzz_inputs_of_${_t}_are_handled_cleanly COMMAND replay_${_t} ${_inputs})
  set_tests_properties(fuzz_inputs_of_${_t}_are_handled_cleanly PROPERTIES LABELS reliability TIMEOUT 300)
endforeach()
