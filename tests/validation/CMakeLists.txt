# Tests of this area are added here.
# `janssen moments`: spawns the built executable.
janssen_add_catch_test(test_cmd_moments
  SOURCES test_cmd_moments.cpp
  LIBS janssen::core LABELS validation)
add_dependencies(test_cmd_moments janssen_cli_main)

# fill/measure
janssen_add_catch_test(test_scene SOURCES test_scene.cpp LIBS janssen_cli LABELS validation)

# `janssen estimate` (the command's CSV readers, JSON writer and error messages).
janssen_add_catch_test(test_cmd_estimate
  SOURCES test_cmd_estimate.cpp
  LIBS janssen_cli nlohmann_json::nlohmann_json LABELS estimation)
janssen_add_catch_test(test_fill_measure SOURCES test_fill_measure.cpp LIBS janssen_cli LABELS validation)
