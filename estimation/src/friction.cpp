#include "janssen/estimation/friction.hpp"

#include <cmath>
#include <cstdint>
#include <string>

#include <boost/math/tools/roots.hpp>

#include "janssen/check.hpp"
#include "janssen/estimation/data.hpp"
#include "janssen/noise_parameters.hpp"

namespace janssen::estimation {

double alpha_of(double kappa_K, double I_K, double mu_m, double mu_I) {
  return 1 / NoiseParameters::from_paper(kappa_K, I_K, mu_m, mu_I).P1();
}

double solve_mu_m(double alpha, double kappa_K, double I_K, double mu_I) {
  const char* fn = "janssen::estimation::solve_mu_m";
  check::positive(fn, "alpha", alpha);
  check::positive(fn, "kappa_K", kappa_K);
  check::nonnegative(fn, "I_K", I_K);
  check::nonnegative(fn, "mu_I", mu_I);
  const double mu_det = 1 / (alpha * kappa_K);
  // f(mu) = log(alpha(mu) / alpha): >= 0 at mu_det, decreasing.
  auto f = [&](double mu) { return std::log(alpha_of(kappa_K, I_K, mu, mu_I) / alpha); };
  const double f_lo = f(mu_det);
  if (f_lo <= 0) return mu_det;  // deterministic (I = 0): alpha = 1 / kappa exactly
  double hi = 2 * mu_det, f_hi = f(hi);
  for (int i = 0; f_hi > 0; ++i) {
    if (i > 200) throw EstimationError("toms748_no_bracket", std::string(fn) + ": no upper bracket for mu_m");
    hi *= 2;
    f_hi = f(hi);
  }
  if (f_hi == 0) return hi;
  std::uintmax_t max_iter = 200;
  const auto r = boost::math::tools::toms748_solve(f, mu_det, hi, f_lo, f_hi,
                                                   boost::math::tools::eps_tolerance<double>(52), max_iter);
  if (max_iter >= 200)
    throw EstimationError("toms748_max_iterations", std::string(fn) + ": TOMS748 did not converge");
  return 0.5 * (r.first + r.second);
}

}  // namespace janssen::estimation
