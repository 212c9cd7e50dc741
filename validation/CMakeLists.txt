# Validation programs: the Monte Carlo check of the closed forms (validate_moments) and the bias and
# coverage of the estimation on synthetic silos (validate_estimation); long runs are labelled `long`.
# validate_moments
add_executable(validate_moments src/validate_moments.cpp)
set_target_properties(validate_moments PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_link_libraries(validate_moments PRIVATE janssen::core janssen_cli_support Boost::headers CLI11::CLI11 fmt::fmt)  # progress, option checks
janssen_warnings(validate_moments)
if(JANSSEN_BUILD_TESTS)
  add_test(NAME validate_moments_quick COMMAND validate_moments --quick --threads 2)
  set_tests_properties(validate_moments_quick PROPERTIES LABELS "validation" TIMEOUT 300)
  if(JANSSEN_LONG_TESTS)
    add_test(NAME validate_moments_full COMMAND validate_moments --threads 2)
    set_tests_properties(validate_moments_full PROPERTIES LABELS "long" TIMEOUT 7200)
  endif()
endif()

# validate_estimation: bias and coverage of the section-4 procedure on synthetic silos.
add_executable(validate_estimation src/validate_estimation.cpp)
set_target_properties(validate_estimation PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_link_libraries(validate_estimation PRIVATE janssen::estimation janssen_cli_support CLI11::CLI11)  # option checks
janssen_warnings(validate_estimation)
if(JANSSEN_BUILD_TESTS)
  add_test(NAME validate_estimation_quick COMMAND validate_estimation --quick)
  set_tests_properties(validate_estimation_quick PROPERTIES LABELS validation TIMEOUT 300)
  if(JANSSEN_LONG_TESTS)
    add_test(NAME validate_estimation_full COMMAND validate_estimation --replicates 1000 --interval-samples 39)
    set_tests_properties(validate_estimation_full PROPERTIES LABELS long TIMEOUT 3600)
  endif()
endif()
