#pragma once
// The parallel path runner of the estimators (internal to janssen::core).
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "janssen/mc/estimators.hpp"

namespace janssen::mc::detail {

// body(chunk_begin, chunk_end, thread) for one chunk of paths.
using ChunkBody = std::function<void(std::uint64_t chunk_begin, std::uint64_t chunk_end, int thread)>;

// Runs body for this process's chunks of paths [begin, end) (chunk c when c % ranks == rank) over
// `threads` OpenMP threads. The first exception (lowest chunk over all processes) is rethrown after
// the loop; with several processes every process learns of it through one all-reduce, so none is
// left waiting in a later one.
void for_paths(std::uint64_t begin, std::uint64_t end, const RunOptions& opt, const ChunkBody& body);

// After for_paths wrote rows [begin, end) (row_width doubles per path, rows of other processes'
// chunks left at 0): every process gets every row (one summand is the row, the others +0.0).
void share_rows(const RunOptions& opt, std::vector<double>& data, std::uint64_t begin, std::uint64_t end,
                std::size_t row_width);

}  // namespace janssen::mc::detail
