#pragma once
// A verdict on the Janssen fit: does the model describe the profile S(x)?
//
// Under the model S is Markov with E[S_j | S_{j-1}] = S_{j-1} e^{-dx/alpha} + alpha (1 - e^{-dx/alpha})
// (janssen_fit.hpp), so the innovations eps_j = S_j - E[S_j | S_{j-1}] are uncorrelated with mean 0
// and variance v_j = V(x_j) - e^{-2 dx/alpha} V(x_{j-1}) (V = Var S, moments.hpp: this is the
// Cholesky whitening of Cov[S(x), S(y)] = e^{-|y-x|/alpha} V(min)). Over the K fitted sections the
// whitened innovations e_j = eps_j / sqrt(v_j) give the Kolmogorov-type cusum statistic
//   T = max_m |sum_{j <= m} e_j| / (s sqrt(K)),   s = sample sd of the e_j,
// which is large when the innovations drift one way (S still rising at the bottom, a linear trend,
// a curve of another shape) and is free of the variance scale (an error in the estimated
// intensities cancels). Its law under the model, with alpha fitted to the same data and the
// innovations skewed, is calibrated by a parametric bootstrap: B profiles S* simulated from the
// fitted model at the data's depths (exact cell update of synthetic.hpp, cells <= `cell`), alpha
// refitted to each, T* with the refitted alpha; p = (1 + #{T* >= T}) / (B + 1), uniform under the
// model (tested). Verdict "rejected" when p <= level (false-alarm rate level when (B + 1) level is
// an integer). Its power against a trend c x added to S is in docs/estimation.md; a small trend
// is mimicked by a larger alpha.
#include <cstdint>
#include <functional>
#include <string>

#include "janssen/estimation/data.hpp"
#include "janssen/estimation/janssen_fit.hpp"
#include "janssen/noise_parameters.hpp"

namespace janssen::estimation {

struct FitVerdictOptions {
  int bootstrap_samples = 199;     // B; 0: no verdict (not tested); p-values in steps of 1 / (B + 1)
  std::uint64_t seed = 20260614;   // seed of the bootstrap's std::mt19937_64
  double level = 0.01;             // rejected when p <= level
  double cell = 0.01;              // cell length of the simulated profiles (units of R)
  // Throws std::invalid_argument naming the field: bootstrap_samples 0 or >= 19, level in (0, 1),
  // cell finite > 0.
  void validate() const;
};

struct FitVerdict {
  bool tested = false;
  double statistic = 0;
  double p_value = 0;
  int bootstrap_samples = 0;       // replicates used (a replicate whose refit fails is left out)
  std::string verdict = "not tested";  // "consistent", "rejected", "runaway" (procedure.hpp) or "not tested"
  std::string reason;
};

// T of the sections in [x_begin, x_end] at alpha with the variance of p (p.P1() should be 1/alpha).
// Throws std::invalid_argument for fewer than 3 sections in the range.
double janssen_cusum_statistic(const CrossSections& sections, double x_begin, double x_end, double alpha,
                               const NoiseParameters& p);

// The verdict for `fit` (fitted with fit_options and weight) at the wall estimates kappa_K, I_K, mu_I.
FitVerdict janssen_fit_verdict(const CrossSections& sections, const JanssenFit& fit, const JanssenFitOptions& fit_options,
                               const std::function<double(double)>& weight, double kappa_K, double I_K, double mu_I,
                               const FitVerdictOptions& options = {});

}  // namespace janssen::estimation
