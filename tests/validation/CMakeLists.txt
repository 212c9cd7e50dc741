# Tests of this area are added here.

# `janssen estimate` (the command's CSV readers, JSON writer and error messages).
janssen_add_catch_test(test_cmd_estimate
  SOURCES test_cmd_estimate.cpp
  LIBS janssen_cli nlohmann_json::nlohmann_json LABELS estimation)
