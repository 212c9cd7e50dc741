# Benchmark programs: each prints its figures; none is a test. Results go to docs/benchmarks.md.
set(JANSSEN_BENCH_DIR ${CMAKE_BINARY_DIR}/bench)

# Closed forms: ns per evaluation of janssen/moments.hpp (docs/benchmarks.md, "Closed forms").
add_executable(closed_forms_benchmark closed_forms_benchmark.cpp)
target_link_libraries(closed_forms_benchmark PRIVATE janssen::core benchmark::benchmark)
set_target_properties(closed_forms_benchmark PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${JANSSEN_BENCH_DIR})
janssen_warnings(closed_forms_benchmark)
