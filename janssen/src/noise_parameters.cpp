#include "janssen/noise_parameters.hpp"

#include <cmath>
#include <limits>

#include "janssen/check.hpp"

namespace janssen {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}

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
    p1_ = shape_rate_ * std::log1p(1 / lambda_);
    p2_ = shape_rate_ * std::log1p(2 / lambda_);
    p21_ = shape_rate_ * std::log1p(1 / (lambda_ + 1));
    d_ = shape_rate_ * std::log1p(1 / (lambda_ * (lambda_ + 2)));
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
  return deterministic_ ? kappa_ * q : shape_rate_ * std::log1p(q / lambda_);
}

}  // namespace janssen
