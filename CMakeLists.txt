cmake_minimum_required(VERSION 3.25)
project(Janssen VERSION 0.1.0 DESCRIPTION "Stochastic Janssen silo-pressure model and 2D DEM silo filler" LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(JANSSEN_BUILD_TESTS "Build the Catch2 tests" ON)
option(JANSSEN_BUILD_BENCHMARKS "Build the benchmark programs" ON)
option(JANSSEN_LONG_TESTS "Register the long validation runs with CTest (label 'long')" OFF)

include(GNUInstallDirs)
include(cmake/Dependencies.cmake)
include(cmake/Warnings.cmake)
include(cmake/Sanitizers.cmake)  # JANSSEN_SANITIZE, JANSSEN_FUZZ (docs/reliability.md)

if(JANSSEN_BUILD_TESTS)
  enable_testing()  # before the modules: cli/ and validation/ register programs as tests
endif()

add_subdirectory(janssen)
add_subdirectory(estimation)
add_subdirectory(md)
add_subdirectory(silo)
add_subdirectory(cli)
add_subdirectory(validation)
add_subdirectory(python)  # the Python package, when pybind11 is found (docs/python.md)
if(JANSSEN_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

if(JANSSEN_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(JANSSEN_FUZZ)
  add_subdirectory(fuzz)
endif()

# Package export: find_package(Janssen CONFIG REQUIRED) -> janssen::core, janssen::estimation, janssen::md,
# janssen::silo
include(CMakePackageConfigHelpers)
set(JANSSEN_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/Janssen)
install(EXPORT JanssenTargets NAMESPACE janssen:: DESTINATION ${JANSSEN_CMAKE_DIR})
configure_package_config_file(cmake/JanssenConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/JanssenConfig.cmake INSTALL_DESTINATION ${JANSSEN_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/JanssenConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/JanssenConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/JanssenConfigVersion.cmake
  DESTINATION ${JANSSEN_CMAKE_DIR})
