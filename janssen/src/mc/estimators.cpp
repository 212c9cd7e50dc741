#include "janssen/mc/estimators.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <stdexcept>

#include <boost/math/distributions/normal.hpp>
#include <omp.h>

#include "janssen/check.hpp"
#include "janssen/random_streams.hpp"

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

namespace {

// Runs body(chunk_begin, chunk_end, thread) for this process's chunks of paths [begin, end)
// (chunk c when c % ranks == rank) over `threads` OpenMP threads. The first exception (lowest
// chunk over all processes) is rethrown after the loop; with several processes every process
// learns of it through one all-reduce, so none is left waiting in a later one.
void for_paths(std::uint64_t begin, std::uint64_t end, const RunOptions& opt,
               const std::function<void(std::uint64_t chunk_begin, std::uint64_t chunk_end, int thread)>& body) {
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
  if (opt.ranks > 1) {
    // failed[r] = 1 + the lowest failed chunk of process r, 0 when none failed.
    std::vector<double> failed(static_cast<std::size_t>(opt.ranks), 0.0);
    if (error) failed[static_cast<std::size_t>(opt.rank)] = static_cast<double>(error_chunk) + 1;
    opt.sum_across_ranks(failed.data(), failed.size());
    int first = -1;
    for (int r = 0; r < opt.ranks; ++r) {
      const double f = failed[static_cast<std::size_t>(r)];
      if (f > 0 && (first < 0 || f < failed[static_cast<std::size_t>(first)])) first = r;
    }
    if (first >= 0 && first != opt.rank)
      throw std::runtime_error("janssen::mc: paths " +
                               std::to_string(begin + static_cast<std::uint64_t>(failed[static_cast<std::size_t>(first)] - 1) * chunk) +
                               "... failed on process " + std::to_string(first) + " of " +
                               std::to_string(opt.ranks) + " (its error message says why)");
  }
  if (error) std::rethrow_exception(error);
}

// After for_paths wrote rows [begin, end) (row_width doubles per path, rows of other processes'
// chunks left at 0): every process gets every row (one summand is the row, the others +0.0).
void share_rows(const RunOptions& opt, std::vector<double>& data, std::uint64_t begin, std::uint64_t end,
                std::size_t row_width) {
  if (opt.ranks <= 1 || end <= begin) return;
  opt.sum_across_ranks(data.data() + begin * row_width, static_cast<std::size_t>(end - begin) * row_width);
}

// Paths of the next round: the SE falls like N^-1/2, so aim at N (se / target)^2 with a 10 %
// margin, at least one chunk and at most doubling (no target: double).
std::uint64_t next_round(std::uint64_t done, double se, const RunOptions& opt) {
  if (!(opt.target_se > 0) || !std::isfinite(se) || se <= opt.target_se) return done;
  const double need = static_cast<double>(done) * (se / opt.target_se) * (se / opt.target_se) * 1.1;
  const double extra = std::ceil(need - static_cast<double>(done));
  if (extra >= static_cast<double>(done)) return done;
  return std::max<std::uint64_t>(opt.chunk_paths, static_cast<std::uint64_t>(extra));
}

// One line: why a run of `done` paths stopped (largest SE `se` of the target quantity).
std::string stop_message(const RunOptions& opt, StopReason reason, double se, std::uint64_t done) {
  const char* what = opt.target == TargetQuantity::mean ? "mean" : "variance";
  if (reason == StopReason::target_reached)
    return "target reached: largest " + std::string(opt.target_relative ? "relative " : "") + "SE of the " + what +
           " " + check::format_value(se) + " <= " + check::format_value(opt.target_se) + " after " +
           std::to_string(done) + " paths";
  if (opt.target_se > 0)
    return "path budget of " + std::to_string(opt.max_paths) + " exhausted; largest SE of the " + what + " " +
           check::format_value(se) + " > target " + check::format_value(opt.target_se);
  return "fixed path budget of " + std::to_string(opt.max_paths) + " paths done";
}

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
Estimate finish(const Stat& f, const Stat* c) {
  if (!c) return finish(f);
  Stat r{2 * f.theta - c->theta, std::vector<double>(f.influence.size())};
  for (std::size_t i = 0; i < r.influence.size(); ++i) r.influence[i] = 2 * f.influence[i] - c->influence[i];
  return finish(r);
}

// Stored samples: row-major, n_obs values per path.
struct Samples {
  std::size_t n_obs = 0;
  std::vector<double> fine, coarse;  // coarse only for Richardson
  std::uint64_t paths() const { return n_obs ? fine.size() / n_obs : 0; }
  std::vector<double> column(const std::vector<double>& data, std::size_t j) const {
    std::vector<double> out(data.size() / n_obs);
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = data[i * n_obs + j];
    return out;
  }
};

struct Index {
  std::vector<std::size_t> at;                 // column of x_j
  std::vector<std::vector<std::size_t>> at_h;  // [window][j]: column of x_j + h
};

Index map_depths(const PathSolver& solver, const MomentRequest& req, const char* fn) {
  const std::vector<double>& obs = solver.depths();
  auto find = [&](double x) {
    auto it = std::lower_bound(obs.begin(), obs.end(), x);
    if (it == obs.end() || *it != x)
      check::fail(fn, "request depth (or depth + window)", x, "a depth the solver was built to observe");
    return static_cast<std::size_t>(it - obs.begin());
  };
  Index ix;
  for (double x : req.depths) ix.at.push_back(find(x));
  for (double h : req.windows) {
    ix.at_h.emplace_back();
    for (double x : req.depths) ix.at_h.back().push_back(find(x + h));
  }
  return ix;
}

std::vector<double> window_values(const Samples& s, const std::vector<double>& data, std::size_t a,
                                  std::size_t b, double h) {
  std::vector<double> xa = s.column(data, a), xb = s.column(data, b);
  for (std::size_t i = 0; i < xa.size(); ++i) xa[i] = 1 - (xb[i] - xa[i]) / h;
  return xa;
}

// Largest SE of the target quantity over the depths (relative if asked).
double target_se(const Samples& s, const Index& ix, const RunOptions& opt, bool richardson) {
  double worst = 0;
  for (std::size_t j = 0; j < ix.at.size(); ++j) {
    auto one = [&](const std::vector<double>& data) {
      const std::vector<double> x = s.column(data, ix.at[j]);
      return opt.target == TargetQuantity::mean ? stat_mean(x) : stat_cov(x, x);
    };
    const Stat f = one(s.fine);
    Estimate e;
    if (richardson) {
      const Stat c = one(s.coarse);
      e = finish(f, &c);
    } else {
      e = finish(f);
    }
    const double se = opt.target_relative ? e.se / std::abs(e.value) : e.se;
    worst = std::max(worst, std::isfinite(se) ? se : std::numeric_limits<double>::infinity());
  }
  return worst;
}

MonteCarloResult summarize(const Samples& s, const Index& ix, const MomentRequest& req, bool richardson) {
  MonteCarloResult r;
  r.depths = req.depths;
  r.windows = req.windows;
  r.window_mean.resize(req.windows.size());
  r.window_variance.resize(req.windows.size());
  r.paths = s.paths();
  const std::size_t nd = req.depths.size();
  const Samples* ps = &s;
  auto est = [&](const std::function<Stat(const std::vector<double>&)>& f) {
    const Stat sf = f(ps->fine);
    if (!richardson) return finish(sf);
    const Stat sc = f(ps->coarse);
    return finish(sf, &sc);
  };
  for (std::size_t j = 0; j < nd; ++j) {
    r.mean.push_back(est([&](const std::vector<double>& d) { return stat_mean(s.column(d, ix.at[j])); }));
    r.variance.push_back(est([&](const std::vector<double>& d) {
      const auto x = s.column(d, ix.at[j]);
      return stat_cov(x, x);
    }));
    for (std::size_t w = 0; w < req.windows.size(); ++w) {
      const double h = req.windows[w];
      const std::size_t a = ix.at[j], b = ix.at_h[w][j];
      r.window_mean[w].push_back(
          est([&](const std::vector<double>& d) { return stat_mean(window_values(s, d, a, b, h)); }));
      r.window_variance[w].push_back(est([&](const std::vector<double>& d) {
        const auto v = window_values(s, d, a, b, h);
        return stat_cov(v, v);
      }));
    }
  }
  if (req.covariance) {
    r.covariance.assign(nd, std::vector<Estimate>(nd));
    for (std::size_t i = 0; i < nd; ++i)
      for (std::size_t j = i; j < nd; ++j) {
        const Estimate e = i == j ? r.variance[i] : est([&](const std::vector<double>& d) {
          return stat_cov(s.column(d, ix.at[i]), s.column(d, ix.at[j]));
        });
        r.covariance[i][j] = r.covariance[j][i] = e;
      }
  }
  for (int n = 1; n <= req.max_raw_moment; ++n) {
    std::vector<Estimate> row;
    for (std::size_t j = 0; j < nd; ++j)
      row.push_back(est([&](const std::vector<double>& d) {
        auto x = s.column(d, ix.at[j]);
        for (double& v : x) v = std::pow(v, n);
        return stat_mean(x);
      }));
    r.raw_moments.push_back(row);
  }
  if (!req.quantile_levels.empty()) {
    const double z = boost::math::quantile(boost::math::normal(), 0.5 * (1 + req.confidence));
    const double N = static_cast<double>(r.paths);
    for (std::size_t j = 0; j < nd; ++j) {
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
      r.quantiles.push_back(row);
    }
  }
  return r;
}

// Generic driver: simulate in rounds (8 chunks, then doubling) until target or budget.
MonteCarloResult run_rounds(const PathSolver& solver, const MomentRequest& req, const RunOptions& opt,
                            bool richardson, const char* fn,
                            const std::function<void(std::uint64_t, std::uint64_t, Samples&)>& simulate) {
  req.validate();
  opt.validate();
  const Index ix = map_depths(solver, req, fn);
  Samples s;
  s.n_obs = solver.depths().size();
  std::uint64_t done = 0, round = 8 * opt.chunk_paths;
  StopReason reason = StopReason::budget_exhausted;
  double se = std::numeric_limits<double>::infinity();
  for (;;) {
    const std::uint64_t end = std::min(opt.max_paths, done + round);
    s.fine.resize(end * s.n_obs);
    if (richardson) s.coarse.resize(end * s.n_obs);
    simulate(done, end, s);
    share_rows(opt, s.fine, done, end, s.n_obs);
    if (richardson) share_rows(opt, s.coarse, done, end, s.n_obs);
    done = end;
    if (opt.target_se > 0) {
      se = target_se(s, ix, opt, richardson);
      if (se <= opt.target_se) {
        reason = StopReason::target_reached;
        break;
      }
    }
    if (done >= opt.max_paths) break;
    round = next_round(done, se, opt);
  }
  MonteCarloResult r = summarize(s, ix, req, richardson);
  r.solver = solver.name() + (richardson ? "+richardson" : "");
  r.reason = reason;
  r.message = stop_message(opt, reason, se, done);
  return r;
}

}  // namespace

MonteCarloResult run_monte_carlo(const PathSolver& solver, const MomentRequest& request, const RunOptions& options) {
  return run_rounds(solver, request, options, false, "janssen::mc::run_monte_carlo",
                    [&](std::uint64_t b, std::uint64_t e, Samples& s) {
                      // One workspace per thread; a path's result does not depend on it.
                      std::vector<std::unique_ptr<PathWorkspace>> ws(static_cast<std::size_t>(options.threads));
                      for (auto& w : ws) w = solver.make_workspace();
                      for_paths(b, e, options, [&](std::uint64_t cb, std::uint64_t ce, int t) {
                        for (std::uint64_t p = cb; p < ce; ++p)
                          solver.solve_path(*ws[static_cast<std::size_t>(t)], options.seed, p, &s.fine[p * s.n_obs]);
                      });
                    });
}

MonteCarloResult run_richardson(const GridSolver& grid, const MomentRequest& request, const RunOptions& options) {
  return run_rounds(grid, request, options, true, "janssen::mc::run_richardson",
                    [&](std::uint64_t b, std::uint64_t e, Samples& s) {
                      for_paths(b, e, options, [&](std::uint64_t cb, std::uint64_t ce, int) {
                        for (std::uint64_t p = cb; p < ce; ++p)
                          grid.solve_path_coupled(options.seed, p, 0, &s.fine[p * s.n_obs], &s.coarse[p * s.n_obs]);
                      });
                    });
}

namespace {

// One level of a multilevel run: paths 0..N-1 on substream `level`; level 0 stores the d_0
// solution in `fine`, level l >= 1 the pair (d_l, d_{l-1}).
struct Level {
  std::unique_ptr<GridSolver> grid;
  Samples s;
  double cost = 0;  // gamma variates per path
};

using Functional = std::function<double(const double* row)>;

// Per-path level contributions dF = F(fine) - F(coarse) (F(fine) on level 0).
std::vector<double> level_delta(const Level& lv, bool first, const Functional& f) {
  const std::uint64_t n = lv.s.paths();
  std::vector<double> out(n);
  for (std::uint64_t i = 0; i < n; ++i) {
    out[i] = f(&lv.s.fine[i * lv.s.n_obs]);
    if (!first) out[i] -= f(&lv.s.coarse[i * lv.s.n_obs]);
  }
  return out;
}

double average(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

double sample_variance(const std::vector<double>& v) {
  const double m = average(v);
  double ss = 0;
  for (double x : v) ss += (x - m) * (x - m);
  return ss / static_cast<double>(v.size() - 1);
}

// A smooth function of level-summed means: value given, gradient terms g_k * F_k define the
// per-level influence sum_k g_k dF_k; SE^2 = sum_l Var_l(influence) / N_l.
struct Linearized {
  double value;
  std::vector<std::pair<double, Functional>> gradient;
};

}  // namespace

MonteCarloResult run_mlmc(const NoiseParameters& params, const MomentRequest& req, const MlmcOptions& mo,
                          const RunOptions& opt) {
  constexpr const char* fn = "janssen::mc::run_mlmc";
  req.validate();
  mo.validate();
  opt.validate();
  if (!req.quantile_levels.empty())
    check::fail(fn, "request.quantile_levels[0]", req.quantile_levels[0], "no quantiles (not available from multilevel runs)");
  const std::vector<double> obs = req.observation_depths();
  std::vector<Level> levels;
  auto add_level = [&]() {
    const int l = static_cast<int>(levels.size());
    Level lv;
    GridOptions go;
    go.cell = mo.coarse_cell;
    go.surface_grading = mo.surface_grading;
    go.bisections = std::max(0, l - 1);
    go.stream_id = streams::kMultilevel;
    lv.grid = std::make_unique<GridSolver>(params, obs, go);
    lv.s.n_obs = obs.size();
    const double cells = static_cast<double>(lv.grid->boundaries().size() - 1);
    lv.cost = l == 0 ? cells : 2 * cells;
    levels.push_back(std::move(lv));
  };
  add_level();
  const Index ix = map_depths(*levels[0].grid, req, fn);
  auto simulate_to = [&](std::size_t l, std::uint64_t n) {
    Level& lv = levels[l];
    const std::uint64_t done = lv.s.paths();
    if (n <= done) return;
    lv.s.fine.resize(n * lv.s.n_obs);
    if (l > 0) lv.s.coarse.resize(n * lv.s.n_obs);
    for_paths(done, n, opt, [&](std::uint64_t cb, std::uint64_t ce, int) {
      for (std::uint64_t p = cb; p < ce; ++p) {
        double* f = &lv.s.fine[p * lv.s.n_obs];
        if (l == 0) {
          PathWorkspace ws;
          lv.grid->solve_path(ws, opt.seed, p, f);
        } else {
          lv.grid->solve_path_coupled(opt.seed, p, l, f, &lv.s.coarse[p * lv.s.n_obs]);
        }
      }
    });
    share_rows(opt, lv.s.fine, done, n, lv.s.n_obs);
    if (l > 0) share_rows(opt, lv.s.coarse, done, n, lv.s.n_obs);
  };
  auto total_paths = [&]() {
    std::uint64_t t = 0;
    for (const Level& lv : levels) t += lv.s.paths();
    return t;
  };
  for (int l = 1; l < mo.min_levels; ++l) add_level();
  for (std::size_t l = 0; l < levels.size(); ++l) simulate_to(l, mo.pilot_paths);

  // Centring constants from the level-0 pilot: c_j for S(x_j), w_j for M_h(x_j).
  const std::size_t nd = req.depths.size();
  const std::size_t nw = req.windows.size();
  std::vector<double> cS(nd);
  std::vector<std::vector<double>> cW(nw, std::vector<double>(nd));
  for (std::size_t j = 0; j < nd; ++j) {
    cS[j] = average(levels[0].s.column(levels[0].s.fine, ix.at[j]));
    for (std::size_t w = 0; w < nw; ++w)
      cW[w][j] = average(window_values(levels[0].s, levels[0].s.fine, ix.at[j], ix.at_h[w][j], req.windows[w]));
  }
  auto fS = [&](std::size_t j) -> Functional { const std::size_t c = ix.at[j]; const double s0 = cS[j]; return [c, s0](const double* r) { return r[c] - s0; }; };
  auto fW = [&](std::size_t w, std::size_t j) -> Functional {
    const std::size_t a = ix.at[j], b = ix.at_h[w][j];
    const double w0 = cW[w][j], h = req.windows[w];
    return [a, b, h, w0](const double* r) { return 1 - (r[b] - r[a]) / h - w0; };
  };
  auto prod = [](Functional f, Functional g) -> Functional { return [f, g](const double* r) { return f(r) * g(r); }; };
  auto sum_mean = [&](const Functional& f) {
    double s = 0;
    for (std::size_t l = 0; l < levels.size(); ++l) s += average(level_delta(levels[l], l == 0, f));
    return s;
  };
  auto mean_of = [&](const Functional& f, double shift) { return Linearized{shift + sum_mean(f), {{1.0, f}}}; };
  auto cov_of = [&](const Functional& f, const Functional& g) {
    const double mf = sum_mean(f), mg = sum_mean(g);
    return Linearized{sum_mean(prod(f, g)) - mf * mg, {{1.0, prod(f, g)}, {-mg, f}, {-mf, g}}};
  };
  auto influence = [&](const Linearized& q, std::size_t l) {
    std::vector<double> inf(levels[l].s.paths(), 0.0);
    for (const auto& [g, f] : q.gradient) {
      const std::vector<double> d = level_delta(levels[l], l == 0, f);
      for (std::size_t i = 0; i < inf.size(); ++i) inf[i] += g * d[i];
    }
    return inf;
  };
  auto estimate = [&](const Linearized& q) {
    double v = 0, k3 = 0;  // variance and third cumulant of the estimator
    for (std::size_t l = 0; l < levels.size(); ++l) {
      const std::vector<double> inf = influence(q, l);
      const double n = static_cast<double>(inf.size()), m = average(inf);
      double m3 = 0;
      for (double x : inf) m3 += (x - m) * (x - m) * (x - m);
      v += sample_variance(inf) / n;
      k3 += m3 / n / (n * n);
    }
    return Estimate{q.value, std::sqrt(v), v > 0 ? k3 / (v * std::sqrt(v)) : 0.0};
  };
  std::size_t jt = 0;  // the deepest requested depth drives the run
  for (std::size_t j = 0; j < nd; ++j)
    if (req.depths[j] > req.depths[jt]) jt = j;
  auto target_q = [&]() {
    return mo.target == TargetQuantity::mean ? mean_of(fS(jt), cS[jt]) : cov_of(fS(jt), fS(jt));
  };

  StopReason reason = StopReason::budget_exhausted;
  std::string message;
  double bias = 0;
  for (int iter = 0; iter < 200; ++iter) {
    const Linearized q = target_q();
    const std::size_t L = levels.size();
    std::vector<double> V(L), Y(L, 0.0);
    for (std::size_t l = 0; l < L; ++l) V[l] = sample_variance(influence(q, l));
    // Level corrections of the linearized target, l >= 1.
    for (std::size_t l = 1; l < L; ++l) {
      double m = 0;
      for (const auto& [g, f] : q.gradient) m += g * average(level_delta(levels[l], false, f));
      Y[l] = m;
    }
    // First-order weak error: bias of level L-1 ~ its correction Y_{L-1} (2^1 - 1 = 1).
    bias = L > 2 ? std::max(std::abs(Y[L - 1]), 0.5 * std::abs(Y[L - 2])) : std::abs(Y[L - 1]);
    double sum = 0;
    for (std::size_t l = 0; l < L; ++l) sum += std::sqrt(V[l] * levels[l].cost);
    std::vector<std::uint64_t> want(L);
    if (mo.target_rmse > 0) {
      const double eps2 = mo.target_rmse * mo.target_rmse;
      for (std::size_t l = 0; l < L; ++l)
        want[l] = std::max(levels[l].s.paths(),
                           static_cast<std::uint64_t>(std::ceil(2 / eps2 * std::sqrt(V[l] / levels[l].cost) * sum)));
    } else {  // fixed levels: split the budget as N_l ~ sqrt(V_l / C_l)
      double wsum = 0;
      for (std::size_t l = 0; l < L; ++l) wsum += std::sqrt(V[l] / levels[l].cost);
      for (std::size_t l = 0; l < L; ++l)
        want[l] = std::max(levels[l].s.paths(), static_cast<std::uint64_t>(static_cast<double>(opt.max_paths) *
                                                                           std::sqrt(V[l] / levels[l].cost) / wsum));
    }
    std::uint64_t want_total = 0;
    for (auto w : want) want_total += w;
    const std::uint64_t have = total_paths();
    bool more = want_total > have;
    if (want_total > opt.max_paths) {  // scale the extra paths to the budget
      const double room = static_cast<double>(opt.max_paths > have ? opt.max_paths - have : 0);
      const double extra = static_cast<double>(want_total - have);
      for (std::size_t l = 0; l < L; ++l) {
        const std::uint64_t n = levels[l].s.paths();
        want[l] = n + static_cast<std::uint64_t>(static_cast<double>(want[l] - n) * room / extra);
      }
      for (std::size_t l = 0; l < L; ++l) simulate_to(l, want[l]);
      message = "path budget of " + std::to_string(opt.max_paths) + " spent";
      reason = StopReason::budget_exhausted;
      break;
    }
    if (more) {
      for (std::size_t l = 0; l < L; ++l) simulate_to(l, want[l]);
      if (mo.target_rmse == 0) {
        message = "fixed " + std::to_string(L) + " levels, path budget of " + std::to_string(opt.max_paths) + " spent";
        reason = StopReason::budget_exhausted;
        break;
      }
      continue;
    }
    if (mo.target_rmse == 0) {
      message = "fixed " + std::to_string(L) + " levels";
      break;
    }
    if (bias > mo.target_rmse / std::sqrt(2.0)) {
      if (static_cast<int>(L) >= mo.max_levels) {
        message = "bias estimate " + check::format_value(bias) + " above target_rmse/sqrt(2) with max_levels = " +
                  std::to_string(mo.max_levels);
        reason = StopReason::budget_exhausted;
        break;
      }
      add_level();
      simulate_to(L, mo.pilot_paths);
      continue;
    }
    reason = StopReason::target_reached;
    message = "target RMSE " + check::format_value(mo.target_rmse) + " reached with " + std::to_string(L) + " levels";
    break;
  }

  MonteCarloResult r;
  r.solver = "mlmc";
  r.depths = req.depths;
  r.windows = req.windows;
  r.window_mean.resize(nw);
  r.window_variance.resize(nw);
  r.paths = total_paths();
  for (const Level& lv : levels) r.level_paths.push_back(lv.s.paths());
  r.bias_estimate = bias;
  r.reason = reason;
  r.message = message;
  for (std::size_t j = 0; j < nd; ++j) {
    r.mean.push_back(estimate(mean_of(fS(j), cS[j])));
    r.variance.push_back(estimate(cov_of(fS(j), fS(j))));
    for (std::size_t w = 0; w < nw; ++w) {
      r.window_mean[w].push_back(estimate(mean_of(fW(w, j), cW[w][j])));
      r.window_variance[w].push_back(estimate(cov_of(fW(w, j), fW(w, j))));
    }
  }
  if (req.covariance) {
    r.covariance.assign(nd, std::vector<Estimate>(nd));
    for (std::size_t i = 0; i < nd; ++i)
      for (std::size_t j = i; j < nd; ++j)
        r.covariance[i][j] = r.covariance[j][i] = i == j ? r.variance[i] : estimate(cov_of(fS(i), fS(j)));
  }
  for (int n = 1; n <= req.max_raw_moment; ++n) {
    std::vector<Estimate> row;
    for (std::size_t j = 0; j < nd; ++j) {
      const std::size_t c = ix.at[j];
      row.push_back(estimate(mean_of([c, n](const double* rr) { return std::pow(rr[c], n); }, 0.0)));
    }
    r.raw_moments.push_back(row);
  }
  return r;
}


namespace {

// Running means and selected co-moments of a vector v (Welford per path, Chan's merge).
struct Accumulator {
  double n = 0;
  std::vector<double> mean, comoment;  // comoment[k] = sum (v_p - m_p)(v_q - m_q) for pairs[k]
  Accumulator(std::size_t dim, std::size_t npairs) : mean(dim, 0.0), comoment(npairs, 0.0) {}
  void add(const std::vector<double>& v, const std::vector<std::pair<std::size_t, std::size_t>>& pairs,
           std::vector<double>& delta) {
    n += 1;
    for (std::size_t p = 0; p < v.size(); ++p) {
      delta[p] = v[p] - mean[p];
      mean[p] += delta[p] / n;
    }
    for (std::size_t k = 0; k < pairs.size(); ++k)
      comoment[k] += delta[pairs[k].first] * (v[pairs[k].second] - mean[pairs[k].second]);
  }
  void merge(const Accumulator& o, const std::vector<std::pair<std::size_t, std::size_t>>& pairs) {
    if (o.n == 0) return;
    const double n_all = n + o.n, w = n * o.n / n_all;
    std::vector<double> d(mean.size());
    for (std::size_t p = 0; p < mean.size(); ++p) {
      d[p] = o.mean[p] - mean[p];
      mean[p] += d[p] * o.n / n_all;
    }
    for (std::size_t k = 0; k < pairs.size(); ++k)
      comoment[k] += o.comoment[k] + d[pairs[k].first] * d[pairs[k].second] * w;
    n = n_all;
  }
};

// A smooth function of the means: value and gradient over v.
struct Form {
  double value = 0;
  std::vector<std::pair<std::size_t, double>> grad;
};

// Layout of v: a_i for the n observation depths, then b_p for the listed (i <= j) pairs.
struct SecondOrderLayout {
  std::size_t n = 0;
  std::vector<std::pair<std::size_t, std::size_t>> b_pairs;  // (i, j), i <= j
  std::map<std::pair<std::size_t, std::size_t>, std::size_t> b_index;
  std::size_t b(std::size_t i, std::size_t j) {
    if (i > j) std::swap(i, j);
    auto it = b_index.find({i, j});
    if (it != b_index.end()) return n + it->second;
    b_index[{i, j}] = b_pairs.size();
    b_pairs.push_back({i, j});
    return n + b_pairs.size() - 1;
  }
  std::size_t b_of(std::size_t i, std::size_t j) const {
    if (i > j) std::swap(i, j);
    return n + b_index.at({i, j});
  }
  std::size_t dim() const { return n + b_pairs.size(); }
};

// fill(path, thread, pairs, a, b): a[i] for every observation depth, b[k] for pairs[k] = (i, j).
using SecondOrderFill = std::function<void(std::uint64_t, int, const std::vector<std::pair<std::size_t, std::size_t>>&,
                                           std::vector<double>&, std::vector<double>&)>;

MonteCarloResult run_second_order(const PathSolver& solver, const MomentRequest& req, const RunOptions& opt,
                                  const char* fn, const std::string& name, const std::vector<double>& mu,
                                  const std::function<double(std::size_t, std::size_t)>& known_second,
                                  const SecondOrderFill& fill) {
  req.validate();
  opt.validate();
  if (req.max_raw_moment > 0) check::fail(fn, "request.max_raw_moment", req.max_raw_moment, "0 (raw moments are not estimated here)");
  if (!req.quantile_levels.empty())
    check::fail(fn, "request.quantile_levels[0]", req.quantile_levels[0], "no quantiles (samples are not stored)");
  const Index ix = map_depths(solver, req, fn);
  const std::size_t nd = req.depths.size(), nw = req.windows.size();
  SecondOrderLayout lay;
  lay.n = solver.depths().size();
  for (std::size_t j = 0; j < nd; ++j) {
    lay.b(ix.at[j], ix.at[j]);
    for (std::size_t w = 0; w < nw; ++w) {
      lay.b(ix.at_h[w][j], ix.at_h[w][j]);
      lay.b(ix.at[j], ix.at_h[w][j]);
    }
  }
  if (req.covariance)
    for (std::size_t i = 0; i < nd; ++i)
      for (std::size_t j = i + 1; j < nd; ++j) lay.b(ix.at[i], ix.at[j]);
  std::vector<double> M(lay.b_pairs.size());
  for (std::size_t k = 0; k < M.size(); ++k) M[k] = known_second(lay.b_pairs[k].first, lay.b_pairs[k].second);

  // Forms in a fixed order from the current means: mean[j], var[j], window mean/var [w][j], cov.
  auto cov_form = [&](const Accumulator& acc, std::size_t i, std::size_t j) {
    // Cov = K_ij + mean(b_ij) - mean(a_i) mean(a_j) (+ cov(a_i, a_j) / N, added by the caller).
    const std::size_t bi = lay.b_of(i, j);
    const double Ai = acc.mean[i], Aj = acc.mean[j];
    Form f;
    f.value = M[bi - lay.n] + acc.mean[bi] - Ai * Aj;
    f.grad = {{bi, 1.0}, {i, -Aj}, {j, -Ai}};
    return f;
  };
  auto forms = [&](const Accumulator& acc) {
    std::vector<Form> out;
    for (std::size_t j = 0; j < nd; ++j) out.push_back({mu[ix.at[j]] + acc.mean[ix.at[j]], {{ix.at[j], 1.0}}});
    for (std::size_t j = 0; j < nd; ++j) out.push_back(cov_form(acc, ix.at[j], ix.at[j]));
    for (std::size_t w = 0; w < nw; ++w)
      for (std::size_t j = 0; j < nd; ++j) {
        const std::size_t a = ix.at[j], b = ix.at_h[w][j];
        const double h = req.windows[w];
        out.push_back({1 - ((mu[b] + acc.mean[b]) - (mu[a] + acc.mean[a])) / h, {{b, -1 / h}, {a, 1 / h}}});
        // Var M_h = (C_bb + C_aa - 2 C_ab) / h^2.
        Form v;
        const double s = 1 / (h * h);
        for (const auto& [fo, wt] : {std::pair<Form, double>{cov_form(acc, b, b), s},
                                     {cov_form(acc, a, a), s}, {cov_form(acc, a, b), -2 * s}}) {
          v.value += wt * fo.value;
          for (const auto& [p, g] : fo.grad) v.grad.push_back({p, wt * g});
        }
        out.push_back(v);
      }
    if (req.covariance)
      for (std::size_t i = 0; i < nd; ++i)
        for (std::size_t j = i + 1; j < nd; ++j) out.push_back(cov_form(acc, ix.at[i], ix.at[j]));
    return out;
  };
  // Co-moment pairs: every pair within a form's support (p <= q).
  std::map<std::pair<std::size_t, std::size_t>, std::size_t> pair_index;
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  {
    Accumulator probe(lay.dim(), 0);
    for (const Form& f : forms(probe))
      for (const auto& gp : f.grad)
        for (const auto& gq : f.grad) {
          const std::pair<std::size_t, std::size_t> key{std::min(gp.first, gq.first), std::max(gp.first, gq.first)};
          if (pair_index.emplace(key, pairs.size()).second) pairs.push_back(key);
        }
  }
  auto comoment = [&](const Accumulator& acc, std::size_t p, std::size_t q) {
    return acc.comoment[pair_index.at({std::min(p, q), std::max(p, q)})];
  };
  // Corrected value (unbiased product of means) and SE of a form.
  auto estimate = [&](const Accumulator& acc, const Form& f) {
    double v = 0;
    for (const auto& [p, gp] : f.grad)
      for (const auto& [q, gq] : f.grad) v += gp * gq * comoment(acc, p, q);
    v /= (acc.n - 1);
    return Estimate{f.value, std::sqrt(std::max(v, 0.0) / acc.n), 0.0};
  };
  auto correct = [&](const Accumulator& acc, std::size_t i, std::size_t j) {  // cov(a_i, a_j) / N
    return comoment(acc, i, j) / ((acc.n - 1) * acc.n);
  };

  Accumulator total(lay.dim(), pairs.size());
  const std::uint64_t chunk = opt.chunk_paths;
  std::uint64_t done = 0, round = 8 * chunk;
  StopReason reason = StopReason::budget_exhausted;
  double se = std::numeric_limits<double>::infinity();
  auto results = [&]() {
    MonteCarloResult r;
    r.solver = name;
    r.depths = req.depths;
    r.windows = req.windows;
    r.window_mean.resize(nw);
    r.window_variance.resize(nw);
    r.paths = done;
    const std::vector<Form> fs = forms(total);
    std::size_t k = 0;
    for (std::size_t j = 0; j < nd; ++j) r.mean.push_back(estimate(total, fs[k++]));
    for (std::size_t j = 0; j < nd; ++j) {
      Estimate e = estimate(total, fs[k++]);
      e.value += correct(total, ix.at[j], ix.at[j]);
      r.variance.push_back(e);
    }
    for (std::size_t w = 0; w < nw; ++w)
      for (std::size_t j = 0; j < nd; ++j) {
        const std::size_t a = ix.at[j], b = ix.at_h[w][j];
        const double h = req.windows[w];
        r.window_mean[w].push_back(estimate(total, fs[k++]));
        Estimate e = estimate(total, fs[k++]);
        e.value += (correct(total, b, b) + correct(total, a, a) - 2 * correct(total, a, b)) / (h * h);
        r.window_variance[w].push_back(e);
      }
    if (req.covariance) {
      r.covariance.assign(nd, std::vector<Estimate>(nd));
      for (std::size_t j = 0; j < nd; ++j) r.covariance[j][j] = r.variance[j];
      for (std::size_t i = 0; i < nd; ++i)
        for (std::size_t j = i + 1; j < nd; ++j) {
          Estimate e = estimate(total, fs[k++]);
          e.value += correct(total, ix.at[i], ix.at[j]);
          r.covariance[i][j] = r.covariance[j][i] = e;
        }
    }
    return r;
  };
  for (;;) {
    const std::uint64_t end = std::min(opt.max_paths, done + round);
    const std::uint64_t n_chunks = (end - done + chunk - 1) / chunk;
    std::vector<Accumulator> parts(static_cast<std::size_t>(n_chunks), Accumulator(lay.dim(), pairs.size()));
    const std::uint64_t begin = done;
    for_paths(begin, end, opt, [&](std::uint64_t cb, std::uint64_t ce, int thread) {
      Accumulator& acc = parts[static_cast<std::size_t>((cb - begin) / chunk)];
      std::vector<double> a(lay.n), b(lay.b_pairs.size()), v(lay.dim()), delta(lay.dim());
      for (std::uint64_t p = cb; p < ce; ++p) {
        fill(p, thread, lay.b_pairs, a, b);
        for (std::size_t i = 0; i < lay.n; ++i) v[i] = a[i];
        for (std::size_t k = 0; k < b.size(); ++k) v[lay.n + k] = b[k];
        acc.add(v, pairs, delta);
      }
    });
    if (opt.ranks > 1) {  // every process gets every chunk's accumulator: (n, mean, comoment) rows
      const std::size_t width = 1 + lay.dim() + pairs.size();
      std::vector<double> rows(parts.size() * width, 0.0);
      for (std::size_t c = 0; c < parts.size(); ++c) {
        if (static_cast<int>(c % static_cast<std::size_t>(opt.ranks)) != opt.rank) continue;
        double* row = &rows[c * width];
        row[0] = parts[c].n;
        std::copy(parts[c].mean.begin(), parts[c].mean.end(), row + 1);
        std::copy(parts[c].comoment.begin(), parts[c].comoment.end(), row + 1 + lay.dim());
      }
      share_rows(opt, rows, 0, parts.size(), width);
      for (std::size_t c = 0; c < parts.size(); ++c) {
        const double* row = &rows[c * width];
        parts[c].n = row[0];
        std::copy(row + 1, row + 1 + lay.dim(), parts[c].mean.begin());
        std::copy(row + 1 + lay.dim(), row + width, parts[c].comoment.begin());
      }
    }
    for (const Accumulator& part : parts) total.merge(part, pairs);
    done = end;
    if (opt.target_se > 0) {
      const MonteCarloResult r = results();
      se = 0;
      for (std::size_t j = 0; j < nd; ++j) {
        const Estimate& e = opt.target == TargetQuantity::mean ? r.mean[j] : r.variance[j];
        const double s = opt.target_relative ? e.se / std::abs(e.value) : e.se;
        se = std::max(se, std::isfinite(s) ? s : std::numeric_limits<double>::infinity());
      }
      if (se <= opt.target_se) {
        reason = StopReason::target_reached;
        break;
      }
    }
    if (done >= opt.max_paths) break;
    round = next_round(done, se, opt);
  }
  MonteCarloResult r = results();
  r.reason = reason;
  r.message = stop_message(opt, reason, se, done);
  return r;
}

}  // namespace

MonteCarloResult run_monte_carlo_streaming(const PathSolver& solver, const MomentRequest& request,
                                           const RunOptions& options) {
  const std::vector<double>& obs = solver.depths();
  const std::size_t nz = obs.size();
  // Centring shift: path 0's values (estimates are shift-invariant; the shift only saves digits).
  std::vector<double> c(nz);
  {
    const auto ws = solver.make_workspace();
    solver.solve_path(*ws, options.seed, 0, c.data());
  }
  std::vector<std::unique_ptr<PathWorkspace>> ws(static_cast<std::size_t>(std::max(1, options.threads)));
  for (auto& w : ws) w = solver.make_workspace();
  return run_second_order(solver, request, options, "janssen::mc::run_monte_carlo_streaming", solver.name(), c,
                          [](std::size_t, std::size_t) { return 0.0; },
                          [&](std::uint64_t p, int thread, const std::vector<std::pair<std::size_t, std::size_t>>& b_pairs,
                              std::vector<double>& a, std::vector<double>& b) {
                            solver.solve_path(*ws[static_cast<std::size_t>(thread)], options.seed, p, a.data());
                            for (std::size_t i = 0; i < nz; ++i) a[i] -= c[i];
                            for (std::size_t k = 0; k < b_pairs.size(); ++k) b[k] = a[b_pairs[k].first] * a[b_pairs[k].second];
                          });
}

MonteCarloResult run_control_variate(const JumpSeriesSolver& solver, const MomentRequest& request,
                                     const RunOptions& options) {
  const std::vector<double>& obs = solver.depths();
  std::vector<double> mu(obs.size());
  for (std::size_t i = 0; i < obs.size(); ++i) mu[i] = solver.control_mean(obs[i]);
  auto second = [&](std::size_t i, std::size_t j) { return solver.control_covariance(obs[i], obs[j]); };
  return run_second_order(solver, request, options, "janssen::mc::run_control_variate", "series+control", mu, second,
                          [&](std::uint64_t p, int, const std::vector<std::pair<std::size_t, std::size_t>>& b_pairs,
                              std::vector<double>& a, std::vector<double>& b) {
                            thread_local std::vector<double> S, Sc;
                            S.resize(obs.size());
                            Sc.resize(obs.size());
                            solver.solve_path_control(options.seed, p, S.data(), Sc.data());
                            for (std::size_t i = 0; i < obs.size(); ++i) {
                              a[i] = S[i] - Sc[i];
                              S[i] -= mu[i];  // centred on the control's mean
                              Sc[i] -= mu[i];
                            }
                            for (std::size_t k = 0; k < b_pairs.size(); ++k) {
                              const auto [i, j] = b_pairs[k];
                              b[k] = S[i] * S[j] - Sc[i] * Sc[j];
                            }
                          });
}

MonteCarloResult run_randomized_truncation(const JumpSeriesSolver& solver, const MomentRequest& request,
                                           const RunOptions& options) {
  const std::vector<double>& obs = solver.depths();
  const std::size_t nz = obs.size();
  // Centring shift c_i (any constants; here the truncated process's exact mean): a_i estimates
  // E S(x_i) - c_i, b_ij E (S_i - c_i)(S_j - c_j), so no digits are lost to E S^2 - (E S)^2.
  std::vector<double> c(nz);
  for (std::size_t i = 0; i < nz; ++i) c[i] = solver.simulated_mean(obs[i]);
  std::vector<double> weight(static_cast<std::size_t>(solver.max_level()) + 1);
  for (int k = 0; k <= solver.max_level(); ++k) weight[static_cast<std::size_t>(k)] = 1 / solver.level_probability(k);
  return run_second_order(solver, request, options, "janssen::mc::run_randomized_truncation", "series+randomized",
                          c, [](std::size_t, std::size_t) { return 0.0; },
                          [&](std::uint64_t p, int, const std::vector<std::pair<std::size_t, std::size_t>>& b_pairs,
                              std::vector<double>& a, std::vector<double>& b) {
                            thread_local std::vector<double> rows;
                            rows.resize((weight.size()) * nz);
                            const int N = solver.solve_path_levels(options.seed, p, rows.data());
                            for (int l = 0; l <= N; ++l)
                              for (std::size_t i = 0; i < nz; ++i) rows[static_cast<std::size_t>(l) * nz + i] -= c[i];
                            for (std::size_t i = 0; i < nz; ++i) a[i] = rows[i];
                            for (std::size_t k = 0; k < b_pairs.size(); ++k)
                              b[k] = rows[b_pairs[k].first] * rows[b_pairs[k].second];
                            for (int l = 1; l <= N; ++l) {
                              const double* f = &rows[static_cast<std::size_t>(l) * nz];
                              const double* g = f - nz;  // level l - 1
                              const double w = weight[static_cast<std::size_t>(l)];
                              for (std::size_t i = 0; i < nz; ++i) a[i] += (f[i] - g[i]) * w;
                              for (std::size_t k = 0; k < b_pairs.size(); ++k) {
                                const auto [i, j] = b_pairs[k];
                                b[k] += (f[i] * f[j] - g[i] * g[j]) * w;
                              }
                            }
                          });
}

}  // namespace janssen::mc
