// Estimators from stored samples: plain Monte Carlo and Richardson extrapolation.
#include "stored_samples.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>

#include <boost/math/distributions/normal.hpp>

#include "janssen/mc/estimators.hpp"
#include "path_runner.hpp"
#include "result_builder.hpp"
#include "rounds.hpp"

namespace janssen::mc::detail {

std::vector<double> Samples::column(const std::vector<double>& data, std::size_t j) const {
  std::vector<double> out(data.size() / n_obs);
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = data[i * n_obs + j];
  return out;
}

std::vector<double> window_values(const Samples& s, const std::vector<double>& data, std::size_t a, std::size_t b,
                                  double h) {
  std::vector<double> xa = s.column(data, a), xb = s.column(data, b);
  for (std::size_t i = 0; i < xa.size(); ++i) xa[i] = 1 - (xb[i] - xa[i]) / h;
  return xa;
}

}  // namespace janssen::mc::detail

namespace janssen::mc {

namespace {

using detail::DepthIndex;
using detail::Samples;

// An estimator's value theta and per-path influence values.
struct Stat {
  double theta;
  std::vector<double> influence;
};

Stat stat_mean(const std::vector<double>& x) {
  const double n = static_cast<double>(x.size());
  double s = 0;
  for (double v : x) s += v;
  const double m = s / n;
  Stat st{m, std::vector<double>(x.size())};
  for (std::size_t i = 0; i < x.size(); ++i) st.influence[i] = x[i] - m;
  return st;
}

Stat stat_cov(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  double sx = 0, sy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sx += x[i];
    sy += y[i];
  }
  const double mx = sx / n, my = sy / n;
  Stat st{0, std::vector<double>(x.size())};
  double s = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    st.influence[i] = (x[i] - mx) * (y[i] - my);
    s += st.influence[i];
  }
  const double c_biased = s / n;
  for (double& v : st.influence) v -= c_biased;
  st.theta = s / (n - 1);
  return st;
}

Estimate finish(const Stat& st) {
  const double n = static_cast<double>(st.influence.size());
  double s = 0;
  for (double v : st.influence) s += v;
  const double m = s / n;
  double ss = 0, s3 = 0;
  for (double v : st.influence) {
    const double e = v - m;
    ss += e * e;
    s3 += e * e * e;
  }
  const double m2 = ss / n, m3 = s3 / n;
  return {st.theta, std::sqrt(ss / (n - 1) / n), m2 > 0 ? m3 / (m2 * std::sqrt(m2 * n)) : 0.0};
}

// theta = 2 theta_f - theta_c with influence 2 psi_f - psi_c (Richardson).
Estimate finish(const Stat& f, const Stat& c) {
  Stat r{2 * f.theta - c.theta, std::vector<double>(f.influence.size())};
  for (std::size_t i = 0; i < r.influence.size(); ++i) r.influence[i] = 2 * f.influence[i] - c.influence[i];
  return finish(r);
}

using StatOf = std::function<Stat(const std::vector<double>& data)>;

// Estimates from the stored samples (Richardson: from fine and coarse).
class StoredEstimator final : public detail::QuantityEstimator {
 public:
  StoredEstimator(const Samples& s, const DepthIndex& ix, const MomentRequest& req, bool richardson)
      : s_(s), ix_(ix), req_(req), richardson_(richardson) {}
  Estimate mean(std::size_t j) const override {
    return est([&](const std::vector<double>& d) { return stat_mean(s_.column(d, ix_.at[j])); });
  }
  Estimate variance(std::size_t j) const override {
    return est([&](const std::vector<double>& d) {
      const auto x = s_.column(d, ix_.at[j]);
      return stat_cov(x, x);
    });
  }
  Estimate window_mean(std::size_t w, std::size_t j) const override {
    return est([&](const std::vector<double>& d) { return stat_mean(window(d, w, j)); });
  }
  Estimate window_variance(std::size_t w, std::size_t j) const override {
    return est([&](const std::vector<double>& d) {
      const auto v = window(d, w, j);
      return stat_cov(v, v);
    });
  }
  Estimate covariance(std::size_t i, std::size_t j) const override {
    return est([&](const std::vector<double>& d) {
      return stat_cov(s_.column(d, ix_.at[i]), s_.column(d, ix_.at[j]));
    });
  }
  Estimate raw_moment(int n, std::size_t j) const override {
    return est([&](const std::vector<double>& d) {
      auto x = s_.column(d, ix_.at[j]);
      for (double& v : x) v = std::pow(v, n);
      return stat_mean(x);
    });
  }

 private:
  Estimate est(const StatOf& f) const { return richardson_ ? finish(f(s_.fine), f(s_.coarse)) : finish(f(s_.fine)); }
  std::vector<double> window(const std::vector<double>& d, std::size_t w, std::size_t j) const {
    return detail::window_values(s_, d, ix_.at[j], ix_.at_h[w][j], req_.windows[w]);
  }
  const Samples& s_;
  const DepthIndex& ix_;
  const MomentRequest& req_;
  bool richardson_;
};

// Order statistic x_(ceil(N p)) and the distribution-free interval of ranks N p -+ z sqrt(N p (1 - p)).
std::vector<std::vector<QuantileEstimate>> quantiles(const Samples& s, const DepthIndex& ix, const MomentRequest& req) {
  std::vector<std::vector<QuantileEstimate>> out;
  if (req.quantile_levels.empty()) return out;
  const double z = boost::math::quantile(boost::math::normal(), 0.5 * (1 + req.confidence));
  const double N = static_cast<double>(s.paths());
  for (std::size_t j = 0; j < req.depths.size(); ++j) {
    std::vector<double> x = s.column(s.fine, ix.at[j]);
    std::sort(x.begin(), x.end());
    std::vector<QuantileEstimate> row;
    auto rank = [&](double k) {  // 1-based rank clamped to 1..N -> value
      const double kk = std::min(N, std::max(1.0, k));
      return x[static_cast<std::size_t>(kk) - 1];
    };
    for (double p : req.quantile_levels) {
      const double half = z * std::sqrt(N * p * (1 - p));
      row.push_back({p, rank(std::ceil(N * p)), rank(std::floor(N * p - half)), rank(std::ceil(N * p + half))});
    }
    out.push_back(row);
  }
  return out;
}

// simulate(begin, end, samples) fills rows [begin, end) of this process's chunks.
using SimulateRows = std::function<void(std::uint64_t begin, std::uint64_t end, Samples& s)>;

// Rounds of stored samples, then the estimates from all of them.
MonteCarloResult run_stored(const PathSolver& solver, const MomentRequest& req, const RunOptions& opt, bool richardson,
                            const char* fn, const SimulateRows& simulate) {
  req.validate();
  opt.validate();
  const DepthIndex ix = detail::map_depths(solver, req, fn);
  Samples s;
  s.n_obs = solver.depths().size();
  const StoredEstimator q(s, ix, req, richardson);
  const detail::RoundsOutcome out = detail::run_in_rounds(
      opt,
      [&](std::uint64_t begin, std::uint64_t end) {
        s.fine.resize(end * s.n_obs);
        if (richardson) s.coarse.resize(end * s.n_obs);
        simulate(begin, end, s);
        detail::share_rows(opt, s.fine, begin, end, s.n_obs);
        if (richardson) detail::share_rows(opt, s.coarse, begin, end, s.n_obs);
      },
      [&] { return detail::largest_target_se(q, req.depths.size(), opt); });
  MonteCarloResult r = detail::build_result(req, q, s.paths());
  r.quantiles = quantiles(s, ix, req);
  r.solver = solver.name() + (richardson ? "+richardson" : "");
  r.reason = out.reason;
  r.message = detail::stop_message(opt, out);
  return r;
}

}  // namespace

MonteCarloResult run_monte_carlo(const PathSolver& solver, const MomentRequest& request, const RunOptions& options) {
  return run_stored(solver, request, options, false, "janssen::mc::run_monte_carlo",
                    [&](std::uint64_t b, std::uint64_t e, Samples& s) {
                      // One workspace per thread; a path's result does not depend on it.
                      std::vector<std::unique_ptr<PathWorkspace>> ws(static_cast<std::size_t>(options.threads));
                      for (auto& w : ws) w = solver.make_workspace();
                      detail::for_paths(b, e, options, [&](std::uint64_t cb, std::uint64_t ce, int t) {
                        for (std::uint64_t p = cb; p < ce; ++p)
                          solver.solve_path(*ws[static_cast<std::size_t>(t)], options.seed, p, &s.fine[p * s.n_obs]);
                      });
                    });
}

MonteCarloResult run_richardson(const GridSolver& grid, const MomentRequest& request, const RunOptions& options) {
  return run_stored(grid, request, options, true, "janssen::mc::run_richardson",
                    [&](std::uint64_t b, std::uint64_t e, Samples& s) {
                      detail::for_paths(b, e, options, [&](std::uint64_t cb, std::uint64_t ce, int) {
                        for (std::uint64_t p = cb; p < ce; ++p)
                          grid.solve_path_coupled(options.seed, p, 0, &s.fine[p * s.n_obs], &s.coarse[p * s.n_obs]);
                      });
                    });
}

}  // namespace janssen::mc
