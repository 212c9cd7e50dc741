# Benchmark programs: each prints its figures; none is a test. Results go to docs/benchmarks.md.
set(JANSSEN_BENCH_DIR ${CMAKE_BINARY_DIR}/bench)

# Closed forms: ns per evaluation of janssen/moments.hpp (docs/benchmarks.md, "Closed forms").
add_executable(closed_forms_benchmark closed_forms_benchmark.cpp)
target_link_libraries(closed_forms_benchmark PRIVATE janssen::core benchmark::benchmark)
set_target_properties(closed_forms_benchmark PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${JANSSEN_BENCH_DIR})
janssen_warnings(closed_forms_benchmark)

# Monte Carlo: run time against error (writes CSV; plot with bench/plot_mc_runtime_error.py)
add_executable(mc_runtime_error_benchmark mc_runtime_error_benchmark.cpp)
set_target_properties(mc_runtime_error_benchmark PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${JANSSEN_BENCH_DIR})
target_link_libraries(mc_runtime_error_benchmark PRIVATE janssen::core)
janssen_warnings(mc_runtime_error_benchmark)
# DEM engine throughput (janssen::md), compared with LAMMPS in docs/benchmarks.md.
add_executable(md_benchmark md_benchmark.cpp)
target_link_libraries(md_benchmark PRIVATE janssen::md CLI11::CLI11 janssen_random123)
set_target_properties(md_benchmark PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${JANSSEN_BENCH_DIR})
