#pragma once
// Step 2: maximum likelihood for the gamma distribution,
//   f(y; k, lambda) = lambda^k y^(k-1) exp(-lambda y) / Gamma(k),  shape k > 0, rate lambda > 0,
// with standard errors from the observed information (the inverse of minus the Hessian of the
// log-likelihood at the maximum).
//
// Zeros: a window average K_h is exactly 0 when no contact force acts in it (small h). Such values
// are treated as LEFT-CENSORED at a detection limit d: each contributes log P(k, lambda d) (the
// regularized lower incomplete gamma function, the probability of a value below d) instead of a
// density. They are neither dropped nor shifted. Without zeros (and with the default d) this is the
// ordinary gamma MLE.
//   Uncensored: lambda = k / mean, and k solves log k - digamma(k) = s, s = log(mean) - mean(log y),
//   by Newton's method from Minka's start k0 = (3 - s + sqrt((s - 3)^2 + 24 s)) / (12 s),
//   safeguarded by bisection.
//   Censored: two-dimensional Newton on (log k, log lambda) with backtracking, from the uncensored
//   fit of the values above d; log P and its first and second derivatives in k and lambda d come
//   from the series P(k, z) = z^k e^-z sum_n z^n / Gamma(k + n + 1) (all terms positive).
#include <cstddef>
#include <vector>

namespace janssen::estimation {

struct GammaMleOptions {
  // Detection limit d: values < d are left-censored. 0 (the default) means d = the smallest
  // positive value, so only exact zeros are censored.
  double detection_limit = 0.0;
  int max_iterations = 200;      // Newton iterations (convergence takes fewer than 10 in practice)
  double tolerance = 1e-14;      // relative change of k and lambda that stops Newton

  // Throws std::invalid_argument naming the field: detection_limit finite >= 0,
  // max_iterations >= 1, tolerance in (0, 1e-3].
  void validate() const;
};

struct GammaFit {
  double shape = 0;           // k
  double rate = 0;            // lambda
  double shape_se = 0;        // sqrt of the diagonal of the inverse observed information
  double rate_se = 0;
  double shape_rate_cov = 0;  // off-diagonal of that inverse
  double log_likelihood = 0;
  double detection_limit = 0; // d actually used (0 when nothing is censored)
  std::size_t n = 0;          // all values
  std::size_t n_censored = 0; // values < d
  int iterations = 0;

  double mean() const { return shape / rate; }
};

// Throws std::invalid_argument (naming the argument and the index) for fewer than 2 values, a
// negative or non-finite value, fewer than 2 distinct positive values ("all values equal"), or a
// detection limit above the largest value; EstimationError("newton_max_iterations") when Newton
// does not converge.
GammaFit fit_gamma(const std::vector<double>& values, const GammaMleOptions& options = {});

// Log-likelihood of (k, lambda) for the data with the censoring of `fit_gamma` at limit d
// (d = 0: no censoring; then every value must be > 0).
double gamma_log_likelihood(const std::vector<double>& values, double shape, double rate,
                            double detection_limit);

// log P(k, z) and its derivatives, from the positive series above (z > 0, k > 0).
struct LogGammaP {
  double value, d_shape, d_z, d_shape_shape, d_shape_z, d_z_z;
};
LogGammaP log_gamma_p(double shape, double z);

}  // namespace janssen::estimation
