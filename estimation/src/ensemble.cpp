#include "janssen/estimation/ensemble.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/normal.hpp>
#include <cstdio>

#include "janssen/check.hpp"

namespace janssen::estimation {

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

double mean_of(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s / double(v.size());
}

double sd_of(const std::vector<double>& v, double m) {
  if (v.size() < 2) return kNaN;
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / double(v.size() - 1));
}

// Cochran's Q of finite values v with standard errors s (all > 0), and its chi2(n - 1) p-value.
void cochran(PooledEstimate& p, const std::vector<double>& v, const std::vector<double>& s) {
  double sw = 0, swx = 0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    sw += 1 / (s[i] * s[i]);
    swx += v[i] / (s[i] * s[i]);
  }
  const double mw = swx / sw;
  double q = 0;
  for (std::size_t i = 0; i < v.size(); ++i) q += (v[i] - mw) * (v[i] - mw) / (s[i] * s[i]);
  p.cochran_q = q;
  p.cochran_p = boost::math::cdf(boost::math::complement(boost::math::chi_squared_distribution<double>(p.n - 1), q));
}

}  // namespace

PooledEstimate pool_estimates(const std::string& name, const std::vector<double>& values, const std::vector<double>& se) {
  PooledEstimate p;
  p.name = name;
  std::vector<double> v, s;
  for (std::size_t i = 0; i < values.size(); ++i)
    if (std::isfinite(values[i])) {
      v.push_back(values[i]);
      s.push_back(i < se.size() ? se[i] : kNaN);
    }
  p.n = int(v.size());
  p.mean = p.sd = p.se = p.rms_within_se = p.cochran_q = p.cochran_p = kNaN;
  if (v.empty()) return p;
  p.mean = mean_of(v);
  p.sd = sd_of(v, p.mean);
  p.se = p.sd / std::sqrt(double(p.n));
  double s2 = 0;
  int ns = 0;
  bool all_se = true;
  for (double e : s) {
    if (std::isfinite(e) && e > 0) {
      s2 += e * e;
      ++ns;
    } else {
      all_se = false;
    }
  }
  if (ns > 0) p.rms_within_se = std::sqrt(s2 / ns);
  if (p.n >= 2 && all_se) cochran(p, v, s);
  return p;
}

DepthTest depth_test(double x, const std::vector<double>& samples, double model_mean, double model_sd) {
  const char* fn = "janssen::estimation::depth_test";
  if (samples.size() < 2) check::fail(fn, "samples.size()", double(samples.size()), "at least 2 samples");
  check::finite(fn, "model_mean", model_mean);
  check::positive(fn, "model_sd", model_sd);
  DepthTest t;
  t.x = x;
  t.n = int(samples.size());
  t.mean = mean_of(samples);
  t.sd = sd_of(samples, t.mean);
  t.model_mean = model_mean;
  t.model_sd = model_sd;
  t.z = (t.mean - model_mean) / (model_sd / std::sqrt(double(t.n)));
  t.z_p = 2 * boost::math::cdf(boost::math::complement(boost::math::normal_distribution<double>(), std::abs(t.z)));
  t.chi2 = (t.n - 1) * t.sd * t.sd / (model_sd * model_sd);
  const boost::math::chi_squared_distribution<double> chi(t.n - 1);
  const double lower = boost::math::cdf(chi, t.chi2), upper = boost::math::cdf(boost::math::complement(chi, t.chi2));
  t.chi2_p = std::min(1.0, 2 * std::min(lower, upper));
  return t;
}

double stress_at(const CrossSections& s, double x) {
  const auto it = std::lower_bound(s.x.begin(), s.x.end(), x);
  if (it == s.x.end()) return s.S.back();
  const std::size_t j = std::size_t(it - s.x.begin());
  if (j == 0 || *it == x) return s.S[j];
  const double t = (x - s.x[j - 1]) / (s.x[j] - s.x[j - 1]);
  return s.S[j - 1] + t * (s.S[j] - s.S[j - 1]);
}

void EnsembleOptions::validate() const {
  const char* fn = "janssen::estimation::EnsembleOptions::validate";
  check::positive(fn, "h", h);
  check::positive(fn, "grid", grid);
  check::nonnegative(fn, "bottom_layer", bottom_layer);
  check::nonnegative(fn, "top_layer", top_layer);
  if (!(step_fraction > 0 && step_fraction <= 1)) check::fail(fn, "step_fraction", step_fraction, "a value in (0, 1]");
  if (!(alpha > 0 && alpha < 1)) check::fail(fn, "alpha", alpha, "a value in (0, 1)");
}

namespace {

void validate_members(const std::vector<EnsembleMember>& members, const std::vector<std::string>& parameters) {
  const char* fn = "janssen::estimation::analyse_ensemble";
  if (members.empty()) throw std::invalid_argument(std::string(fn) + ": argument members is empty: expected a realization");
  for (const EnsembleMember& m : members) {
    if (m.sections.x.empty() || m.sections.x.size() != m.sections.S.size())
      throw std::invalid_argument(std::string(fn) + ": member " + m.label + " has no cross-sections (or x and S differ in length)");
    if (m.value.size() != parameters.size() || m.se.size() != parameters.size())
      throw std::invalid_argument(std::string(fn) + ": member " + m.label + " has " + std::to_string(m.value.size()) +
                                  " values and " + std::to_string(m.se.size()) + " standard errors: expected " +
                                  std::to_string(parameters.size()) + " (one per parameter)");
  }
}

std::vector<PooledEstimate> pool_members(const std::vector<EnsembleMember>& members,
                                         const std::vector<std::string>& parameters) {
  std::vector<PooledEstimate> pooled;
  for (std::size_t q = 0; q < parameters.size(); ++q) {
    std::vector<double> v, s;
    for (const EnsembleMember& m : members) {
      const bool use = m.estimated && m.flagged.empty();
      v.push_back(use ? m.value[q] : kNaN);
      s.push_back(use ? m.se[q] : kNaN);
    }
    pooled.push_back(pool_estimates(parameters[q], v, s));
  }
  return pooled;
}

double pooled_mean(const EnsembleAnalysis& a, const char* name) {
  for (const PooledEstimate& p : a.pooled)
    if (p.name == name) return p.mean;
  return kNaN;
}

// The common depth range, the S grid, S of every member on it and the model's S at the pooled estimates.
void stress_functions(EnsembleAnalysis& a, const std::vector<EnsembleMember>& members, const EnsembleOptions& opt) {
  a.x_lo = -std::numeric_limits<double>::infinity();
  a.x_hi = std::numeric_limits<double>::infinity();
  for (const EnsembleMember& m : members) {
    a.x_lo = std::max(a.x_lo, m.sections.x.front());
    a.x_hi = std::min(a.x_hi, m.sections.x.back());
  }
  for (long k = std::max(1L, long(std::ceil(a.x_lo / opt.grid - 1e-9))); double(k) * opt.grid <= a.x_hi + 1e-9 * opt.grid; ++k)
    a.x.push_back(double(k) * opt.grid);
  a.S.assign(members.size(), {});
  for (std::size_t r = 0; r < members.size(); ++r)
    for (double x : a.x) a.S[r].push_back(stress_at(members[r].sections, std::min(x, a.x_hi)));
  for (std::size_t k = 0; k < a.x.size(); ++k) {
    std::vector<double> v;
    for (const auto& row : a.S) v.push_back(row[k]);
    a.S_function.mean.push_back(mean_of(v));
    a.S_function.sd.push_back(sd_of(v, a.S_function.mean.back()));
  }
  if (a.have_model && !a.x.empty())
    a.model_S = predict(pooled_mean(a, "kappa_K"), pooled_mean(a, "I_K"), pooled_mean(a, "mu_m"), pooled_mean(a, "mu_I"),
                        a.x, opt.h);
}

// Windowed K S and K on common window starts; a member whose data moving_averages refuses (e.g.
// S < 0 in a section) is left out of them, with a note.
std::string window_functions(EnsembleAnalysis& a, const std::vector<EnsembleMember>& members, const EnsembleOptions& opt) {
  EnsembleWindows& w = a.windows;
  w.h = opt.h;
  std::string note;
  if (!(a.x_hi - a.x_lo >= opt.h)) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "no K S and K functions: common depth range [%.3g, %.3g] shorter than h = %g", a.x_lo,
                  a.x_hi, opt.h);
    return buf;
  }
  MovingAverageOptions mo;
  mo.x_begin = a.x_lo;
  mo.x_end = a.x_hi;
  mo.step_fraction = opt.step_fraction;
  for (std::size_t r = 0; r < members.size(); ++r) {
    try {
      w.series.push_back(moving_averages(members[r].wall, members[r].sections, opt.h, mo));
      w.members.push_back(r);
    } catch (const std::exception& e) {
      note += (note.empty() ? "" : "; ") + members[r].label + " left out of the K S and K functions: " + e.what();
    }
  }
  if (w.series.empty()) return "no K S and K functions: " + note;
  std::size_t nw = w.series[0].size();
  for (const auto& s : w.series) nw = std::min(nw, s.size());
  w.x_begin.assign(w.series[0].x_begin.begin(), w.series[0].x_begin.begin() + long(nw));
  for (std::size_t k = 0; k < nw; ++k) {
    std::vector<double> ks, kk;
    for (const auto& s : w.series) {
      ks.push_back(s.normal[k]);
      kk.push_back(s.K[k]);
    }
    w.KS.mean.push_back(mean_of(ks));
    w.KS.sd.push_back(sd_of(ks, w.KS.mean.back()));
    w.K.mean.push_back(mean_of(kk));
    w.K.sd.push_back(sd_of(kk, w.K.mean.back()));
  }
  std::vector<double> x_pos;
  for (double x : w.x_begin) x_pos.push_back(std::max(x, 1e-12));
  if (a.have_model && !w.x_begin.empty())
    w.model = predict(pooled_mean(a, "kappa_K"), pooled_mean(a, "I_K"), pooled_mean(a, "mu_m"), pooled_mean(a, "mu_I"),
                      x_pos, opt.h);
  return note;
}

// Test depths: the integers x > top_layer with x <= x_hi - bottom_layer (else the grid point nearest
// the middle of [max(x_lo, top_layer), max(x_lo, x_hi - bottom_layer)]); in the top layer
// (`top` = true) x = top_layer / 2 and the integers in [1, top_layer].
std::vector<std::size_t> test_depths(const EnsembleAnalysis& a, const EnsembleOptions& opt, bool top) {
  std::vector<std::size_t> idx;
  const double x_test_max = a.x_hi - opt.bottom_layer;
  auto integer = [](double x) { return std::abs(x - std::round(x)) < 1e-9; };
  for (std::size_t k = 0; k < a.x.size(); ++k) {
    const double x = a.x[k];
    if (top ? (x <= opt.top_layer + 1e-9 && ((integer(x) && x >= 1) || std::abs(x - opt.top_layer / 2) < 0.5 * opt.grid))
            : (integer(x) && x >= 1 && x > opt.top_layer + 1e-9 && x <= x_test_max + 1e-9))
      idx.push_back(k);
  }
  if (!top && idx.empty() && !a.x.empty()) {
    const double lo = std::max(a.x_lo, opt.top_layer);
    const double mid = 0.5 * (lo + std::max(lo, x_test_max));
    std::size_t best = 0;
    for (std::size_t k = 1; k < a.x.size(); ++k)
      if (std::abs(a.x[k] - mid) < std::abs(a.x[best] - mid)) best = k;
    idx.push_back(best);
  }
  return idx;
}

void spread_test(EnsembleAnalysis& a, const EnsembleOptions& opt) {
  if (a.members < 2) {
    a.note = "fewer than 2 realizations: no between-realization spread";
    return;
  }
  if (!a.have_model) {
    a.note = "no pooled estimate of every parameter (kappa_K, I_K, mu_m, mu_I): no model to test against";
    return;
  }
  for (bool top : {false, true})
    for (std::size_t k : test_depths(a, opt, top)) {
      std::vector<double> samples;
      for (const auto& row : a.S) samples.push_back(row[k]);
      if (a.model_S.S_sd[k] > 0)
        (top ? a.top_tests : a.tests).push_back(depth_test(a.x[k], samples, a.model_S.S_mean[k], a.model_S.S_sd[k]));
    }
  if (a.tests.empty()) {
    a.note = "the model's Var S is 0 at every test depth";
    return;
  }
  a.tested = true;
  for (const auto& t : a.tests) a.min_p = std::min({a.min_p, t.z_p, t.chi2_p});
  a.consistent = a.min_p >= opt.alpha / (2.0 * double(a.tests.size()));
}

}  // namespace

EnsembleAnalysis analyse_ensemble(const std::vector<EnsembleMember>& members, const std::vector<std::string>& parameters,
                                  const EnsembleOptions& opt) {
  opt.validate();
  validate_members(members, parameters);
  EnsembleAnalysis a;
  a.members = int(members.size());
  for (const EnsembleMember& m : members) {
    a.estimated += m.estimated ? 1 : 0;
    a.flagged += m.estimated && !m.flagged.empty() ? 1 : 0;
  }
  a.pooled = pool_members(members, parameters);
  const double kappa_K = pooled_mean(a, "kappa_K"), I_K = pooled_mean(a, "I_K"), mu_m = pooled_mean(a, "mu_m"),
               mu_I = pooled_mean(a, "mu_I");
  a.have_model = std::isfinite(kappa_K) && kappa_K > 0 && std::isfinite(I_K) && I_K >= 0 && std::isfinite(mu_m) &&
                 mu_m > 0 && std::isfinite(mu_I) && mu_I >= 0;
  stress_functions(a, members, opt);
  const std::string window_note = window_functions(a, members, opt);
  spread_test(a, opt);
  if (!window_note.empty()) a.note += (a.note.empty() ? "" : "; ") + window_note;
  return a;
}

}  // namespace janssen::estimation
