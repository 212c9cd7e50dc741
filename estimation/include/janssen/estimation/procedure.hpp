#pragma once
// Step 8: the whole section-4 procedure in one call.
//
//  1. window scan of K_h over options.scan.h_grid (window_scan.hpp), plateau estimates of kappa_K,
//     I_K, mu_I over [plateau_lo, plateau_hi] with their jackknife covariance;
//  2. Janssen fit of alpha (janssen_fit.hpp), uniform weights or 1/Var S(x) of the model (two passes);
//  3. mu_m from alpha (friction.hpp);
//  4. the model-based standard error of alpha (predictions.hpp) at the estimated parameters;
//  5. derived kappa = kappa_K mu_m, I = I_K mu_I^2, lambda = kappa / I; standard errors of mu_m and of
//     these by the delta method (central differences) from the covariance of
//     theta = (kappa_K, I_K, mu_I, alpha): the plateau's jackknife block for the first three, the
//     model-based variance for alpha, and zero between the two groups (they come from the wall forces
//     and from S respectively). Intervals on the log scale (all are positive with right-skewed
//     sampling laws): alpha x exp(-/+ 1.96 se / alpha); for mu_m, kappa, I, lambda the same with the
//     Student-t quantile at B - 1 degrees of freedom (they depend on the jackknife covariance; with
//     the normal quantile mu_m's intervals covered 92.6% in the validation, see docs/estimation.md);
//     the plateau's t intervals for kappa_K, I_K, mu_I;
//  6. goodness of fit of K_h at options.gof_h (goodness_of_fit.hpp);
//  7. predictions on a depth grid (predictions.hpp).
// Invalid data or options throw std::invalid_argument before anything is computed. A numerical
// failure in a stage is reported in the Summary (termination + message naming the stage and the
// solver flag); the stages that do not depend on it are still filled in.
#include <string>
#include <vector>

#include "janssen/estimation/data.hpp"
#include "janssen/estimation/goodness_of_fit.hpp"
#include "janssen/estimation/janssen_fit.hpp"
#include "janssen/estimation/predictions.hpp"
#include "janssen/estimation/window_scan.hpp"

namespace janssen::estimation {

enum class JanssenWeighting {
  uniform,                 // ordinary least squares (default: does not lean on the model's variance)
  inverse_model_variance,  // w = 1 / max(Var S(x), 1e-3 Var S(inf)) at a first uniform-weight estimate
};

struct Options {
  ScanOptions scan;
  JanssenFitOptions fit;
  JanssenWeighting weighting = JanssenWeighting::uniform;
  GoodnessOfFitOptions gof;
  // Window lengths of the goodness-of-fit tests: the paper's Fig 2 (0.2, 0.5, 0.8).
  std::vector<double> gof_h = {0.2, 0.5, 0.8};
  // Predictions: window length (0.5, the paper's Figs 3-7) and the number of depths, evenly spaced
  // over (0, last section - h].
  double prediction_h = 0.5;
  int prediction_points = 200;

  // Validates every sub-options struct; gof_h finite > 0; prediction_h finite > 0;
  // prediction_points >= 2. Throws std::invalid_argument naming the field.
  void validate() const;
};

enum class Termination {
  success,  // every estimate and standard error computed
  partial,  // some stage failed (see message); the others are filled in
  failure,  // the four parameters could not be estimated
};

const char* to_string(Termination t);

struct GoodnessOfFitAtH {
  double h = 0;
  bool ok = false;
  std::string message;
  GoodnessOfFit result;
};

struct Summary {
  Termination termination = Termination::failure;
  std::string message;  // "" on success; otherwise "<stage>: <error>" lines

  // The four parameters, alpha, and the derived model parameters.
  Estimate kappa_K, I_K, mu_m, mu_I, alpha, kappa, intensity, lambda;
  bool have_plateau = false, have_fit = false, have_parameters = false;
  double covariance[4][4] = {};  // theta = (kappa_K, I_K, mu_I, alpha)

  double mu_m_deterministic = 0;  // 1 / (alpha kappa_K): what classical Janssen would infer
  std::vector<ScanRow> scan;
  Plateau plateau;
  JanssenFit fit;
  std::vector<GoodnessOfFitAtH> goodness_of_fit;
  Predictions predictions;        // empty unless have_parameters

  std::string brief_report() const;  // one line
  std::string full_report() const;   // readable table of everything above
};

Summary estimate(const WallContacts& wall, const CrossSections& sections, const Options& options = {});

}  // namespace janssen::estimation
