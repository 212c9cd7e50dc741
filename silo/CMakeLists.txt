# janssen::silo: the paper's drip filling of a plane silo, its measurements and its HDF5 files, on
# the janssen::md engine. Knows nothing of janssen::core or estimation.

# The HDF5 layer (sealed files, atomic writes; h5/h5.hpp), internal: janssen_silo and the command
# line link it. Exported only because the static janssen_silo links it; its header is not installed.
add_library(janssen_silo_h5 STATIC h5/h5.cpp)
set_target_properties(janssen_silo_h5 PROPERTIES EXPORT_NAME silo_h5 OUTPUT_NAME janssen_silo_h5)
target_include_directories(janssen_silo_h5 PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/h5>)
target_link_libraries(janssen_silo_h5 PUBLIC janssen_hdf5)
janssen_warnings(janssen_silo_h5)
install(TARGETS janssen_silo_h5 EXPORT JanssenTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})

add_library(janssen_silo
  src/silo_fill.cpp
  src/measure.cpp
  src/state_io.cpp
  src/stress_field.cpp
  src/stress_field_io.cpp
  src/heap_measure.cpp
)
add_library(janssen::silo ALIAS janssen_silo)
set_target_properties(janssen_silo PROPERTIES EXPORT_NAME silo OUTPUT_NAME janssen_silo)
target_include_directories(janssen_silo PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(janssen_silo
  PUBLIC janssen::md Eigen3::Eigen
  PRIVATE janssen_silo_h5 janssen_random123)
janssen_warnings(janssen_silo)
install(TARGETS janssen_silo EXPORT JanssenTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/janssen DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
