janssen_add_catch_test(test_janssen_parameters
  SOURCES test_noise_parameters.cpp
  LIBS janssen::core LABELS janssen)
janssen_add_catch_test(test_janssen_moments
  SOURCES test_moments_accuracy.cpp test_moments_properties.cpp test_moments_bad_input.cpp
  LIBS janssen::core LABELS janssen)
