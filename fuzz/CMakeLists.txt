# libFuzzer targets (clang, -DJANSSEN_FUZZ=ON; docs/reliability.md). Each target is a ctest with
# label `fuzz` that runs for JANSSEN_FUZZ_SECONDS from the committed seed corpus (fuzz/corpus/<name>/,
# new inputs go to the build tree) and fails on any crash, leak, timeout or sanitizer report; the
# inputs that once crashed are replayed by fuzz_<name>_regressions (fuzz/regressions/<name>/).
set(JANSSEN_FUZZ_SECONDS 20 CACHE STRING "Wall seconds per fuzz target in the ctest runs (label fuzz)")
# A run of a target on its seed corpus and 20 s of new inputs; an input slower than 10 s is a crash.
set(_fuzz_flags -timeout=10 -rss_limit_mb=2048 -print_final_stats=1)
# HDF5's own leak on a failed H5Fopen is suppressed (fuzz/lsan.supp); any other leak fails the run.
set(_fuzz_env "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp;UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1")

# janssen_add_fuzz_target(<name> SOURCES ... LIBS ... [REGRESSIONS files...])
function(janssen_add_fuzz_target name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS;REGRESSIONS" ${ARGN})
  add_executable(fuzz_${name} ${F_SOURCES})
  target_link_libraries(fuzz_${name} PRIVATE ${F_LIBS})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  set(work ${CMAKE_CURRENT_BINARY_DIR}/work/${name})
  add_test(NAME fuzz_${name}
    COMMAND /bin/sh -c "mkdir -p \"$1\" \"$2\" && shift 2 && exec \"$0\" \"$@\"" $<TARGET_FILE:fuzz_${name}>
      ${work}/corpus ${work}/artifacts -max_total_time=${JANSSEN_FUZZ_SECONDS} ${_fuzz_flags}
      -artifact_prefix=${work}/artifacts/ ${work}/corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set_tests_properties(fuzz_${name} PROPERTIES LABELS fuzz TIMEOUT 300 ENVIRONMENT "${_fuzz_env}")
  if(F_REGRESSIONS)
    list(TRANSFORM F_REGRESSIONS PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name}/)
    add_test(NAME fuzz_${name}_regressions COMMAND fuzz_${name} ${_fuzz_flags} ${F_REGRESSIONS})
    set_tests_properties(fuzz_${name}_regressions PROPERTIES LABELS fuzz TIMEOUT 120 ENVIRONMENT "${_fuzz_env}")
  endif()
endfunction()

janssen_add_fuzz_target(scene SOURCES fuzz_scene.cpp LIBS janssen_cli)
janssen_add_fuzz_target(estimate_csv SOURCES fuzz_estimate_csv.cpp LIBS janssen_cli)
janssen_add_fuzz_target(moments_csv SOURCES fuzz_moments_csv.cpp LIBS janssen_cli)
janssen_add_fuzz_target(state_h5 SOURCES fuzz_state_h5.cpp LIBS janssen_cli janssen::silo
  REGRESSIONS leak-h5fopen-corrupt-root segv-h5hg-read-corrupt-string-attribute ubsan-nan-position-to-int
              timeout-particle-far-above-pile ubsan-huge-silo-width-column-count)
