// Streaming second-order estimators: plain (no stored samples), control variate, randomized
// truncation. Only running means and co-moments are kept (Welford within a chunk, Chan's merge
// of the chunks in path order).
#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <stdexcept>
#include <memory>
#include <string>
#include <utility>

#include "janssen/check.hpp"
#include "janssen/mc/estimators.hpp"
#include "path_runner.hpp"
#include "result_builder.hpp"
#include "rounds.hpp"

namespace janssen::mc {

namespace {

using Pairs = std::vector<std::pair<std::size_t, std::size_t>>;

// Running means and selected co-moments of a vector v (Welford per path, Chan's merge).
struct Accumulator {
  double n = 0;
  std::vector<double> mean, comoment;  // comoment[k] = sum (v_p - m_p)(v_q - m_q) for pairs[k]
  Accumulator(std::size_t dim, std::size_t npairs) : mean(dim, 0.0), comoment(npairs, 0.0) {}
  void add(const std::vector<double>& v, const Pairs& pairs, std::vector<double>& delta) {
    n += 1;
    for (std::size_t p = 0; p < v.size(); ++p) {
      delta[p] = v[p] - mean[p];
      mean[p] += delta[p] / n;
    }
    for (std::size_t k = 0; k < pairs.size(); ++k)
      comoment[k] += delta[pairs[k].first] * (v[pairs[k].second] - mean[pairs[k].second]);
  }
  void merge(const Accumulator& o, const Pairs& pairs) {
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
  Pairs b_pairs;  // (i, j), i <= j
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
using SecondOrderFill = std::function<void(std::uint64_t, int, const Pairs&, std::vector<double>&, std::vector<double>&)>;

// A streaming estimator: per path a_i estimates E S(x_i) - mu_i and b_ij E (S_i - mu_i)(S_j - mu_j) - K_ij.
struct SecondOrderProblem {
  const char* fn = "";                                            // named in errors
  std::string name;                                               // MonteCarloResult::solver
  std::vector<double> mu;                                         // [observation depth]
  std::function<double(std::size_t, std::size_t)> known_second;  // K_ij
  SecondOrderFill fill;
};

// The forms of the requested quantities over the running means (a fixed order: means, variances,
// window mean and variance per window and depth, covariances), their co-moment pairs, and the
// estimates from the running totals.
class SecondOrderModel final : public detail::QuantityEstimator {
 public:
  SecondOrderModel(const PathSolver& solver, const MomentRequest& req, const SecondOrderProblem& prob);
  const SecondOrderLayout& layout() const { return lay_; }
  const Pairs& pairs() const { return pairs_; }
  Accumulator& total() { return total_; }

  Estimate mean(std::size_t j) const override { return estimate(mean_form(j)); }
  Estimate variance(std::size_t j) const override {
    const std::size_t a = ix_.at[j];
    Estimate e = estimate(cov_form(a, a));
    e.value += correct(a, a);
    return e;
  }
  Estimate window_mean(std::size_t w, std::size_t j) const override { return estimate(window_mean_form(w, j)); }
  Estimate window_variance(std::size_t w, std::size_t j) const override {
    const std::size_t a = ix_.at[j], b = ix_.at_h[w][j];
    const double h = req_.windows[w];
    Estimate e = estimate(window_variance_form(w, j));
    e.value += (correct(b, b) + correct(a, a) - 2 * correct(a, b)) / (h * h);
    return e;
  }
  Estimate covariance(std::size_t i, std::size_t j) const override {
    Estimate e = estimate(cov_form(ix_.at[i], ix_.at[j]));
    e.value += correct(ix_.at[i], ix_.at[j]);
    return e;
  }
  Estimate raw_moment(int, std::size_t) const override {
    throw std::logic_error("janssen::mc: raw moments are not estimated by the streaming estimators");
  }

 private:
  Form cov_form(std::size_t i, std::size_t j) const;
  Form mean_form(std::size_t j) const { return {mu_[ix_.at[j]] + acc().mean[ix_.at[j]], {{ix_.at[j], 1.0}}}; }
  Form window_mean_form(std::size_t w, std::size_t j) const;
  Form window_variance_form(std::size_t w, std::size_t j) const;
  std::vector<Form> all_forms() const;
  double comoment(std::size_t p, std::size_t q) const {
    return acc().comoment[pair_index_.at({std::min(p, q), std::max(p, q)})];
  }
  Estimate estimate(const Form& f) const;
  // cov(a_i, a_j) / N: the correction that makes mean(a_i) mean(a_j) unbiased.
  double correct(std::size_t i, std::size_t j) const { return comoment(i, j) / ((acc().n - 1) * acc().n); }
  const Accumulator& acc() const { return total_; }

  const MomentRequest& req_;
  detail::DepthIndex ix_;
  std::vector<double> mu_, M_;  // M_[k] = K for lay_.b_pairs[k]
  SecondOrderLayout lay_;
  std::map<std::pair<std::size_t, std::size_t>, std::size_t> pair_index_;
  Pairs pairs_;  // co-moment pairs: every pair within a form's support (p <= q)
  Accumulator total_{0, 0};
};

SecondOrderModel::SecondOrderModel(const PathSolver& solver, const MomentRequest& req, const SecondOrderProblem& prob)
    : req_(req), ix_(detail::map_depths(solver, req, prob.fn)), mu_(prob.mu) {
  const std::size_t nd = req.depths.size(), nw = req.windows.size();
  lay_.n = solver.depths().size();
  for (std::size_t j = 0; j < nd; ++j) {
    lay_.b(ix_.at[j], ix_.at[j]);
    for (std::size_t w = 0; w < nw; ++w) {
      lay_.b(ix_.at_h[w][j], ix_.at_h[w][j]);
      lay_.b(ix_.at[j], ix_.at_h[w][j]);
    }
  }
  if (req.covariance)
    for (std::size_t i = 0; i < nd; ++i)
      for (std::size_t j = i + 1; j < nd; ++j) lay_.b(ix_.at[i], ix_.at[j]);
  M_.resize(lay_.b_pairs.size());
  for (std::size_t k = 0; k < M_.size(); ++k) M_[k] = prob.known_second(lay_.b_pairs[k].first, lay_.b_pairs[k].second);
  total_ = Accumulator(lay_.dim(), 0);  // the probe: forms on zero means
  for (const Form& f : all_forms())
    for (const auto& gp : f.grad)
      for (const auto& gq : f.grad) {
        const std::pair<std::size_t, std::size_t> key{std::min(gp.first, gq.first), std::max(gp.first, gq.first)};
        if (pair_index_.emplace(key, pairs_.size()).second) pairs_.push_back(key);
      }
  total_ = Accumulator(lay_.dim(), pairs_.size());
}

Form SecondOrderModel::cov_form(std::size_t i, std::size_t j) const {
  // Cov = K_ij + mean(b_ij) - mean(a_i) mean(a_j) (+ cov(a_i, a_j) / N, added by the caller).
  const std::size_t bi = lay_.b_of(i, j);
  const double Ai = acc().mean[i], Aj = acc().mean[j];
  Form f;
  f.value = M_[bi - lay_.n] + acc().mean[bi] - Ai * Aj;
  f.grad = {{bi, 1.0}, {i, -Aj}, {j, -Ai}};
  return f;
}

Form SecondOrderModel::window_mean_form(std::size_t w, std::size_t j) const {
  const std::size_t a = ix_.at[j], b = ix_.at_h[w][j];
  const double h = req_.windows[w];
  return {1 - ((mu_[b] + acc().mean[b]) - (mu_[a] + acc().mean[a])) / h, {{b, -1 / h}, {a, 1 / h}}};
}

// Var M_h = (C_bb + C_aa - 2 C_ab) / h^2.
Form SecondOrderModel::window_variance_form(std::size_t w, std::size_t j) const {
  const std::size_t a = ix_.at[j], b = ix_.at_h[w][j];
  const double h = req_.windows[w];
  Form v;
  const double s = 1 / (h * h);
  for (const auto& [fo, wt] :
       {std::pair<Form, double>{cov_form(b, b), s}, {cov_form(a, a), s}, {cov_form(a, b), -2 * s}}) {
    v.value += wt * fo.value;
    for (const auto& [p, g] : fo.grad) v.grad.push_back({p, wt * g});
  }
  return v;
}

std::vector<Form> SecondOrderModel::all_forms() const {
  const std::size_t nd = req_.depths.size(), nw = req_.windows.size();
  std::vector<Form> out;
  for (std::size_t j = 0; j < nd; ++j) out.push_back(mean_form(j));
  for (std::size_t j = 0; j < nd; ++j) out.push_back(cov_form(ix_.at[j], ix_.at[j]));
  for (std::size_t w = 0; w < nw; ++w)
    for (std::size_t j = 0; j < nd; ++j) {
      out.push_back(window_mean_form(w, j));
      out.push_back(window_variance_form(w, j));
    }
  if (req_.covariance)
    for (std::size_t i = 0; i < nd; ++i)
      for (std::size_t j = i + 1; j < nd; ++j) out.push_back(cov_form(ix_.at[i], ix_.at[j]));
  return out;
}

// Value of a form and its delta-method SE: sqrt(g' C g / N), C the co-moments over N - 1.
Estimate SecondOrderModel::estimate(const Form& f) const {
  double v = 0;
  for (const auto& [p, gp] : f.grad)
    for (const auto& [q, gq] : f.grad) v += gp * gq * comoment(p, q);
  v /= (acc().n - 1);
  return Estimate{f.value, std::sqrt(std::max(v, 0.0) / acc().n), 0.0};
}

// Every process gets every chunk's accumulator: (n, mean, comoment) rows summed over the processes.
void share_accumulators(const RunOptions& opt, std::vector<Accumulator>& parts, std::size_t dim) {
  const std::size_t width = 1 + dim + parts.front().comoment.size();
  std::vector<double> rows(parts.size() * width, 0.0);
  for (std::size_t c = 0; c < parts.size(); ++c) {
    if (static_cast<int>(c % static_cast<std::size_t>(opt.ranks)) != opt.rank) continue;
    double* row = &rows[c * width];
    row[0] = parts[c].n;
    std::copy(parts[c].mean.begin(), parts[c].mean.end(), row + 1);
    std::copy(parts[c].comoment.begin(), parts[c].comoment.end(), row + 1 + dim);
  }
  detail::share_rows(opt, rows, 0, parts.size(), width);
  for (std::size_t c = 0; c < parts.size(); ++c) {
    const double* row = &rows[c * width];
    parts[c].n = row[0];
    std::copy(row + 1, row + 1 + dim, parts[c].mean.begin());
    std::copy(row + 1 + dim, row + width, parts[c].comoment.begin());
  }
}

// Paths [begin, end): one accumulator per chunk, merged into the total in path order.
void simulate_round(SecondOrderModel& model, const SecondOrderFill& fill, const RunOptions& opt, std::uint64_t begin,
                    std::uint64_t end) {
  const SecondOrderLayout& lay = model.layout();
  const Pairs& pairs = model.pairs();
  const std::uint64_t chunk = opt.chunk_paths;
  const std::uint64_t n_chunks = (end - begin + chunk - 1) / chunk;
  std::vector<Accumulator> parts(static_cast<std::size_t>(n_chunks), Accumulator(lay.dim(), pairs.size()));
  detail::for_paths(begin, end, opt, [&](std::uint64_t cb, std::uint64_t ce, int thread) {
    Accumulator& acc = parts[static_cast<std::size_t>((cb - begin) / chunk)];
    std::vector<double> a(lay.n), b(lay.b_pairs.size()), v(lay.dim()), delta(lay.dim());
    for (std::uint64_t p = cb; p < ce; ++p) {
      fill(p, thread, lay.b_pairs, a, b);
      for (std::size_t i = 0; i < lay.n; ++i) v[i] = a[i];
      for (std::size_t k = 0; k < b.size(); ++k) v[lay.n + k] = b[k];
      acc.add(v, pairs, delta);
    }
  });
  if (opt.ranks > 1) share_accumulators(opt, parts, lay.dim());
  for (const Accumulator& part : parts) model.total().merge(part, pairs);
}

MonteCarloResult run_second_order(const PathSolver& solver, const MomentRequest& req, const RunOptions& opt,
                                  const SecondOrderProblem& prob) {
  req.validate();
  opt.validate();
  if (req.max_raw_moment > 0)
    check::fail(prob.fn, "request.max_raw_moment", req.max_raw_moment, "0 (raw moments are not estimated here)");
  if (!req.quantile_levels.empty())
    check::fail(prob.fn, "request.quantile_levels[0]", req.quantile_levels[0], "no quantiles (samples are not stored)");
  SecondOrderModel model(solver, req, prob);
  const detail::RoundsOutcome out = detail::run_in_rounds(
      opt, [&](std::uint64_t begin, std::uint64_t end) { simulate_round(model, prob.fill, opt, begin, end); },
      [&] { return detail::largest_target_se(model, req.depths.size(), opt); });
  MonteCarloResult r = detail::build_result(req, model, out.paths);
  r.solver = prob.name;
  r.reason = out.reason;
  r.message = detail::stop_message(opt, out);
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
  SecondOrderProblem prob;
  prob.fn = "janssen::mc::run_monte_carlo_streaming";
  prob.name = solver.name();
  prob.mu = c;
  prob.known_second = [](std::size_t, std::size_t) { return 0.0; };
  prob.fill = [&](std::uint64_t p, int thread, const Pairs& b_pairs, std::vector<double>& a, std::vector<double>& b) {
    solver.solve_path(*ws[static_cast<std::size_t>(thread)], options.seed, p, a.data());
    for (std::size_t i = 0; i < nz; ++i) a[i] -= c[i];
    for (std::size_t k = 0; k < b_pairs.size(); ++k) b[k] = a[b_pairs[k].first] * a[b_pairs[k].second];
  };
  return run_second_order(solver, request, options, prob);
}

MonteCarloResult run_control_variate(const JumpSeriesSolver& solver, const MomentRequest& request,
                                     const RunOptions& options) {
  const std::vector<double>& obs = solver.depths();
  SecondOrderProblem prob;
  prob.fn = "janssen::mc::run_control_variate";
  prob.name = "series+control";
  prob.mu.resize(obs.size());
  for (std::size_t i = 0; i < obs.size(); ++i) prob.mu[i] = solver.control_mean(obs[i]);
  prob.known_second = [&](std::size_t i, std::size_t j) { return solver.control_covariance(obs[i], obs[j]); };
  const std::vector<double>& mu = prob.mu;
  prob.fill = [&](std::uint64_t p, int, const Pairs& b_pairs, std::vector<double>& a, std::vector<double>& b) {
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
  };
  return run_second_order(solver, request, options, prob);
}

MonteCarloResult run_randomized_truncation(const JumpSeriesSolver& solver, const MomentRequest& request,
                                           const RunOptions& options) {
  const std::vector<double>& obs = solver.depths();
  const std::size_t nz = obs.size();
  // Centring shift c_i (any constants; here the truncated process's exact mean): a_i estimates
  // E S(x_i) - c_i, b_ij E (S_i - c_i)(S_j - c_j), so no digits are lost to E S^2 - (E S)^2.
  SecondOrderProblem prob;
  prob.fn = "janssen::mc::run_randomized_truncation";
  prob.name = "series+randomized";
  prob.mu.resize(nz);
  for (std::size_t i = 0; i < nz; ++i) prob.mu[i] = solver.simulated_mean(obs[i]);
  prob.known_second = [](std::size_t, std::size_t) { return 0.0; };
  std::vector<double> weight(static_cast<std::size_t>(solver.max_level()) + 1);
  for (int k = 0; k <= solver.max_level(); ++k) weight[static_cast<std::size_t>(k)] = 1 / solver.level_probability(k);
  const std::vector<double>& c = prob.mu;
  prob.fill = [&](std::uint64_t p, int, const Pairs& b_pairs, std::vector<double>& a, std::vector<double>& b) {
    thread_local std::vector<double> rows;
    rows.resize(weight.size() * nz);
    const int N = solver.solve_path_levels(options.seed, p, rows.data());
    for (int l = 0; l <= N; ++l)
      for (std::size_t i = 0; i < nz; ++i) rows[static_cast<std::size_t>(l) * nz + i] -= c[i];
    for (std::size_t i = 0; i < nz; ++i) a[i] = rows[i];
    for (std::size_t k = 0; k < b_pairs.size(); ++k) b[k] = rows[b_pairs[k].first] * rows[b_pairs[k].second];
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
  };
  return run_second_order(solver, request, options, prob);
}

}  // namespace janssen::mc
