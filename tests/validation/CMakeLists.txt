# Tests of this area are added here.
# `janssen moments`: spawns the built executable.
janssen_add_catch_test(test_cmd_moments
  SOURCES test_cmd_moments.cpp
  LIBS janssen::core LABELS validation)
add_dependencies(test_cmd_moments janssen_cli_main)

# fill/measure
janssen_add_catch_test(test_scene SOURCES test_scene.cpp LIBS janssen_cli LABELS validation)
