# Benchmark programs: each prints its figures; none is a test. Results go to docs/benchmarks.md.
set(JANSSEN_BENCH_DIR ${CMAKE_BINARY_DIR}/bench)

# DEM engine throughput (janssen::md), compared with LAMMPS in docs/benchmarks.md.
add_executable(md_benchmark md_benchmark.cpp)
target_link_libraries(md_benchmark PRIVATE janssen::md CLI11::CLI11 janssen_random123)
set_target_properties(md_benchmark PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${JANSSEN_BENCH_DIR})
