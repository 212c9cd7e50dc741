janssen_add_catch_test(test_janssen_parameters
  SOURCES test_noise_parameters.cpp
  LIBS janssen::core LABELS janssen)
janssen_add_catch_test(test_janssen_moments
  SOURCES test_moments_accuracy.cpp
  LIBS janssen::core LABELS janssen)
