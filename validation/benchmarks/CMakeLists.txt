# Benchmark programs: each prints its figures; none is a test. Results go to docs/benchmarks.md.
set(JANSSEN_BENCH_DIR ${CMAKE_BINARY_DIR}/bench)
