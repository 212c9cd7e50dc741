# janssen::core: the model (parameters, closed forms) and its Monte Carlo solvers.
add_library(janssen_core
  src/check.cpp
  src/noise_parameters.cpp
)
# Closed forms.
target_sources(janssen_core PRIVATE
  src/moments.cpp
)
# Monte Carlo: random streams, gamma variates, path solvers, estimators.
target_sources(janssen_core PRIVATE
  src/mc/random.cpp
  src/mc/solver.cpp
  src/mc/jump_series.cpp
  src/mc/grid.cpp
  src/mc/cvode.cpp
  src/mc/estimators.cpp
  src/mc/path_runner.cpp
  src/mc/rounds.cpp
  src/mc/result_builder.cpp
  src/mc/stored_samples.cpp
  src/mc/streaming.cpp
  src/mc/multilevel.cpp
)
add_library(janssen::core ALIAS janssen_core)
set_target_properties(janssen_core PROPERTIES EXPORT_NAME core OUTPUT_NAME janssen_core)
target_include_directories(janssen_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(janssen_core
  PUBLIC Eigen3::Eigen
  PRIVATE Boost::headers SUNDIALS::cvode janssen_random123 OpenMP::OpenMP_CXX)
janssen_warnings(janssen_core)
install(TARGETS janssen_core EXPORT JanssenTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/janssen DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
