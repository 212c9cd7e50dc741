#include "janssen/estimation/gamma_mle.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <boost/math/special_functions/digamma.hpp>
#include <boost/math/special_functions/gamma.hpp>
#include <boost/math/special_functions/trigamma.hpp>

#include "janssen/check.hpp"
#include "janssen/estimation/data.hpp"

namespace janssen::estimation {

void GammaMleOptions::validate() const {
  const char* fn = "janssen::estimation::GammaMleOptions::validate";
  check::nonnegative(fn, "detection_limit", detection_limit);
  if (max_iterations < 1) check::fail(fn, "max_iterations", max_iterations, "an integer >= 1");
  if (!(tolerance > 0 && tolerance <= 1e-3)) check::fail(fn, "tolerance", tolerance, "a value in (0, 1e-3]");
}

LogGammaP log_gamma_p(double a, double z) {
  const char* fn = "janssen::estimation::log_gamma_p";
  check::positive(fn, "shape", a);
  check::positive(fn, "z", z);
  // Far in the upper tail P = 1 - Q with Q < 1e-40: log P and its derivatives are O(Q (1 + log z)^2),
  // zero in double precision, and the series below would need more than z terms.
  if (z > a + 1 && boost::math::gamma_q(a, z) < 1e-40) return LogGammaP{0, 0, 0, 0, 0, 0};
  // t_n = z^n / Gamma(a + n + 1), scaled by 1/t_0; weights w_n = t_n / sum t.
  // psi_n = digamma(a + n + 1), psi1_n = trigamma(a + n + 1) by upward recurrence.
  long double sum = 0, s_n = 0, s_nn = 0, s_psi = 0, s_psi2 = 0, s_psi1 = 0, s_npsi = 0;
  long double t = 1;
  double psi = boost::math::digamma(a + 1), psi1 = boost::math::trigamma(a + 1);
  const int max_terms = 1000000;
  int n = 0;
  for (;; ++n) {
    if (n >= max_terms)
      throw EstimationError("series_max_terms", std::string(fn) + ": series for P(k, z) did not converge at z = " +
                                                    check::format_value(z));
    const long double dn = n;
    sum += t;
    s_n += t * dn;
    s_nn += t * dn * dn;
    s_psi += t * psi;
    s_psi2 += t * psi * psi;
    s_psi1 += t * psi1;
    s_npsi += t * dn * psi;
    const double x = a + n + 1;
    if (n > z && t < 1e-20L * sum) break;
    t *= z / x;
    psi += 1 / x;
    psi1 -= 1 / (x * x);
  }
  const double En = static_cast<double>(s_n / sum), Enn = static_cast<double>(s_nn / sum);
  const double Ep = static_cast<double>(s_psi / sum), Ep2 = static_cast<double>(s_psi2 / sum);
  const double Ep1 = static_cast<double>(s_psi1 / sum), Enp = static_cast<double>(s_npsi / sum);
  LogGammaP r{};
  r.value = a * std::log(z) - z - std::lgamma(a + 1) + static_cast<double>(std::log(sum));
  r.d_shape = std::log(z) - Ep;
  r.d_z = a / z - 1 + En / z;
  r.d_shape_shape = (Ep2 - Ep * Ep) - Ep1;
  r.d_shape_z = (1 - (Enp - En * Ep)) / z;
  r.d_z_z = (-a + (Enn - En * En) - En) / (z * z);
  return r;
}

namespace {

constexpr const char* kFit = "janssen::estimation::fit_gamma";

struct Sums {
  std::size_t n1 = 0, n0 = 0;  // observed, censored
  long double sum_y = 0, sum_log_y = 0;
};

Sums sums_of(const std::vector<double>& v, double d) {
  Sums s;
  for (double y : v) {
    if (d > 0 && y < d) {
      ++s.n0;
    } else {
      ++s.n1;
      s.sum_y += y;
      s.sum_log_y += std::log(static_cast<long double>(y));
    }
  }
  return s;
}

// Uncensored gamma MLE of the values >= d (all values when d == 0): Newton on
// f(k) = log k - digamma(k) - s from Minka's start, with a bisection safeguard.
void fit_uncensored(const std::vector<double>& v, double d, const GammaMleOptions& o, double& k, double& rate,
                    int& iterations) {
  long double sum = 0;
  std::size_t n = 0;
  for (double y : v)
    if (!(d > 0 && y < d)) { sum += y; ++n; }
  const long double mean = sum / n;
  long double acc = 0;  // s = -mean log(y / mean), via log1p for accuracy when y is near the mean
  for (double y : v)
    if (!(d > 0 && y < d)) acc += std::log1p(static_cast<long double>(y) / mean - 1);
  const double s = static_cast<double>(-acc / n);
  if (!(s > 0))
    throw EstimationError("degenerate_sample", std::string(kFit) + ": log(mean) - mean(log y) = " +
                                                   check::format_value(s) + " <= 0 (values numerically equal)");
  k = (3 - s + std::sqrt((s - 3) * (s - 3) + 24 * s)) / (12 * s);
  auto f = [s](double kk) { return std::log(kk) - boost::math::digamma(kk) - s; };
  // f is decreasing: bracket [lo, hi] with f(lo) > 0 > f(hi).
  double lo = k, hi = k;
  while (f(lo) <= 0) lo /= 2;
  while (f(hi) >= 0) hi *= 2;
  iterations = 0;
  for (;;) {
    if (++iterations > o.max_iterations)
      throw EstimationError("newton_max_iterations", std::string(kFit) + ": Newton for the shape did not converge");
    const double fk = f(k);
    if (fk > 0) lo = k; else if (fk < 0) hi = k;
    const double dfk = 1 / k - boost::math::trigamma(k);
    double next = k - fk / dfk;
    if (!(next > lo && next < hi)) next = std::sqrt(lo * hi);
    const double change = std::abs(next - k);
    k = next;
    if (change <= o.tolerance * k || fk == 0) break;
  }
  rate = static_cast<double>(k / mean);
}

struct Derivs {
  double l, gk, gr, hkk, hkr, hrr;
};

Derivs derivs(const Sums& s, double k, double r, double d) {
  const double n1 = static_cast<double>(s.n1), n0 = static_cast<double>(s.n0);
  const double sy = static_cast<double>(s.sum_y), sly = static_cast<double>(s.sum_log_y);
  Derivs g{};
  g.l = n1 * (k * std::log(r) - std::lgamma(k)) + (k - 1) * sly - r * sy;
  g.gk = n1 * (std::log(r) - boost::math::digamma(k)) + sly;
  g.gr = n1 * k / r - sy;
  g.hkk = -n1 * boost::math::trigamma(k);
  g.hkr = n1 / r;
  g.hrr = -n1 * k / (r * r);
  if (s.n0 > 0) {
    const LogGammaP p = log_gamma_p(k, r * d);
    g.l += n0 * p.value;
    g.gk += n0 * p.d_shape;
    g.gr += n0 * d * p.d_z;
    g.hkk += n0 * p.d_shape_shape;
    g.hkr += n0 * d * p.d_shape_z;
    g.hrr += n0 * d * d * p.d_z_z;
  }
  return g;
}

}  // namespace

double gamma_log_likelihood(const std::vector<double>& values, double shape, double rate, double detection_limit) {
  const char* fn = "janssen::estimation::gamma_log_likelihood";
  check::positive(fn, "shape", shape);
  check::positive(fn, "rate", rate);
  check::nonnegative(fn, "detection_limit", detection_limit);
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double y = values[i];
    if (!(std::isfinite(y) && y >= 0) || (detection_limit == 0 && y == 0))
      throw std::invalid_argument(std::string(fn) + ": argument values[" + std::to_string(i) + "] = " +
                                  check::format_value(y) +
                                  " is invalid: expected a finite value >= 0 (> 0 when detection_limit = 0)");
  }
  const Sums s = sums_of(values, detection_limit);
  return derivs(s, shape, rate, detection_limit).l;
}

// Over 80 lines: the checks, the safeguarded Newton iteration and the covariance at the optimum read as one
// algorithm (docs/estimation.md).
GammaFit fit_gamma(const std::vector<double>& values, const GammaMleOptions& options) {
  options.validate();
  if (values.size() < 2)
    throw std::invalid_argument(std::string(kFit) + ": argument values has " + std::to_string(values.size()) +
                                " elements: expected at least 2");
  double min_pos = std::numeric_limits<double>::infinity(), max_pos = 0;
  std::size_t zeros = 0;
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double y = values[i];
    if (!(std::isfinite(y) && y >= 0))
      throw std::invalid_argument(std::string(kFit) + ": argument values[" + std::to_string(i) +
                                  "] = " + check::format_value(y) + " is invalid: expected a finite value >= 0");
    if (y > 0) { min_pos = std::min(min_pos, y); max_pos = std::max(max_pos, y); } else { ++zeros; }
  }
  if (!(max_pos > min_pos))
    throw std::invalid_argument(std::string(kFit) + ": argument values has fewer than 2 distinct positive values "
                                "(all values equal or zero): the gamma MLE does not exist");
  double d = options.detection_limit;
  if (d == 0 && zeros > 0) d = min_pos;
  if (d > max_pos)
    check::fail(kFit, "options.detection_limit", d, "a value <= the largest value " + check::format_value(max_pos));
  const Sums s = sums_of(values, d);
  std::size_t distinct_observed = 0;
  {
    double first = -1;
    for (double y : values)
      if (!(d > 0 && y < d)) {
        if (first < 0) first = y; else if (y != first) { distinct_observed = 2; break; }
      }
  }
  if (s.n1 < 2 || distinct_observed < 2)
    throw std::invalid_argument(std::string(kFit) + ": fewer than 2 distinct values at or above the detection limit " +
                                check::format_value(d));

  GammaFit fit;
  fit.n = values.size();
  fit.n_censored = s.n0;
  fit.detection_limit = s.n0 > 0 ? d : 0.0;
  double k = 0, r = 0;
  int it = 0;
  fit_uncensored(values, d, options, k, r, it);
  if (s.n0 > 0) {
    // Newton on u = log k, v = log r; Levenberg shift if the Hessian is not negative definite;
    // backtracking keeps the log-likelihood increasing.
    Derivs g = derivs(s, k, r, d);
    for (;;) {
      if (++it > options.max_iterations)
        throw EstimationError("newton_max_iterations", std::string(kFit) + ": censored Newton did not converge");
      const double gu = k * g.gk, gv = r * g.gr;
      double huu = k * k * g.hkk + k * g.gk, huv = k * r * g.hkr, hvv = r * r * g.hrr + r * g.gr;
      double shift = 0;
      while (!(huu - shift < 0 && (huu - shift) * (hvv - shift) - huv * huv > 0))
        shift = shift == 0 ? 1e-8 * (std::abs(huu) + std::abs(hvv)) + 1e-12 : shift * 4;
      huu -= shift;
      hvv -= shift;
      const double det = huu * hvv - huv * huv;
      double du = -(hvv * gu - huv * gv) / det, dv = -(-huv * gu + huu * gv) / det;
      double step = 1;
      Derivs trial{};
      double kt = k, rt = r;
      for (int b = 0; b < 60; ++b, step /= 2) {
        kt = k * std::exp(step * du);
        rt = r * std::exp(step * dv);
        trial = derivs(s, kt, rt, d);
        if (trial.l >= g.l - 1e-12 * std::abs(g.l)) break;
      }
      const double change = std::max(std::abs(step * du), std::abs(step * dv));
      k = kt;
      r = rt;
      g = trial;
      if (change <= options.tolerance) break;
    }
  }
  const Derivs g = derivs(s, k, r, d);
  // Observed information J = -H; covariance = J^-1.
  const double jkk = -g.hkk, jkr = -g.hkr, jrr = -g.hrr;
  const double det = jkk * jrr - jkr * jkr;
  if (!(det > 0 && jkk > 0))
    throw EstimationError("information_not_positive_definite",
                          std::string(kFit) + ": observed information is not positive definite at the maximum");
  fit.shape = k;
  fit.rate = r;
  fit.shape_se = std::sqrt(jrr / det);
  fit.rate_se = std::sqrt(jkk / det);
  fit.shape_rate_cov = -jkr / det;
  fit.log_likelihood = g.l;
  fit.iterations = it;
  return fit;
}

}  // namespace janssen::estimation
