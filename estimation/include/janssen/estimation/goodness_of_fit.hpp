#pragma once
// Step 7: goodness of fit of the gamma law for the window averages K_h.
//
// Statistics, with the left-censoring of step 2 (n0 values below the detection limit d, u0 = F(d);
// without censoring n0 = 0, u0 = 0), F the fitted gamma CDF and F_n the empirical CDF (the n0
// censored values counted below d):
//   Kolmogorov-Smirnov  D   = sup_{y >= d} |F_n(y) - F(y)|
//   Anderson-Darling    A^2 = n int_{u0}^{1} (F_n - u)^2 / (u (1 - u)) du, evaluated exactly piecewise
//                       (reduces to the usual -n - (1/n) sum (2i - 1)[log u_i + log(1 - u_{n+1-i})]).
// p-values by parametric bootstrap: B samples of size n from the fitted gamma, censored at the same
// d, refitted with the same MLE; p = (1 + #{T* >= T}) / (B + 1). The parameters are estimated, so the
// textbook tables do not apply; the bootstrap accounts for that.
// Alternatives: exponential and lognormal laws fitted by maximum likelihood with the same censoring
// (lognormal: profile likelihood in sigma, nested Brent searches; exponential: Brent);
// AIC = 2 p - 2 log L (p = 2, 1, 2 for gamma, exponential, lognormal), smaller is better.
#include <cstdint>
#include <string>
#include <vector>

#include "janssen/estimation/gamma_mle.hpp"

namespace janssen::estimation {

struct GoodnessOfFitOptions {
  // Bootstrap samples B: 199 gives p-values in steps of 0.005 and a Monte Carlo standard error
  // below 0.016 at p = 0.05; raise it for a publication figure.
  int bootstrap_samples = 199;
  // Seed of the bootstrap's std::mt19937_64 (one generator per call: no global state).
  std::uint64_t seed = 20260613;
  GammaMleOptions mle;

  // Throws std::invalid_argument naming the field: bootstrap_samples >= 19.
  void validate() const;
};

struct AlternativeFit {
  std::string law;             // "gamma", "exponential", "lognormal"
  int parameters = 0;
  double parameter1 = 0;       // gamma: shape; exponential: rate; lognormal: mean of log
  double parameter2 = 0;       // gamma: rate; exponential: 0; lognormal: sd of log
  double log_likelihood = 0;
  double aic = 0;
};

struct GoodnessOfFit {
  std::size_t n = 0;
  std::size_t n_censored = 0;
  double detection_limit = 0;
  GammaFit gamma;
  double ks = 0, ks_p_value = 0;
  double ad = 0, ad_p_value = 0;
  int bootstrap_samples = 0;
  int bootstrap_failures = 0;  // bootstrap samples whose refit failed (left out of the p-values)
  AlternativeFit gamma_aic, exponential, lognormal;  // an alternative that could not be fitted has aic NaN
  std::string best_by_aic;
  std::vector<std::string> notes;  // alternatives not fitted, and why (they never fail the goodness of fit)
};

// u_sorted: F(y_i) of the observed (uncensored) values in increasing order; n_censored values lie
// below the detection limit, whose CDF value is u_censor (0 without censoring).
double ks_statistic(const std::vector<double>& u_sorted, std::size_t n_censored, double u_censor);
double ad_statistic(const std::vector<double>& u_sorted, std::size_t n_censored, double u_censor);

// Maximum likelihood of the alternatives with left-censoring at d (d = 0: none).
AlternativeFit fit_exponential(const std::vector<double>& values, double detection_limit);
AlternativeFit fit_lognormal(const std::vector<double>& values, double detection_limit);

// Fits the gamma law (fit_gamma), computes both statistics, their bootstrap p-values and the AIC
// comparison. Throws as fit_gamma for invalid values.
GoodnessOfFit goodness_of_fit(const std::vector<double>& values, const GoodnessOfFitOptions& options = {});

}  // namespace janssen::estimation
