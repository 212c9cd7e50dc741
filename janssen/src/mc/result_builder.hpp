#pragma once
// One assembly of a MonteCarloResult from any estimator (internal to janssen::core).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "janssen/mc/estimators.hpp"

namespace janssen::mc::detail {

// Columns of the solver's observation depths: at[j] holds S(x_j), at_h[w][j] S(x_j + h_w).
struct DepthIndex {
  std::vector<std::size_t> at;
  std::vector<std::vector<std::size_t>> at_h;
};

// Throws std::invalid_argument (function fn) when a request depth or depth + window is not one of
// solver.depths().
DepthIndex map_depths(const PathSolver& solver, const MomentRequest& request, const char* fn);

// The estimates of one run, by depth index j, window index w, order n.
class QuantityEstimator {
 public:
  virtual Estimate mean(std::size_t j) const = 0;
  virtual Estimate variance(std::size_t j) const = 0;
  virtual Estimate window_mean(std::size_t w, std::size_t j) const = 0;
  virtual Estimate window_variance(std::size_t w, std::size_t j) const = 0;
  virtual Estimate covariance(std::size_t i, std::size_t j) const = 0;  // i < j
  // E S^n, n >= 1; estimators without raw moments reject request.max_raw_moment > 0 beforehand.
  virtual Estimate raw_moment(int n, std::size_t j) const = 0;

 protected:
  ~QuantityEstimator() = default;
};

// Depths, windows, paths and every requested estimate (covariance diagonal = variance); the
// caller adds solver, reason, message and what only it has (quantiles, level paths).
MonteCarloResult build_result(const MomentRequest& request, const QuantityEstimator& q, std::uint64_t paths);

// Largest SE over the depths of options.target (relative to |estimate| if options.target_relative);
// inf when one is not finite.
double largest_target_se(const QuantityEstimator& q, std::size_t n_depths, const RunOptions& options);

}  // namespace janssen::mc::detail
