#pragma once
// The round-based driver of the single-level estimators (internal to janssen::core).
#include <cstdint>
#include <functional>
#include <string>

#include "janssen/mc/estimators.hpp"

namespace janssen::mc::detail {

struct RoundsOutcome {
  std::uint64_t paths = 0;  // paths simulated
  StopReason reason = StopReason::budget_exhausted;
  double se = 0;  // largest SE of the target quantity at the last check (inf if never checked)
};

// Simulates paths in rounds, simulate(begin, end) for [begin, end): 8 chunks first, then the
// paths expected to reach the target (at most doubling, at least one chunk), until
// largest_se() <= options.target_se (called after each round when target_se > 0) or
// options.max_paths paths are done.
RoundsOutcome run_in_rounds(const RunOptions& options,
                            const std::function<void(std::uint64_t begin, std::uint64_t end)>& simulate,
                            const std::function<double()>& largest_se);

// One line: why the run stopped.
std::string stop_message(const RunOptions& options, const RoundsOutcome& outcome);

}  // namespace janssen::mc::detail
