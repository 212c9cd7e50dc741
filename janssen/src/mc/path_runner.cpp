#include "path_runner.hpp"

#include <algorithm>
#include <exception>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>

#include <omp.h>

namespace janssen::mc::detail {

namespace {

// With several processes: every process throws if one failed. failed[r] = 1 + the lowest failed
// chunk of process r, 0 when none failed.
void agree_on_failure(std::uint64_t begin, const RunOptions& opt, bool failed_here, std::int64_t error_chunk) {
  std::vector<double> failed(static_cast<std::size_t>(opt.ranks), 0.0);
  if (failed_here) failed[static_cast<std::size_t>(opt.rank)] = static_cast<double>(error_chunk) + 1;
  opt.sum_across_ranks(failed.data(), failed.size());
  int first = -1;
  for (int r = 0; r < opt.ranks; ++r) {
    const double f = failed[static_cast<std::size_t>(r)];
    if (f > 0 && (first < 0 || f < failed[static_cast<std::size_t>(first)])) first = r;
  }
  if (first >= 0 && first != opt.rank)
    throw std::runtime_error("janssen::mc: paths " +
                             std::to_string(begin + static_cast<std::uint64_t>(failed[static_cast<std::size_t>(first)] - 1) *
                                                        opt.chunk_paths) +
                             "... failed on process " + std::to_string(first) + " of " + std::to_string(opt.ranks) +
                             " (its error message says why)");
}

}  // namespace

void for_paths(std::uint64_t begin, std::uint64_t end, const RunOptions& opt, const ChunkBody& body) {
  const std::uint64_t chunk = opt.chunk_paths;
  const std::int64_t n_chunks = static_cast<std::int64_t>((end - begin + chunk - 1) / chunk);
  std::exception_ptr error;
  std::int64_t error_chunk = std::numeric_limits<std::int64_t>::max();
  std::mutex mutex;
#pragma omp parallel for schedule(dynamic, 1) num_threads(opt.threads)
  for (std::int64_t c = 0; c < n_chunks; ++c) {
    if (c % opt.ranks != opt.rank) continue;
    const std::uint64_t b = begin + static_cast<std::uint64_t>(c) * chunk;
    const std::uint64_t e = std::min(end, b + chunk);
    try {
      body(b, e, omp_get_thread_num());
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex);
      if (c < error_chunk) {
        error_chunk = c;
        error = std::current_exception();
      }
    }
  }
  if (opt.ranks > 1) agree_on_failure(begin, opt, static_cast<bool>(error), error_chunk);
  if (error) std::rethrow_exception(error);
}

void share_rows(const RunOptions& opt, std::vector<double>& data, std::uint64_t begin, std::uint64_t end,
                std::size_t row_width) {
  if (opt.ranks <= 1 || end <= begin) return;
  opt.sum_across_ranks(data.data() + begin * row_width, static_cast<std::size_t>(end - begin) * row_width);
}

}  // namespace janssen::mc::detail
