# Install the build tree into WORK_DIR/prefix, extract the README's C++ example into the consumer
# project, configure it with find_package(Janssen CONFIG REQUIRED), build it and run it.
file(REMOVE_RECURSE ${WORK_DIR})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BINARY_DIR} --prefix ${WORK_DIR}/prefix
                RESULT_VARIABLE rc OUTPUT_QUIET)
if(rc)
  message(FATAL_ERROR "cmake --install failed: ${rc}")
endif()

file(READ ${SOURCE_DIR}/README.md readme)
string(REGEX MATCH "```cpp\n([^`]*)```" match "${readme}")
if(NOT CMAKE_MATCH_1)
  message(FATAL_ERROR "README.md has no ```cpp example block")
endif()
file(MAKE_DIRECTORY ${WORK_DIR}/src)
file(COPY ${SOURCE_DIR}/tests/consumer/CMakeLists.txt ${SOURCE_DIR}/tests/consumer/silo_consumer.cpp
     DESTINATION ${WORK_DIR}/src)
file(WRITE ${WORK_DIR}/src/main.cpp "${CMAKE_MATCH_1}")

execute_process(COMMAND ${CMAKE_COMMAND} -S ${WORK_DIR}/src -B ${WORK_DIR}/build -G ${GENERATOR}
                        -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_BUILD_TYPE=Release
                RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "configuring the consumer project failed: ${rc}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK_DIR}/build RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "building the consumer project failed: ${rc}")
endif()
execute_process(COMMAND ${WORK_DIR}/build/consumer RESULT_VARIABLE rc OUTPUT_VARIABLE out)
message(STATUS "consumer printed:\n${out}")
if(rc)
  message(FATAL_ERROR "the consumer program failed: ${rc}")
endif()
execute_process(COMMAND ${WORK_DIR}/build/silo_consumer ${WORK_DIR}/filling.h5 RESULT_VARIABLE rc OUTPUT_VARIABLE out)
message(STATUS "silo_consumer printed:\n${out}")
if(rc)
  message(FATAL_ERROR "the silo consumer program failed: ${rc}")
endif()

# The Python package, when built: installed under the prefix's site-packages, importable from there.
if(PYTHON_MODULE)
  file(GLOB_RECURSE init_py ${WORK_DIR}/prefix/*.py)
  list(FILTER init_py INCLUDE REGEX "/janssen/__init__\\.py$")
  if(NOT init_py)
    message(FATAL_ERROR "the Python package janssen was not installed under ${WORK_DIR}/prefix")
  endif()
  list(GET init_py 0 init_py)
  get_filename_component(pkg_dir ${init_py} DIRECTORY)
  get_filename_component(site_dir ${pkg_dir} DIRECTORY)
  execute_process(COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${site_dir} ${PYTHON_EXECUTABLE} -c
                          "import janssen; p = janssen.NoiseParameters(kappa=0.5, intensity=0); assert janssen.__file__.startswith('${site_dir}'); print('python', janssen.mean(p, [1.0, 2.0]), p.alpha)"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message(STATUS "installed Python package (${site_dir}): ${out}")
  if(rc)
    message(FATAL_ERROR "importing the installed Python package failed: ${err}")
  endif()
endif()
