# janssen::md: 2D DEM engine for disks and ellipses. Knows nothing of janssen::core, estimation, the
# silo protocol or files (it links no HDF5; janssen::silo builds on it).
add_library(janssen_md
  src/material.cpp
  src/options.cpp
  src/contact_laws.cpp
  src/walls.cpp
  src/system.cpp
  src/neighbours.cpp
  src/forces.cpp
  src/disk_kernel_wide.cpp
  src/ellipse_kernel_wide.cpp
  src/activity.cpp
  src/integrate.cpp
  src/crystallinity.cpp
  src/contact_import.cpp
)
add_library(janssen::md ALIAS janssen_md)
set_target_properties(janssen_md PROPERTIES EXPORT_NAME md OUTPUT_NAME janssen_md)
target_include_directories(janssen_md PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(janssen_md
  PUBLIC Eigen3::Eigen
  PRIVATE OpenMP::OpenMP_CXX Boost::headers)
janssen_warnings(janssen_md)
install(TARGETS janssen_md EXPORT JanssenTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/janssen DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
