# The Python package `janssen` (pybind11): build/python/janssen/ holds __init__.py and the compiled
# _janssen module, so PYTHONPATH=build/python imports it; `cmake --install` puts the package in the
# prefix's Python site-packages (JANSSEN_PYTHON_INSTALL_DIR, relative to the prefix). docs/python.md.
# Debian's python3 (with python3-numpy, python3-pytest, python3-h5py), as the report scripts use,
# unless -DPython3_EXECUTABLE says otherwise (a python3 earlier on PATH, e.g. pyenv, is not it).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
# A sanitized build (JANSSEN_SANITIZE, JANSSEN_FUZZ) makes a module that an uninstrumented python
# cannot load (the ASan runtime must come first), so those builds leave the module out.
if(JANSSEN_SANITIZE OR JANSSEN_FUZZ)
  message(STATUS "janssen Python module: not built in a sanitizer or fuzz build")
  return()
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT pybind11_FOUND OR NOT Python3_FOUND)
  message(STATUS "janssen Python module: not built (needs pybind11-dev and python3-dev)")
  return()
endif()
message(STATUS "janssen Python module: pybind11 ${pybind11_VERSION}, Python ${Python3_VERSION}")

set(JANSSEN_PYTHON_DIR ${CMAKE_BINARY_DIR}/python/janssen)
pybind11_add_module(janssen_python MODULE NO_EXTRAS src/module.cpp)  # NO_EXTRAS: no LTO (link time)
set_target_properties(janssen_python PROPERTIES OUTPUT_NAME _janssen LIBRARY_OUTPUT_DIRECTORY ${JANSSEN_PYTHON_DIR})
target_link_libraries(janssen_python PRIVATE janssen_cli_support)
add_custom_command(TARGET janssen_python POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/janssen/__init__.py ${JANSSEN_PYTHON_DIR}/__init__.py)

# Where the package goes under the prefix: Debian's dist-packages for /usr and /usr/local (on its
# sys.path), else lib/pythonX.Y/site-packages (a venv-style prefix; add it to PYTHONPATH).
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(_py_default lib/python3/dist-packages)
elseif(CMAKE_INSTALL_PREFIX STREQUAL "/usr/local")
  set(_py_default lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages)
else()
  set(_py_default lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages)
endif()
set(JANSSEN_PYTHON_INSTALL_DIR ${_py_default} CACHE STRING "Python package folder, relative to the install prefix")
install(TARGETS janssen_python LIBRARY DESTINATION ${JANSSEN_PYTHON_INSTALL_DIR}/janssen)
install(FILES janssen/__init__.py DESTINATION ${JANSSEN_PYTHON_INSTALL_DIR}/janssen)
set(JANSSEN_HAVE_PYTHON_MODULE ON PARENT_SCOPE)  # tests/consumer checks the installed package
set(JANSSEN_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} PARENT_SCOPE)

# pytest (Debian python3-pytest), in the default ctest run.
if(JANSSEN_BUILD_TESTS)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest, numpy" RESULT_VARIABLE _no_pytest OUTPUT_QUIET ERROR_QUIET)
  if(_no_pytest)
    message(STATUS "janssen Python tests: not registered (needs python3-pytest and python3-numpy)")
  else()
    add_test(NAME python_module_tests
      COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
    set_tests_properties(python_module_tests PROPERTIES LABELS "python" TIMEOUT 600
      ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;JANSSEN_TEST_DATA_DIR=${PROJECT_SOURCE_DIR}/tests/data;JANSSEN_EXE=$<TARGET_FILE:janssen_cli_main>;JANSSEN_PIPELINE_TINY=${CMAKE_BINARY_DIR}/tests/cli/pipeline_tiny"
      FIXTURES_REQUIRED pipeline_tiny)
    # The example script on the tiny pipeline's folder (h5py, matplotlib).
    add_test(NAME python_example_fig5_from_pipeline
      COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/fig5_from_pipeline.py
        ${CMAKE_BINARY_DIR}/tests/cli/pipeline_tiny ${CMAKE_CURRENT_BINARY_DIR}/fig5_python.png)
    set_tests_properties(python_example_fig5_from_pipeline PROPERTIES LABELS "python" TIMEOUT 300
      ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python" FIXTURES_REQUIRED pipeline_tiny)
  endif()
endif()
