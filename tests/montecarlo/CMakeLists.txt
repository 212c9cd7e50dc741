# Random streams, gamma variates, path solvers, estimators (janssen::mc).
janssen_add_catch_test(test_montecarlo_random
  SOURCES test_random.cpp
  LIBS janssen::core Boost::headers LABELS montecarlo)
janssen_add_catch_test(test_montecarlo_solvers
  SOURCES test_solvers.cpp
  LIBS janssen::core Boost::headers LABELS montecarlo)
janssen_add_catch_test(test_montecarlo_stress
  SOURCES test_stress.cpp
  LIBS janssen::core LABELS montecarlo)
janssen_add_catch_test(test_montecarlo_simulate_cli
  SOURCES test_simulate_cli.cpp
  LIBS janssen_cli nlohmann_json::nlohmann_json LABELS montecarlo)
