# Catch2 2.13 tests. Default `ctest` runs everything registered here except tests labelled `long`,
# which exist only when configured with -DJANSSEN_LONG_TESTS=ON (run them with `ctest -L long`).
find_package(Catch2 2.13 REQUIRED)
include(Catch)

# janssen_add_catch_test(<name> SOURCES <files...> LIBS <targets...> [LABELS <labels...>])
function(janssen_add_catch_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE Catch2::Catch2WithMain ${T_LIBS})
  target_compile_definitions(${name} PRIVATE JANSSEN_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
                                             JANSSEN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             JANSSEN_BINARY_DIR="${PROJECT_BINARY_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  catch_discover_tests(${name} PROPERTIES LABELS "${T_LABELS}" DISCOVERY_TIMEOUT 60)
endfunction()

# One folder per area, each with its own CMakeLists.txt.
add_subdirectory(janssen)      # closed forms, parameters
add_subdirectory(montecarlo)   # random streams, gamma variates, path solvers
add_subdirectory(estimation)
add_subdirectory(md)
add_subdirectory(silo)         # drip filling, measurements, HDF5 files
add_subdirectory(cli)          # the command line (janssen subcommands, pipeline, ensemble)
add_subdirectory(reliability)  # crash and resume, file errors, numerical stress (docs/reliability.md)

# A downstream project: installs this build into a scratch prefix, then configures, builds and
# runs tests/consumer (whose main.cpp is the README's usage example) with find_package(Janssen), and
# imports the installed Python package from the prefix's site-packages.
add_test(NAME consumer_project_builds_against_installed_tree
  COMMAND ${CMAKE_COMMAND}
    -DBINARY_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_work -DGENERATOR=${CMAKE_GENERATOR}
    -DPYTHON_MODULE=${JANSSEN_HAVE_PYTHON_MODULE} -DPYTHON_EXECUTABLE=${JANSSEN_PYTHON_EXECUTABLE}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)
set_tests_properties(consumer_project_builds_against_installed_tree PROPERTIES LABELS "install" TIMEOUT 600)
