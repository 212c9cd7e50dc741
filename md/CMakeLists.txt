# janssen::md: 2D DEM engine for disks and ellipses. Knows nothing of janssen::core or estimation.
add_library(janssen_md
  src/material.cpp
  src/options.cpp
  src/walls.cpp
  src/system.cpp
)
add_library(janssen::md ALIAS janssen_md)
# silo: the filling protocol, measurements and HDF5 state files (issue 6)
target_sources(janssen_md PRIVATE src/silo_fill.cpp src/measure.cpp src/state_io.cpp src/h5.cpp)
# other codes' fillings (a State from their contact forces) and crystallisation (psi6) (issue 20)
target_sources(janssen_md PRIVATE src/crystallinity.cpp src/contact_import.cpp)
set_target_properties(janssen_md PROPERTIES EXPORT_NAME md OUTPUT_NAME janssen_md)
target_include_directories(janssen_md PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(janssen_md
  PUBLIC Eigen3::Eigen
  PRIVATE janssen_hdf5 janssen_random123 OpenMP::OpenMP_CXX)
janssen_warnings(janssen_md)
install(TARGETS janssen_md EXPORT JanssenTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/janssen DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
