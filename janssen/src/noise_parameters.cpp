#include "janssen/noise_parameters.hpp"

#include <cmath>
#include <limits>

#include "janssen/check.hpp"

namespace janssen {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

// lambda log1p(u) in long double: no overflow of a = kappa lambda for huge lambda, no overflow of
// 1/lambda or 1/(lambda (lambda + 2)) for tiny lambda, and about 1e-19 relative accuracy.
long double lambda_log1p(long double lambda, long double u) { return lambda * std::log1p(u); }

void split(long double v, double& hi, double& lo) {
  hi = static_cast<double>(v);
  lo = static_cast<double>(v - static_cast<long double>(hi));
}
}  // namespace

NoiseParameters::NoiseParameters(double kappa, double intensity, double lambda)
    : kappa_(kappa), intensity_(intensity), lambda_(lambda), deterministic_(std::isinf(lambda)) {
  if (deterministic_) {
    shape_rate_ = kInf;
    p1_ = kappa_;
    p2_ = 2 * kappa_;
    p21_ = kappa_;
    d_ = 0;
  } else {
    shape_rate_ = kappa_ * lambda_;
    const long double k = kappa_, l = lambda_;
    split(k * lambda_log1p(l, 1 / l), p1_, p1_lo_);
    split(k * lambda_log1p(l, 2 / l), p2_, p2_lo_);
    p21_ = static_cast<double>(k * lambda_log1p(l, 1 / (l + 1)));
    d_ = static_cast<double>(k * lambda_log1p(l, 1 / (l * (l + 2))));
  }
}

NoiseParameters NoiseParameters::from_kappa_lambda(double kappa, double lambda) {
  check::positive("janssen::NoiseParameters::from_kappa_lambda", "kappa", kappa);
  check::positive_or_inf("janssen::NoiseParameters::from_kappa_lambda", "lambda", lambda);
  return NoiseParameters(kappa, std::isinf(lambda) ? 0.0 : kappa / lambda, lambda);
}

NoiseParameters NoiseParameters::from_kappa_intensity(double kappa, double intensity) {
  check::positive("janssen::NoiseParameters::from_kappa_intensity", "kappa", kappa);
  check::nonnegative("janssen::NoiseParameters::from_kappa_intensity", "intensity", intensity);
  const double lambda = intensity == 0 ? kInf : kappa / intensity;
  check::positive_or_inf("janssen::NoiseParameters::from_kappa_intensity", "kappa / intensity", lambda);
  return NoiseParameters(kappa, intensity, lambda);
}

NoiseParameters NoiseParameters::from_paper(double kappa_K, double I_K, double mu_m, double mu_I) {
  constexpr const char* fn = "janssen::NoiseParameters::from_paper";
  check::positive(fn, "kappa_K", kappa_K);
  check::nonnegative(fn, "I_K", I_K);
  check::positive(fn, "mu_m", mu_m);
  check::nonnegative(fn, "mu_I", mu_I);
  return from_kappa_intensity(kappa_K * mu_m, I_K * mu_I * mu_I);
}

double NoiseParameters::laplace_exponent(double q) const {
  check::nonnegative("janssen::NoiseParameters::laplace_exponent", "q", q);
  if (deterministic_) return kappa_ * q;
  const long double l = lambda_;
  return static_cast<double>(kappa_ * lambda_log1p(l, q / l));
}

}  // namespace janssen
