// Multilevel Monte Carlo of the grid scheme (Giles): run_mlmc.
#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <string>

#include "janssen/check.hpp"
#include "janssen/mc/estimators.hpp"
#include "janssen/random_streams.hpp"
#include "path_runner.hpp"
#include "result_builder.hpp"
#include "stored_samples.hpp"

namespace janssen::mc {

namespace {

using detail::Samples;

// One level: paths 0..N-1 on substream `level`; level 0 stores the d_0 solution in `fine`, level
// l >= 1 the pair (d_l, d_{l-1}).
struct Level {
  std::unique_ptr<GridSolver> grid;
  Samples s;
  double cost = 0;  // gamma variates per path
};

using Functional = std::function<double(const double* row)>;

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

// A smooth function of level-summed means: value given, gradient terms g_k * F_k define the
// per-level influence sum_k g_k dF_k; SE^2 = sum_l Var_l(influence) / N_l.
struct Linearized {
  double value;
  std::vector<std::pair<double, Functional>> gradient;
};

// Levels, their samples and the estimates from them. Functionals are centred on level-0 pilot
// means: cS_j for S(x_j), cW_wj for M_h(x_j).
class Multilevel final : public detail::QuantityEstimator {
 public:
  Multilevel(const NoiseParameters& params, const MomentRequest& req, const MlmcOptions& mo, const RunOptions& opt);
  // One step of the adaptive loop; false when the run is over (reason, message set).
  bool step(StopReason& reason, std::string& message);
  std::uint64_t total_paths() const;
  std::vector<std::uint64_t> level_paths() const;
  double bias() const { return bias_; }

  Estimate mean(std::size_t j) const override { return estimate(mean_of(fS(j), cS_[j])); }
  Estimate variance(std::size_t j) const override { return estimate(cov_of(fS(j), fS(j))); }
  Estimate window_mean(std::size_t w, std::size_t j) const override { return estimate(mean_of(fW(w, j), cW_[w][j])); }
  Estimate window_variance(std::size_t w, std::size_t j) const override {
    return estimate(cov_of(fW(w, j), fW(w, j)));
  }
  Estimate covariance(std::size_t i, std::size_t j) const override { return estimate(cov_of(fS(i), fS(j))); }
  Estimate raw_moment(int n, std::size_t j) const override {
    const std::size_t c = ix_.at[j];
    return estimate(mean_of([c, n](const double* rr) { return std::pow(rr[c], n); }, 0.0));
  }

 private:
  void add_level();
  void simulate_to(std::size_t l, std::uint64_t n);
  Functional fS(std::size_t j) const;
  Functional fW(std::size_t w, std::size_t j) const;
  double sum_mean(const Functional& f) const;
  Linearized mean_of(const Functional& f, double shift) const { return Linearized{shift + sum_mean(f), {{1.0, f}}}; }
  Linearized cov_of(const Functional& f, const Functional& g) const;
  std::vector<double> influence(const Linearized& q, std::size_t l) const;
  Estimate estimate(const Linearized& q) const;
  std::vector<std::uint64_t> wanted_paths(const std::vector<double>& V) const;

  const NoiseParameters& params_;
  const MomentRequest& req_;
  const MlmcOptions& mo_;
  const RunOptions& opt_;
  std::vector<double> obs_;
  std::vector<Level> levels_;
  detail::DepthIndex ix_;
  std::vector<double> cS_;
  std::vector<std::vector<double>> cW_;
  std::size_t jt_ = 0;  // the deepest requested depth drives the run
  double bias_ = 0;
};

Multilevel::Multilevel(const NoiseParameters& params, const MomentRequest& req, const MlmcOptions& mo,
                       const RunOptions& opt)
    : params_(params), req_(req), mo_(mo), opt_(opt), obs_(req.observation_depths()) {
  add_level();
  ix_ = detail::map_depths(*levels_[0].grid, req, "janssen::mc::run_mlmc");
  for (int l = 1; l < mo.min_levels; ++l) add_level();
  for (std::size_t l = 0; l < levels_.size(); ++l) simulate_to(l, mo.pilot_paths);
  const std::size_t nd = req.depths.size(), nw = req.windows.size();
  const Samples& s0 = levels_[0].s;
  cS_.resize(nd);
  cW_.assign(nw, std::vector<double>(nd));
  for (std::size_t j = 0; j < nd; ++j) {
    cS_[j] = average(s0.column(s0.fine, ix_.at[j]));
    for (std::size_t w = 0; w < nw; ++w)
      cW_[w][j] = average(detail::window_values(s0, s0.fine, ix_.at[j], ix_.at_h[w][j], req.windows[w]));
  }
  for (std::size_t j = 0; j < nd; ++j)
    if (req.depths[j] > req.depths[jt_]) jt_ = j;
}

void Multilevel::add_level() {
  const int l = static_cast<int>(levels_.size());
  Level lv;
  GridOptions go;
  go.cell = mo_.coarse_cell;
  go.surface_grading = mo_.surface_grading;
  go.bisections = std::max(0, l - 1);
  go.stream_id = streams::kMultilevel;
  lv.grid = std::make_unique<GridSolver>(params_, obs_, go);
  lv.s.n_obs = obs_.size();
  const double cells = static_cast<double>(lv.grid->boundaries().size() - 1);
  lv.cost = l == 0 ? cells : 2 * cells;
  levels_.push_back(std::move(lv));
}

void Multilevel::simulate_to(std::size_t l, std::uint64_t n) {
  Level& lv = levels_[l];
  const std::uint64_t done = lv.s.paths();
  if (n <= done) return;
  lv.s.fine.resize(n * lv.s.n_obs);
  if (l > 0) lv.s.coarse.resize(n * lv.s.n_obs);
  detail::for_paths(done, n, opt_, [&](std::uint64_t cb, std::uint64_t ce, int) {
    for (std::uint64_t p = cb; p < ce; ++p) {
      double* f = &lv.s.fine[p * lv.s.n_obs];
      if (l == 0) {
        PathWorkspace ws;
        lv.grid->solve_path(ws, opt_.seed, p, f);
      } else {
        lv.grid->solve_path_coupled(opt_.seed, p, static_cast<int>(l), f, &lv.s.coarse[p * lv.s.n_obs]);
      }
    }
  });
  detail::share_rows(opt_, lv.s.fine, done, n, lv.s.n_obs);
  if (l > 0) detail::share_rows(opt_, lv.s.coarse, done, n, lv.s.n_obs);
}

std::uint64_t Multilevel::total_paths() const {
  std::uint64_t t = 0;
  for (const Level& lv : levels_) t += lv.s.paths();
  return t;
}

std::vector<std::uint64_t> Multilevel::level_paths() const {
  std::vector<std::uint64_t> out;
  for (const Level& lv : levels_) out.push_back(lv.s.paths());
  return out;
}

Functional Multilevel::fS(std::size_t j) const {
  const std::size_t c = ix_.at[j];
  const double s0 = cS_[j];
  return [c, s0](const double* r) { return r[c] - s0; };
}

Functional Multilevel::fW(std::size_t w, std::size_t j) const {
  const std::size_t a = ix_.at[j], b = ix_.at_h[w][j];
  const double w0 = cW_[w][j], h = req_.windows[w];
  return [a, b, h, w0](const double* r) { return 1 - (r[b] - r[a]) / h - w0; };
}

double Multilevel::sum_mean(const Functional& f) const {
  double s = 0;
  for (std::size_t l = 0; l < levels_.size(); ++l) s += average(level_delta(levels_[l], l == 0, f));
  return s;
}

Linearized Multilevel::cov_of(const Functional& f, const Functional& g) const {
  const Functional fg = [f, g](const double* r) { return f(r) * g(r); };
  const double mf = sum_mean(f), mg = sum_mean(g);
  return Linearized{sum_mean(fg) - mf * mg, {{1.0, fg}, {-mg, f}, {-mf, g}}};
}

std::vector<double> Multilevel::influence(const Linearized& q, std::size_t l) const {
  std::vector<double> inf(levels_[l].s.paths(), 0.0);
  for (const auto& [g, f] : q.gradient) {
    const std::vector<double> d = level_delta(levels_[l], l == 0, f);
    for (std::size_t i = 0; i < inf.size(); ++i) inf[i] += g * d[i];
  }
  return inf;
}

Estimate Multilevel::estimate(const Linearized& q) const {
  double v = 0, k3 = 0;  // variance and third cumulant of the estimator
  for (std::size_t l = 0; l < levels_.size(); ++l) {
    const std::vector<double> inf = influence(q, l);
    const double n = static_cast<double>(inf.size()), m = average(inf);
    double m3 = 0;
    for (double x : inf) m3 += (x - m) * (x - m) * (x - m);
    v += sample_variance(inf) / n;
    k3 += m3 / n / (n * n);
  }
  return Estimate{q.value, std::sqrt(v), v > 0 ? k3 / (v * std::sqrt(v)) : 0.0};
}

// Paths per level for the level variances V: N_l = 2 / eps^2 sqrt(V_l / C_l) sum_k sqrt(V_k C_k)
// (Giles) with a target RMSE eps, else the budget split as N_l ~ sqrt(V_l / C_l); never fewer
// than a level has.
std::vector<std::uint64_t> Multilevel::wanted_paths(const std::vector<double>& V) const {
  const std::size_t L = levels_.size();
  std::vector<std::uint64_t> want(L);
  if (mo_.target_rmse > 0) {
    double sum = 0;
    for (std::size_t l = 0; l < L; ++l) sum += std::sqrt(V[l] * levels_[l].cost);
    const double eps2 = mo_.target_rmse * mo_.target_rmse;
    for (std::size_t l = 0; l < L; ++l)
      want[l] = std::max(levels_[l].s.paths(),
                         static_cast<std::uint64_t>(std::ceil(2 / eps2 * std::sqrt(V[l] / levels_[l].cost) * sum)));
  } else {
    double wsum = 0;
    for (std::size_t l = 0; l < L; ++l) wsum += std::sqrt(V[l] / levels_[l].cost);
    for (std::size_t l = 0; l < L; ++l)
      want[l] = std::max(levels_[l].s.paths(), static_cast<std::uint64_t>(static_cast<double>(opt_.max_paths) *
                                                                         std::sqrt(V[l] / levels_[l].cost) / wsum));
  }
  return want;
}

bool Multilevel::step(StopReason& reason, std::string& message) {
  const Linearized q = mo_.target == TargetQuantity::mean ? mean_of(fS(jt_), cS_[jt_]) : cov_of(fS(jt_), fS(jt_));
  const std::size_t L = levels_.size();
  std::vector<double> V(L), Y(L, 0.0);  // level variances; corrections of the linearized target (l >= 1)
  for (std::size_t l = 0; l < L; ++l) V[l] = sample_variance(influence(q, l));
  for (std::size_t l = 1; l < L; ++l)
    for (const auto& [g, f] : q.gradient) Y[l] += g * average(level_delta(levels_[l], false, f));
  // First-order weak error: bias of level L-1 ~ its correction Y_{L-1} (2^1 - 1 = 1).
  bias_ = L > 2 ? std::max(std::abs(Y[L - 1]), 0.5 * std::abs(Y[L - 2])) : std::abs(Y[L - 1]);
  if (opt_.progress) {  // RMSE estimate sqrt(sum V_l / N_l + bias^2)
    double v = bias_ * bias_;
    for (std::size_t l = 0; l < L; ++l) v += V[l] / static_cast<double>(std::max<std::uint64_t>(1, levels_[l].s.paths()));
    opt_.progress(RunProgress{total_paths(), opt_.max_paths, std::sqrt(v), mo_.target_rmse});
  }
  std::vector<std::uint64_t> want = wanted_paths(V);
  std::uint64_t want_total = 0;
  for (auto w : want) want_total += w;
  const std::uint64_t have = total_paths();
  if (want_total > opt_.max_paths) {  // scale the extra paths to the budget
    const double room = static_cast<double>(opt_.max_paths > have ? opt_.max_paths - have : 0);
    const double extra = static_cast<double>(want_total - have);
    for (std::size_t l = 0; l < L; ++l) {
      const std::uint64_t n = levels_[l].s.paths();
      simulate_to(l, n + static_cast<std::uint64_t>(static_cast<double>(want[l] - n) * room / extra));
    }
    message = "path budget of " + std::to_string(opt_.max_paths) + " spent";
    reason = StopReason::budget_exhausted;
    return false;
  }
  if (want_total > have) {
    for (std::size_t l = 0; l < L; ++l) simulate_to(l, want[l]);
    if (mo_.target_rmse > 0) return true;
    message = "fixed " + std::to_string(L) + " levels, path budget of " + std::to_string(opt_.max_paths) + " spent";
    reason = StopReason::budget_exhausted;
    return false;
  }
  if (mo_.target_rmse == 0) {
    message = "fixed " + std::to_string(L) + " levels";
    return false;
  }
  if (bias_ > mo_.target_rmse / std::sqrt(2.0)) {
    if (static_cast<int>(L) >= mo_.max_levels) {
      message = "bias estimate " + check::format_value(bias_) + " above target_rmse/sqrt(2) with max_levels = " +
                std::to_string(mo_.max_levels);
      reason = StopReason::budget_exhausted;
      return false;
    }
    add_level();
    simulate_to(L, mo_.pilot_paths);
    return true;
  }
  reason = StopReason::target_reached;
  message = "target RMSE " + check::format_value(mo_.target_rmse) + " reached with " + std::to_string(L) + " levels";
  return false;
}

}  // namespace

MonteCarloResult run_mlmc(const NoiseParameters& params, const MomentRequest& req, const MlmcOptions& mo,
                          const RunOptions& opt) {
  constexpr const char* fn = "janssen::mc::run_mlmc";
  req.validate();
  mo.validate();
  opt.validate();
  if (!req.quantile_levels.empty())
    check::fail(fn, "request.quantile_levels[0]", req.quantile_levels[0], "no quantiles (not available from multilevel runs)");
  Multilevel ml(params, req, mo, opt);
  StopReason reason = StopReason::budget_exhausted;
  std::string message;
  for (int iter = 0; iter < 200; ++iter)
    if (!ml.step(reason, message)) break;
  MonteCarloResult r = detail::build_result(req, ml, ml.total_paths());
  r.solver = "mlmc";
  r.level_paths = ml.level_paths();
  r.bias_estimate = ml.bias();
  r.reason = reason;
  r.message = message;
  return r;
}

}  // namespace janssen::mc
