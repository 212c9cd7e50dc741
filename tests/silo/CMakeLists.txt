# janssen::silo: the drip filling, the measurements and the HDF5 files. md_test_util.hpp is shared
# with tests/md.
foreach(_t test_silo_measure test_silo_state_io test_silo_fill test_silo_sleep)
  janssen_add_catch_test(${_t} SOURCES ${_t}.cpp LIBS janssen::silo janssen_random123 LABELS silo md)
  target_include_directories(${_t} PRIVATE ${PROJECT_SOURCE_DIR}/tests/md)
endforeach()
janssen_add_catch_test(test_stress_field SOURCES test_stress_field.cpp LIBS janssen::silo janssen_random123 LABELS silo)
target_include_directories(test_stress_field PRIVATE ${PROJECT_SOURCE_DIR}/tests/md)
