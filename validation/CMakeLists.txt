# The programs users run: the `janssen` command line, validate_moments, benchmarks, plot scripts.
configure_file(src/janssen_version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/janssen_version.hpp @ONLY)

# Command implementations, shared by the `janssen` executable and the tests of tests/validation.
add_library(janssen_cli STATIC
  src/cli_common.cpp
)
# `janssen moments`
target_sources(janssen_cli PRIVATE
)
# `janssen simulate`
target_sources(janssen_cli PRIVATE
)
# `janssen estimate`
target_sources(janssen_cli PRIVATE
  src/cmd_estimate.cpp
  src/estimate_csv.cpp
  src/estimate_json.cpp
)
# `janssen fill`, `janssen measure`
target_sources(janssen_cli PRIVATE
)
# `janssen pipeline`
target_sources(janssen_cli PRIVATE
)
target_include_directories(janssen_cli PUBLIC src ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(janssen_cli PUBLIC janssen::core janssen::estimation janssen::md CLI11::CLI11 fmt::fmt tomlplusplus::tomlplusplus)
janssen_warnings(janssen_cli)

add_executable(janssen_cli_main src/main.cpp)
set_target_properties(janssen_cli_main PROPERTIES OUTPUT_NAME janssen RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_link_libraries(janssen_cli_main PRIVATE janssen_cli)
janssen_warnings(janssen_cli_main)
install(TARGETS janssen_cli_main RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(JANSSEN_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(benchmarks)
endif()

# validate_estimation: bias and coverage of the section-4 procedure on synthetic silos.
add_executable(validate_estimation src/validate_estimation.cpp)
set_target_properties(validate_estimation PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_link_libraries(validate_estimation PRIVATE janssen::estimation CLI11::CLI11)
janssen_warnings(validate_estimation)
if(JANSSEN_BUILD_TESTS)
  enable_testing()  # this directory is added before the root's enable_testing()
  add_test(NAME validate_estimation_quick COMMAND validate_estimation --quick)
  set_tests_properties(validate_estimation_quick PROPERTIES LABELS validation TIMEOUT 300)
  if(JANSSEN_LONG_TESTS)
    add_test(NAME validate_estimation_full COMMAND validate_estimation --replicates 1000)
    set_tests_properties(validate_estimation_full PROPERTIES LABELS long TIMEOUT 3600)
  endif()
endif()
