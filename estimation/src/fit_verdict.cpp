#include "janssen/estimation/fit_verdict.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "janssen/check.hpp"
#include "janssen/estimation/friction.hpp"
#include "janssen/moments.hpp"

namespace janssen::estimation {

void FitVerdictOptions::validate() const {
  const char* fn = "janssen::estimation::FitVerdictOptions::validate";
  if (bootstrap_samples != 0 && bootstrap_samples < 19)
    check::fail(fn, "bootstrap_samples", bootstrap_samples, "0 (no verdict) or an integer >= 19");
  if (!(level > 0 && level < 1)) check::fail(fn, "level", level, "a value in (0, 1)");
  check::positive(fn, "cell", cell);
}

double janssen_cusum_statistic(const CrossSections& sections, double x_begin, double x_end, double alpha,
                               const NoiseParameters& p) {
  std::vector<double> e;
  double x0 = 0, S0 = 0, V0 = 0;
  for (std::size_t j = 0; j < sections.size(); ++j) {
    const double x = sections.x[j], S = sections.S[j];
    const double V = x > 0 ? variance(p, x) : 0.0;
    if (x >= x_begin && x <= x_end && x > x0) {
      const double decay = std::exp(-(x - x0) / alpha);
      const double eps = S - (S0 * decay - alpha * std::expm1(-(x - x0) / alpha));
      const double v = V - decay * decay * V0;
      if (v > 0) e.push_back(eps / std::sqrt(v));
    }
    x0 = x;
    S0 = S;
    V0 = V;
  }
  if (e.size() < 3)
    throw std::invalid_argument("janssen::estimation::janssen_cusum_statistic: " + std::to_string(e.size()) +
                                " innovations with positive model variance in [" + check::format_value(x_begin) + ", " +
                                check::format_value(x_end) + "]: expected at least 3");
  const double K = static_cast<double>(e.size());
  double m = 0;
  for (double v : e) m += v;
  m /= K;
  double ss = 0;
  for (double v : e) ss += (v - m) * (v - m);
  const double sd = std::sqrt(ss / (K - 1));
  double cusum = 0, worst = 0;
  for (double v : e) {
    cusum += v;
    worst = std::max(worst, std::abs(cusum));
  }
  return sd > 0 ? worst / (sd * std::sqrt(K)) : 0.0;
}

namespace {

// S at the depths of `like` simulated from the model (kappa, I) by the exact cell update.
CrossSections simulate_profile(const CrossSections& like, double kappa, double I, double cell, std::mt19937_64& rng) {
  CrossSections out;
  double x = 0, S = 0;
  for (std::size_t j = 0; j < like.size(); ++j) {
    const double dx = like.x[j] - x;
    const int n = dx > 0 ? static_cast<int>(std::ceil(dx / cell - 1e-9)) : 0;
    if (n > 0) {
      const double d = dx / n;
      std::gamma_distribution<double> Y(d * kappa * kappa / I, I / kappa);
      for (int i = 0; i < n; ++i) {
        const double y = Y(rng);
        const double f = y > 0 ? -std::expm1(-y) / y : 1.0;  // (1 - e^-y) / y
        S = S * std::exp(-y) + d * f;
      }
    }
    x = like.x[j];
    out.add(x, S);
  }
  return out;
}

}  // namespace

FitVerdict janssen_fit_verdict(const CrossSections& sections, const JanssenFit& fit, const JanssenFitOptions& fit_options,
                               const std::function<double(double)>& weight, double kappa_K, double I_K, double mu_I,
                               const FitVerdictOptions& options) {
  options.validate();
  FitVerdict v;
  if (options.bootstrap_samples == 0) {
    v.reason = "no bootstrap samples requested";
    return v;
  }
  auto model = [&](double alpha) {
    return NoiseParameters::from_paper(kappa_K, I_K, solve_mu_m(alpha, kappa_K, I_K, mu_I), mu_I);
  };
  const NoiseParameters p = model(fit.alpha);
  v.statistic = janssen_cusum_statistic(sections, fit.x_begin, fit.x_end, fit.alpha, p);
  std::mt19937_64 rng(options.seed);
  int ge = 0, used = 0;
  for (int b = 0; b < options.bootstrap_samples; ++b) {
    const CrossSections sim = simulate_profile(sections, p.kappa(), p.intensity(), options.cell, rng);
    try {
      const JanssenFit f = fit_janssen(sim, fit_options, weight);
      ge += janssen_cusum_statistic(sim, f.x_begin, f.x_end, f.alpha, model(f.alpha)) >= v.statistic;
      ++used;
    } catch (const std::exception&) {
      // a replicate whose refit fails is left out
    }
  }
  v.bootstrap_samples = used;
  v.tested = used > 0;
  v.p_value = (1.0 + ge) / (1.0 + used);
  v.verdict = !v.tested ? "not tested" : v.p_value <= options.level ? "rejected" : "consistent";
  if (v.verdict == "rejected")
    v.reason = "the whitened innovations of S(x) drift (cusum T = " + check::format_value(v.statistic) +
               ", bootstrap p = " + check::format_value(v.p_value) + " <= " + check::format_value(options.level) +
               "): the Janssen mean curve does not describe this profile";
  return v;
}

}  // namespace janssen::estimation
