# Tests of this area are added here.

# silo
janssen_add_catch_test(test_silo_measure SOURCES test_silo_measure.cpp LIBS janssen::md LABELS md)
janssen_add_catch_test(test_silo_state_io SOURCES test_silo_state_io.cpp LIBS janssen::md LABELS md)
