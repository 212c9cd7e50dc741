# Random streams, gamma variates, path solvers, estimators (janssen::mc).
janssen_add_catch_test(test_montecarlo_random
  SOURCES test_random.cpp
  LIBS janssen::core Boost::headers LABELS montecarlo)
janssen_add_catch_test(test_montecarlo_solvers
  SOURCES test_solvers.cpp
  LIBS janssen::core Boost::headers LABELS montecarlo)
janssen_add_catch_test(test_montecarlo_simd
  SOURCES test_simd_kernels.cpp
  LIBS janssen::core LABELS montecarlo)
janssen_add_catch_test(test_montecarlo_stress
  SOURCES test_stress.cpp
  LIBS janssen::core LABELS montecarlo)
janssen_add_catch_test(test_montecarlo_simulate_cli
  SOURCES test_simulate_cli.cpp
  LIBS janssen_cli nlohmann_json::nlohmann_json LABELS montecarlo)
# `janssen simulate` under `mpiexec -np 2`: estimates bit-identical to a local 2-thread run for
# every estimator (check_simulate_mpi.py).
if(JANSSEN_HAVE_MPI AND MPIEXEC_EXECUTABLE)
  add_test(NAME simulate_mpi_two_ranks_match_the_local_run
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_simulate_mpi.py $<TARGET_FILE:janssen_cli_main>
      ${MPIEXEC_EXECUTABLE} ${CMAKE_CURRENT_BINARY_DIR}/simulate_mpi)
  set_tests_properties(simulate_mpi_two_ranks_match_the_local_run PROPERTIES LABELS "montecarlo;mpi" TIMEOUT 300)
endif()
