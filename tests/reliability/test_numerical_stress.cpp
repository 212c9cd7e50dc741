// Numerical stress of the closed forms: 10^6 random points over the whole tested domain
// (lambda log-uniform in [1e-3, 1e7], 1 point in 16 at lambda = inf; kappa in [0.05, 5];
// x in [1e-6, 1e3]; lag dx in [0, 10]; window h in [1e-6, 1e2], all log-uniform but dx), and the
// properties of the foundation issue at each point, with rounding allowances in machine epsilons
// (eps = 2.2e-16):
//   E S(x) finite, 0 < E S(x) <= x (1 + 4 eps)
//   Var S(x) finite >= 0, and Var S(x + dx) >= Var S(x) (1 - 8 eps)      (non-decreasing)
//   0 <= Cov[S(x), S(x + dx)] <= sqrt(Var S(x) Var S(x + dx)) (1 + 8 eps) (Cauchy-Schwarz)
//   window mean finite in [0, 1 + 4 eps] (E[G S] = 1 - exp(-P1 x) <= 1), window variance finite >= 0
// The points come from std::mt19937_64 with a fixed seed, so a failure reproduces exactly.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <sstream>
#include <string>

#include "janssen/moments.hpp"

using janssen::NoiseParameters;

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kInf = std::numeric_limits<double>::infinity();

double log_uniform(std::mt19937_64& g, double lo, double hi) {
  return lo * std::pow(hi / lo, std::uniform_real_distribution<double>(0, 1)(g));
}

}  // namespace

TEST_CASE("stress: the closed forms at 10^6 random points are finite, nonnegative and obey their bounds",
          "[janssen]") {
  std::mt19937_64 gen(20261213);
  constexpr long kPoints = 1000000;
  long violations = 0;
  std::string first;
  for (long k = 0; k < kPoints; ++k) {
    const double lambda = gen() % 16 == 0 ? kInf : log_uniform(gen, 1e-3, 1e7);
    const double kappa = log_uniform(gen, 0.05, 5);
    const double x = log_uniform(gen, 1e-6, 1e3);
    const double dx = std::uniform_real_distribution<double>(0, 10)(gen);
    const double h = log_uniform(gen, 1e-6, 1e2);
    const NoiseParameters p = NoiseParameters::from_kappa_lambda(kappa, lambda);
    const double m = janssen::mean(p, x), v = janssen::variance(p, x), v2 = janssen::variance(p, x + dx);
    const double c = janssen::covariance_lag(p, x, dx);
    const double wm = janssen::window_mean(p, x, h), wv = janssen::window_variance(p, x, h);
    const char* broken = nullptr;
    if (!(std::isfinite(m) && m > 0 && m <= x * (1 + 4 * kEps))) broken = "0 < E S(x) <= x";
    else if (!(std::isfinite(v) && v >= 0)) broken = "Var S(x) finite >= 0";
    else if (!(std::isfinite(v2) && v2 >= v * (1 - 8 * kEps))) broken = "Var S non-decreasing";
    else if (!(std::isfinite(c) && c >= 0 && c <= std::sqrt(v * v2) * (1 + 8 * kEps))) broken = "0 <= Cov <= sqrt(V V')";
    else if (!(std::isfinite(wm) && wm >= 0 && wm <= 1 + 4 * kEps)) broken = "0 <= window mean <= 1";
    else if (!(std::isfinite(wv) && wv >= 0)) broken = "window variance finite >= 0";
    if (broken) {
      if (violations++ == 0) {
        std::ostringstream os;
        os.precision(17);
        os << broken << " at lambda " << lambda << " kappa " << kappa << " x " << x << " dx " << dx << " h " << h
           << ": mean " << m << " var " << v << " var(x+dx) " << v2 << " cov " << c << " window mean " << wm
           << " window var " << wv;
        first = os.str();
      }
    }
  }
  INFO("first violation: " << first);
  CHECK(violations == 0);
}
