# janssen::estimation: one test file per step of the section-4 procedure.
janssen_add_catch_test(test_estimation
  SOURCES
    test_moving_average.cpp
    test_gamma_mle.cpp
    test_window_scan.cpp
    test_janssen_fit.cpp
    test_friction.cpp
    test_goodness_of_fit.cpp
    test_predictions.cpp
    test_procedure.cpp
    test_ensemble.cpp
    test_fit_verdict.cpp
    test_comparison.cpp
    test_bootstrap_intervals.cpp
  LIBS janssen::estimation LABELS estimation)
if(JANSSEN_LONG_TESTS)
  # Coverage of the default bootstrap-t intervals over 200 synthetic silos (a few minutes).
  janssen_add_catch_test(test_estimation_coverage
    SOURCES test_interval_coverage.cpp
    LIBS janssen::estimation LABELS "estimation;long")
endif()
