#pragma once
// Step 4: the Janssen fit. Weighted least squares of the mean function of eq 10,
//   m(x; alpha) = alpha [1 - exp(-x / alpha)],    alpha = E S(inf) = 1 / Phi(1),
// to the cross-section stresses S(x_j) over [x_begin, x_end], minimising sum_j w_j (S_j - m(x_j))^2
// with GSL's trust-region nonlinear least squares (gsl_multifit_nlinear, Levenberg-Marquardt).
//
// Two standard errors are reported:
//  - alpha_se_lsq: GSL's covariance (J^T W J)^-1 (gsl_multifit_nlinear_covar), scaled by the
//    residual variance rss / (n - 1) for uniform weights. It treats the residuals as independent;
//    S(x) is a smooth, strongly autocorrelated curve, so this figure is far too small and is kept as
//    a fit diagnostic only.
//  - the model-based sandwich standard error (janssen_fit_model_se in predictions.hpp), which uses the
//    model's covariance Cov[S(x_i), S(x_j)] at the estimated parameters: the one the procedure reports.
//
// Deterministic comparison: the classical Janssen curve (1 - exp(-kappa x)) / kappa is the same
// function with kappa_det = 1 / alpha, so the fit also gives the classical Janssen constant
// kappa_det = 1 / alpha and the classical friction coefficient mu_det = kappa_det / kappa_K (the
// value the deterministic theory would infer; the stochastic mu_m is larger, see friction.hpp).
#include <functional>
#include <string>
#include <vector>

#include "janssen/estimation/data.hpp"

namespace janssen::estimation {

struct JanssenFitOptions {
  // Start of the fitted range (negative: the first section).
  double x_begin = -1.0;
  // Depth excluded above the deepest section: the bottom boundary layer, where the wall shear must
  // vanish and S rises above the infinitely-deep profile. Default 2.0 = one silo width 2R, the
  // range over which a wall boundary condition is felt in Janssen's theory (decay length ~ R).
  double bottom_layer = 2.0;
  int max_iterations = 200;
  double xtol = 1e-12;  // GSL test on the relative step
  double gtol = 1e-12;  // GSL test on the scaled gradient
  double ftol = 0.0;    // GSL test on the relative change of the cost

  // Throws std::invalid_argument naming the field: bottom_layer finite >= 0, max_iterations >= 1,
  // xtol, gtol in (0, 1), ftol in [0, 1).
  void validate() const;
};

struct JanssenFit {
  double alpha = 0;
  double alpha_se_lsq = 0;      // GSL covariance, independent residuals assumed (see above)
  double kappa_deterministic = 0;  // 1 / alpha
  double x_begin = 0, x_end = 0;   // range fitted
  std::size_t points = 0;
  double rss = 0;               // sum w_j (S_j - m(x_j))^2 at the optimum
  double residual_sd = 0;       // sqrt(rss / (points - 1))
  int iterations = 0;
  std::string gsl_status;       // gsl_strerror of the driver's status ("success")
  std::string stop_reason;      // which test stopped it ("small step", "small gradient", "small cost change")
};

// m(x; alpha) and dm/dalpha.
double janssen_mean(double alpha, double x);
double janssen_mean_dalpha(double alpha, double x);

// weight(x) > 0 gives w_j; an empty function means uniform weights. Throws std::invalid_argument for
// invalid sections/options, fewer than 3 sections in the range or a non-positive weight, and
// EstimationError with the GSL flag name ("GSL_EMAXITER", ...) when the driver fails.
// GSL's error handler (process-global) is switched off during the call and restored after it, so
// GSL errors come back as status codes; do not run it concurrently with code that relies on the handler.
JanssenFit fit_janssen(const CrossSections& sections, const JanssenFitOptions& options = {},
                       const std::function<double(double)>& weight = {});

// Block deletion for the joint jackknife (procedure.hpp). Under the model S is Markov with
//   E[S(x_j) | S(x_{j-1})] = S(x_{j-1}) e^{-dx/alpha} + alpha (1 - e^{-dx/alpha}),   dx = x_j - x_{j-1},
// so the innovations eps_j = S_j - E[S_j | S_{j-1}] (at the fitted alpha; x_{-1} = 0, S_{-1} = 0) are
// uncorrelated and S_i - m(x_i) = sum_{j <= i} e^{-(x_i - x_j)/alpha} eps_j. The section profile
// without block b is S_i - sum_{j <= i, block(j) = b} e^{-(x_i - x_j)/alpha} eps_j (block(j) the block
// of (x_{j-1} + x_j)/2); result[b] is alpha refitted to it with the same options and weights.
// Throws as fit_janssen.
std::vector<double> janssen_fit_block_refits(const CrossSections& sections, const JanssenFit& fit,
                                             const JanssenFitOptions& options,
                                             const std::function<double(double)>& weight,
                                             const std::function<int(double)>& block_of, int blocks);

}  // namespace janssen::estimation
