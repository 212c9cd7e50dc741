# janssen::estimation: the paper's section-4 procedure (plain arrays in, estimates out).
add_library(janssen_estimation
  src/units.cpp
  src/data.cpp
  src/moving_average.cpp
  src/gamma_mle.cpp
  src/window_scan.cpp
  src/janssen_fit.cpp
  src/friction.cpp
  src/goodness_of_fit.cpp
  src/synthetic.cpp
  src/predictions.cpp
  src/fit_verdict.cpp
  src/bootstrap_intervals.cpp
  src/procedure.cpp
  src/ensemble.cpp
  src/comparison.cpp
)
add_library(janssen::estimation ALIAS janssen_estimation)
set_target_properties(janssen_estimation PROPERTIES EXPORT_NAME estimation OUTPUT_NAME janssen_estimation)
target_include_directories(janssen_estimation PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(janssen_estimation
  PUBLIC janssen::core
  PRIVATE Boost::headers GSL::gsl Eigen3::Eigen)
janssen_warnings(janssen_estimation)
install(TARGETS janssen_estimation EXPORT JanssenTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/janssen DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
