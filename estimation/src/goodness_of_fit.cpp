#include "janssen/estimation/goodness_of_fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <boost/math/distributions/gamma.hpp>
#include <boost/math/distributions/normal.hpp>
#include <boost/math/tools/minima.hpp>

#include "janssen/check.hpp"
#include "janssen/estimation/data.hpp"

namespace janssen::estimation {

void GoodnessOfFitOptions::validate() const {
  if (bootstrap_samples < 19)
    check::fail("janssen::estimation::GoodnessOfFitOptions::validate", "bootstrap_samples", bootstrap_samples,
                "an integer >= 19");
  mle.validate();
}

double ks_statistic(const std::vector<double>& u, std::size_t n0, double u0) {
  const double n = static_cast<double>(u.size() + n0);
  double D = n0 > 0 ? std::abs(static_cast<double>(n0) / n - u0) : 0.0;
  for (std::size_t i = 0; i < u.size(); ++i) {
    const double below = static_cast<double>(n0 + i) / n, above = static_cast<double>(n0 + i + 1) / n;
    D = std::max({D, u[i] - below, above - u[i]});
  }
  return D;
}

double ad_statistic(const std::vector<double>& u, std::size_t n0, double u0) {
  // On a segment where F_n = c: int (c - u)^2 / (u (1 - u)) du = [c^2 log u - (1 - c)^2 log(1 - u) - u].
  const double n = static_cast<double>(u.size() + n0);
  auto A = [](double c, double v) {
    v = std::min(std::max(v, 1e-300), 1 - 1e-16);
    return (c > 0 ? c * c * std::log(v) : 0.0) - (c < 1 ? (1 - c) * (1 - c) * std::log1p(-v) : 0.0) - v;
  };
  double sum = 0, lo = u0;
  for (std::size_t i = 0; i <= u.size(); ++i) {
    const double c = static_cast<double>(n0 + i) / n;
    const double hi = i < u.size() ? u[i] : 1.0;
    if (hi > lo) sum += A(c, hi) - A(c, lo);
    lo = std::max(lo, hi);
  }
  return n * sum;
}

namespace {

struct Split {
  std::vector<double> observed;
  std::size_t censored = 0;
};

Split split(const std::vector<double>& v, double d) {
  Split s;
  for (double y : v) {
    if (d > 0 && y < d) ++s.censored; else s.observed.push_back(y);
  }
  std::sort(s.observed.begin(), s.observed.end());
  return s;
}

struct LognormalData {
  const Split* s;
  double log_d;
};

// Minus the log-likelihood at mean log m and sd of log exp(log_sd); +inf where it is not finite.
double lognormal_nll(double m, double log_sd, const LognormalData* d) {
  const double sg = std::exp(log_sd);
  double l = 0;
  for (double y : d->s->observed) {
    const double z = (std::log(y) - m) / sg;
    l += -std::log(y) - std::log(sg) - 0.9189385332046728 - 0.5 * z * z;
  }
  if (d->s->censored > 0) {
    const double z = (d->log_d - m) / sg;
    l += static_cast<double>(d->s->censored) * std::log(0.5 * std::erfc(-z / std::sqrt(2.0)));
  }
  return std::isfinite(l) ? -l : std::numeric_limits<double>::infinity();
}

}  // namespace

AlternativeFit fit_exponential(const std::vector<double>& values, double d) {
  const Split s = split(values, d);
  double sy = 0;
  for (double y : s.observed) sy += y;
  const double n1 = static_cast<double>(s.observed.size()), n0 = static_cast<double>(s.censored);
  if (!(n1 >= 1 && sy > 0))
    throw std::invalid_argument("janssen::estimation::fit_exponential: argument values has no positive observed value");
  auto loglik = [&](double r) { return n1 * std::log(r) - r * sy + (n0 > 0 ? n0 * std::log(-std::expm1(-r * d)) : 0.0); };
  double rate = n1 / sy;  // uncensored MLE
  if (s.censored > 0) {
    // The censored term pushes the rate up; maximise over log r in [log(rate) - 2, log(rate) + 10].
    const auto r = boost::math::tools::brent_find_minima([&](double t) { return -loglik(std::exp(t)); },
                                                         std::log(rate) - 2, std::log(rate) + 10, 50);
    rate = std::exp(r.first);
  }
  AlternativeFit f;
  f.law = "exponential";
  f.parameters = 1;
  f.parameter1 = rate;
  f.log_likelihood = loglik(rate);
  f.aic = 2 * f.parameters - 2 * f.log_likelihood;
  return f;
}

AlternativeFit fit_lognormal(const std::vector<double>& values, double d) {
  const char* fn = "janssen::estimation::fit_lognormal";
  const Split s = split(values, d);
  if (s.observed.size() < 2 || s.observed.front() <= 0 || s.observed.front() == s.observed.back())
    throw std::invalid_argument(std::string(fn) + ": argument values needs 2 distinct positive observed values");
  double m = 0, v = 0;
  for (double y : s.observed) m += std::log(y);
  m /= static_cast<double>(s.observed.size());
  for (double y : s.observed) v += (std::log(y) - m) * (std::log(y) - m);
  double sg = std::sqrt(v / static_cast<double>(s.observed.size()));
  LognormalData data{&s, d > 0 ? std::log(d) : 0.0};
  auto nll = [&data](double mean_log, double log_sd) { return lognormal_nll(mean_log, log_sd, &data); };
  if (s.censored > 0) {
    // Profile likelihood: for each log sigma the censored normal likelihood of log y is unimodal in
    // m (it is concave in (m / sigma, 1 / sigma), Olsen 1978), so nested Brent searches over
    // m in [m0 - 10 sigma0, m0 + 10 sigma0] and log sigma in [log sigma0 - 3, log sigma0 + 3] (the
    // uncensored fit of the observed values m0, sigma0: censoring moves both by well under these).
    const double m0 = m, s0 = sg;
    auto inner = [&](double log_sd) {
      return boost::math::tools::brent_find_minima([&](double mm) { return nll(mm, log_sd); }, m0 - 10 * s0, m0 + 10 * s0, 40);
    };
    const auto outer =
        boost::math::tools::brent_find_minima([&](double t) { return inner(t).second; }, std::log(s0) - 3, std::log(s0) + 3, 40);
    const auto in = inner(outer.first);
    const bool edge = std::abs(outer.first - std::log(s0)) > 3 - 1e-3 || std::abs(in.first - m0) > 10 * s0 * (1 - 1e-4);
    if (!std::isfinite(outer.second) || edge)
      throw EstimationError("lognormal_no_maximum", std::string(fn) + ": the censored lognormal likelihood has no maximum within " +
                                                        "log sigma = log sigma0 +- 3, m = m0 +- 10 sigma0 of the observed values' fit");
    sg = std::exp(outer.first);
    m = in.first;
  }
  AlternativeFit f;
  f.law = "lognormal";
  f.parameters = 2;
  f.parameter1 = m;
  f.parameter2 = sg;
  f.log_likelihood = -nll(m, std::log(sg));
  f.aic = 2 * f.parameters - 2 * f.log_likelihood;
  return f;
}

namespace {

struct Statistics {
  double ks, ad;
};

Statistics statistics_of(const std::vector<double>& values, const GammaFit& fit) {
  const boost::math::gamma_distribution<double> law(fit.shape, 1 / fit.rate);
  const Split s = split(values, fit.detection_limit);
  std::vector<double> u;
  u.reserve(s.observed.size());
  for (double y : s.observed) u.push_back(boost::math::cdf(law, y));
  const double u0 = s.censored > 0 ? boost::math::cdf(law, fit.detection_limit) : 0.0;
  return {ks_statistic(u, s.censored, u0), ad_statistic(u, s.censored, u0)};
}

}  // namespace

GoodnessOfFit goodness_of_fit(const std::vector<double>& values, const GoodnessOfFitOptions& options) {
  options.validate();
  GoodnessOfFit g;
  g.gamma = fit_gamma(values, options.mle);
  g.n = g.gamma.n;
  g.n_censored = g.gamma.n_censored;
  g.detection_limit = g.gamma.detection_limit;
  const Statistics t = statistics_of(values, g.gamma);
  g.ks = t.ks;
  g.ad = t.ad;
  // Bootstrap from the fitted law, censored at the same limit and refitted with that limit fixed.
  std::mt19937_64 rng(options.seed);
  std::gamma_distribution<double> draw(g.gamma.shape, 1 / g.gamma.rate);
  GammaMleOptions refit = options.mle;
  refit.detection_limit = g.detection_limit;
  int ks_ge = 0, ad_ge = 0, used = 0;
  std::vector<double> sample(values.size());
  for (int b = 0; b < options.bootstrap_samples; ++b) {
    for (double& y : sample) {
      y = draw(rng);
      if (g.detection_limit > 0 && y < g.detection_limit) y = 0;
    }
    try {
      const GammaFit f = fit_gamma(sample, refit);
      const Statistics tb = statistics_of(sample, f);
      ks_ge += tb.ks >= t.ks;
      ad_ge += tb.ad >= t.ad;
      ++used;
    } catch (const std::exception&) {
      ++g.bootstrap_failures;
    }
  }
  g.bootstrap_samples = used;
  g.ks_p_value = (1.0 + ks_ge) / (1.0 + used);
  g.ad_p_value = (1.0 + ad_ge) / (1.0 + used);
  g.gamma_aic.law = "gamma";
  g.gamma_aic.parameters = 2;
  g.gamma_aic.parameter1 = g.gamma.shape;
  g.gamma_aic.parameter2 = g.gamma.rate;
  g.gamma_aic.log_likelihood = g.gamma.log_likelihood;
  g.gamma_aic.aic = 4 - 2 * g.gamma.log_likelihood;
  auto alternative = [&](AlternativeFit& out, const char* law, AlternativeFit (*fit)(const std::vector<double>&, double)) {
    try {
      out = fit(values, g.detection_limit);
    } catch (const std::exception& e) {
      out = AlternativeFit{};
      out.law = law;
      out.aic = std::numeric_limits<double>::quiet_NaN();
      g.notes.push_back(std::string("the ") + law + " alternative was not fitted: " + e.what());
    }
  };
  alternative(g.exponential, "exponential", fit_exponential);
  alternative(g.lognormal, "lognormal", fit_lognormal);
  const AlternativeFit* best = &g.gamma_aic;
  if (g.exponential.aic < best->aic) best = &g.exponential;
  if (g.lognormal.aic < best->aic) best = &g.lognormal;
  g.best_by_aic = best->law;
  return g;
}

}  // namespace janssen::estimation
