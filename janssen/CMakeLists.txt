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
  src/mc/simd_kernels.cpp
  src/mc/simd_kernels_avx2.cpp
  src/mc/simd_kernels_avx512.cpp
)
# The SIMD kernels are compiled for their instruction sets and chosen at run time
# (simd_kernels.hpp), so the library runs on any x86-64; no FMA contraction, so that AVX2 and
# AVX-512 give the same bits.
# -Wno-uninitialized: GCC 12's gather and AVX-512 intrinsics use _mm*_undefined_* (GCC bug 105593).
set_source_files_properties(src/mc/simd_kernels_avx2.cpp PROPERTIES
  COMPILE_OPTIONS "-mavx2;-mfma;-ffp-contract=off;-Wno-uninitialized")
set_source_files_properties(src/mc/simd_kernels_avx512.cpp PROPERTIES
  COMPILE_OPTIONS "-mavx512f;-mavx2;-mfma;-ffp-contract=off;-Wno-uninitialized")
add_library(janssen::core ALIAS janssen_core)
set_target_properties(janssen_core PROPERTIES EXPORT_NAME core OUTPUT_NAME janssen_core)
target_include_directories(janssen_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(janssen_core
  PUBLIC Eigen3::Eigen
  PRIVATE Boost::headers SUNDIALS::cvode janssen_random123 janssen_sleef OpenMP::OpenMP_CXX)
janssen_warnings(janssen_core)
install(TARGETS janssen_core EXPORT JanssenTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/janssen DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
