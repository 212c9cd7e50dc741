#include "result_builder.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "janssen/check.hpp"

namespace janssen::mc::detail {

DepthIndex map_depths(const PathSolver& solver, const MomentRequest& req, const char* fn) {
  const std::vector<double>& obs = solver.depths();
  auto find = [&](double x) {
    auto it = std::lower_bound(obs.begin(), obs.end(), x);
    if (it == obs.end() || *it != x)
      check::fail(fn, "request depth (or depth + window)", x, "a depth the solver was built to observe");
    return static_cast<std::size_t>(it - obs.begin());
  };
  DepthIndex ix;
  for (double x : req.depths) ix.at.push_back(find(x));
  for (double h : req.windows) {
    ix.at_h.emplace_back();
    for (double x : req.depths) ix.at_h.back().push_back(find(x + h));
  }
  return ix;
}

MonteCarloResult build_result(const MomentRequest& req, const QuantityEstimator& q, std::uint64_t paths) {
  MonteCarloResult r;
  const std::size_t nd = req.depths.size(), nw = req.windows.size();
  r.depths = req.depths;
  r.windows = req.windows;
  r.window_mean.resize(nw);
  r.window_variance.resize(nw);
  r.paths = paths;
  for (std::size_t j = 0; j < nd; ++j) {
    r.mean.push_back(q.mean(j));
    r.variance.push_back(q.variance(j));
    for (std::size_t w = 0; w < nw; ++w) {
      r.window_mean[w].push_back(q.window_mean(w, j));
      r.window_variance[w].push_back(q.window_variance(w, j));
    }
  }
  if (req.covariance) {
    r.covariance.assign(nd, std::vector<Estimate>(nd));
    for (std::size_t i = 0; i < nd; ++i) {
      r.covariance[i][i] = r.variance[i];
      for (std::size_t j = i + 1; j < nd; ++j) r.covariance[i][j] = r.covariance[j][i] = q.covariance(i, j);
    }
  }
  for (int n = 1; n <= req.max_raw_moment; ++n) {
    std::vector<Estimate> row;
    for (std::size_t j = 0; j < nd; ++j) row.push_back(q.raw_moment(n, j));
    r.raw_moments.push_back(row);
  }
  return r;
}

double largest_target_se(const QuantityEstimator& q, std::size_t n_depths, const RunOptions& opt) {
  double worst = 0;
  for (std::size_t j = 0; j < n_depths; ++j) {
    const Estimate e = opt.target == TargetQuantity::mean ? q.mean(j) : q.variance(j);
    const double se = opt.target_relative ? e.se / std::abs(e.value) : e.se;
    worst = std::max(worst, std::isfinite(se) ? se : std::numeric_limits<double>::infinity());
  }
  return worst;
}

}  // namespace janssen::mc::detail
