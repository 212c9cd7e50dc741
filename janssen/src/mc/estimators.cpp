// Options and requests of the estimators. The estimators: stored_samples.cpp (plain, Richardson),
// streaming.cpp (streaming plain, control variate, randomized truncation), multilevel.cpp; shared
// parts: path_runner (threads, processes), rounds (the stopping rule), result_builder.
#include "janssen/mc/estimators.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "janssen/check.hpp"

namespace janssen::mc {

const char* to_string(StopReason reason) {
  return reason == StopReason::target_reached ? "target_reached" : "budget_exhausted";
}

void MomentRequest::validate() const {
  constexpr const char* fn = "janssen::mc::MomentRequest::validate";
  if (depths.empty()) throw std::invalid_argument(std::string(fn) + ": field depths is empty: expected at least one depth");
  for (double x : depths) check::positive(fn, "depths[i]", x);
  for (double h : windows) check::positive(fn, "windows[i]", h);
  if (max_raw_moment < 0 || max_raw_moment > 8) check::fail(fn, "max_raw_moment", max_raw_moment, "an integer in 0..8");
  for (double p : quantile_levels)
    if (!(p > 0 && p < 1)) check::fail(fn, "quantile_levels[i]", p, "a level in (0, 1)");
  if (!(confidence > 0 && confidence < 1)) check::fail(fn, "confidence", confidence, "a value in (0, 1)");
}

std::vector<double> MomentRequest::observation_depths() const {
  std::vector<double> out = depths;
  for (double h : windows) {
    const std::vector<double> w = mc::observation_depths(depths, h);
    out.insert(out.end(), w.begin(), w.end());
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

void RunOptions::validate() const {
  constexpr const char* fn = "janssen::mc::RunOptions::validate";
  if (threads < 1) check::fail(fn, "threads", threads, "an integer >= 1");
  if (max_paths < 2) check::fail(fn, "max_paths", static_cast<double>(max_paths), "an integer >= 2");
  check::nonnegative(fn, "target_se", target_se);
  if (chunk_paths < 1) check::fail(fn, "chunk_paths", 0, "an integer >= 1");
  if (ranks < 1) check::fail(fn, "ranks", ranks, "an integer >= 1");
  if (rank < 0 || rank >= ranks) check::fail(fn, "rank", rank, "an integer in 0..ranks - 1");
  if (ranks > 1 && !sum_across_ranks)
    throw std::invalid_argument(std::string(fn) + ": field sum_across_ranks is empty with ranks = " +
                                std::to_string(ranks) + ": expected an all-reduce (sum) over the processes");
}

void MlmcOptions::validate() const {
  constexpr const char* fn = "janssen::mc::MlmcOptions::validate";
  check::positive(fn, "coarse_cell", coarse_cell);
  check::in_range(fn, "surface_grading", surface_grading, 0, 1);
  check::nonnegative(fn, "target_rmse", target_rmse);
  if (min_levels < 2) check::fail(fn, "min_levels", min_levels, "an integer >= 2");
  if (max_levels < min_levels || max_levels > 30)
    check::fail(fn, "max_levels", max_levels, "an integer in min_levels..30");
  if (pilot_paths < 2) check::fail(fn, "pilot_paths", static_cast<double>(pilot_paths), "an integer >= 2");
}

}  // namespace janssen::mc
