# Every dependency comes from a Debian 12 package (see run.sh for the list).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)                       # Boost::headers (Boost.Math is header-only)
find_package(GSL REQUIRED)                              # GSL::gsl
find_package(SUNDIALS 6.4 REQUIRED CONFIG COMPONENTS cvode)  # SUNDIALS::cvode (serial vector + dense solver inside)
find_package(HDF5 REQUIRED COMPONENTS C)                # hdf5::hdf5 (wrapped below)
find_package(OpenMP REQUIRED COMPONENTS CXX)            # OpenMP::OpenMP_CXX
find_package(fmt REQUIRED)                              # fmt::fmt
find_package(CLI11 REQUIRED CONFIG)                     # CLI11::CLI11
find_package(tomlplusplus REQUIRED CONFIG)              # tomlplusplus::tomlplusplus
find_package(nlohmann_json 3 REQUIRED)                  # nlohmann_json::nlohmann_json (reading JSON results)
# Random123 is header-only and ships no CMake config.
find_path(RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)
add_library(janssen_random123 INTERFACE)
if(NOT RANDOM123_INCLUDE_DIR STREQUAL "/usr/include")
  target_include_directories(janssen_random123 SYSTEM INTERFACE ${RANDOM123_INCLUDE_DIR})
endif()
install(TARGETS janssen_random123 EXPORT JanssenTargets)
# SLEEF (libsleef-dev): vectorised log/exp of the jump series; no CMake config, wrapped like HDF5.
find_path(SLEEF_INCLUDE_DIR sleef.h REQUIRED)
find_library(SLEEF_LIBRARY sleef REQUIRED)
add_library(janssen_sleef INTERFACE)
target_include_directories(janssen_sleef SYSTEM INTERFACE $<BUILD_INTERFACE:${SLEEF_INCLUDE_DIR}>)
target_link_libraries(janssen_sleef INTERFACE ${SLEEF_LIBRARY})
install(TARGETS janssen_sleef EXPORT JanssenTargets)
# HDF5 is wrapped in an exported interface target holding the found library paths, so that a
# downstream project needs neither FindHDF5 nor the C language enabled to link janssen::md.
add_library(janssen_hdf5 INTERFACE)
target_include_directories(janssen_hdf5 SYSTEM INTERFACE $<BUILD_INTERFACE:${HDF5_C_INCLUDE_DIRS}>)
target_link_libraries(janssen_hdf5 INTERFACE ${HDF5_C_LIBRARIES})
target_compile_definitions(janssen_hdf5 INTERFACE ${HDF5_C_DEFINITIONS})
install(TARGETS janssen_hdf5 EXPORT JanssenTargets)
# MPI (optional, OpenMPI from Debian: libopenmpi-dev openmpi-bin): only the `janssen` command line
# uses it (`mpirun -np P janssen ensemble`, cli/src/ensemble_mpi.cpp). AUTO: used when found.
set(JANSSEN_WITH_MPI AUTO CACHE STRING "MPI for janssen ensemble: AUTO (when found), ON (required), OFF")
set_property(CACHE JANSSEN_WITH_MPI PROPERTY STRINGS AUTO ON OFF)
set(JANSSEN_HAVE_MPI OFF)
if(JANSSEN_WITH_MPI STREQUAL "ON")
  find_package(MPI REQUIRED COMPONENTS C)               # MPI::MPI_C, MPIEXEC_EXECUTABLE
elseif(JANSSEN_WITH_MPI STREQUAL "AUTO")
  find_package(MPI QUIET COMPONENTS C)
elseif(NOT JANSSEN_WITH_MPI STREQUAL "OFF")
  message(FATAL_ERROR "JANSSEN_WITH_MPI=${JANSSEN_WITH_MPI}: expected AUTO, ON or OFF")
endif()
if(MPI_C_FOUND)
  set(JANSSEN_HAVE_MPI ON)
  message(STATUS "MPI found (MPI ${MPI_C_VERSION}, ${MPIEXEC_EXECUTABLE}): `mpirun -np P janssen ensemble` spreads realizations, `mpirun -np P janssen simulate` path chunks over ranks")
elseif(JANSSEN_WITH_MPI STREQUAL "OFF")
  message(STATUS "MPI disabled (JANSSEN_WITH_MPI=OFF): janssen ensemble runs on one machine only")
else()
  message(STATUS "MPI NOT found: janssen ensemble runs on one machine only and the mpirun test is not registered "
                 "(install libopenmpi-dev openmpi-bin and reconfigure; -DJANSSEN_WITH_MPI=OFF silences this)")
endif()
