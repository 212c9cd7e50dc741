# Tests of this area are added here.
janssen_add_catch_test(test_md
  SOURCES test_md_laws.cpp test_md_geometry.cpp test_md_dynamics.cpp test_md_contact_laws.cpp
  LIBS janssen::md janssen_random123 OpenMP::OpenMP_CXX
  LABELS md)
janssen_add_catch_test(test_md_sleep SOURCES test_md_sleep.cpp LIBS janssen::md janssen_random123 LABELS md)
janssen_add_catch_test(test_md_wide SOURCES test_md_wide.cpp LIBS janssen::md janssen_random123 LABELS md)
janssen_add_catch_test(test_md_wall_shear SOURCES test_md_wall_shear.cpp LIBS janssen::md LABELS md)
janssen_add_catch_test(test_crystallinity SOURCES test_crystallinity.cpp LIBS janssen::md LABELS md)
