# Tests of this area are added here.

# fill/measure
janssen_add_catch_test(test_scene SOURCES test_scene.cpp LIBS janssen_cli LABELS validation)
