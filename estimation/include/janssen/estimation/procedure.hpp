#pragma once
// Step 8: the whole section-4 procedure in one call.
//
//  0. depth range: the window scan and the Janssen fit start at x_min (default: the first section
//     + top_layer, the hydrostatic top layer left out) and end at x_max (default: the scan at the last
//     section, the fit at the last section - fit.bottom_layer, the floor's boundary layer left out);
//  1. window scan of K_h over options.scan.h_grid (window_scan.hpp), plateau estimates of kappa_K,
//     I_K, mu_I over [plateau_lo, plateau_hi] with their delete-a-block jackknife;
//  2. Janssen fit of alpha (janssen_fit.hpp), uniform weights or 1/Var S(x) of the model (two passes);
//     a runaway fit (alpha > 10 x the deepest fitted depth: S does not saturate over the data; or S
//     above the hydrostatic line S = x on average over the fitted range) is reported with its reason
//     and mu_m, kappa, lambda are left undefined;
//  3. mu_m from alpha (friction.hpp);
//  4. the joint covariance of theta = (kappa_K, I_K, mu_I, alpha): the same delete-a-block jackknife
//     for all four, alpha refitted with each block's innovations of S removed
//     (janssen_fit_block_refits), so the correlation between the wall group and alpha (one
//     realization drives both) is kept; the model-based sandwich se of alpha (predictions.hpp) is
//     reported beside it as a diagnostic;
//  5. derived kappa = kappa_K mu_m, I = I_K mu_I^2, lambda = kappa / I and mu_m by the delta method
//     on the log scale (central differences) with that covariance; the standard errors are these
//     jackknife ones; the 95% intervals (options.intervals): bootstrap_t (default), the studentized
//     parametric bootstrap of bootstrap_intervals.hpp around the same se (the intensity's t* drawn
//     at mu_m = mean(G_h) / kappa_K: IntervalOptions::shear_world), or jackknife,
//     value x exp(-/+ t se / value) with t the Student-t quantile at B - 1 degrees of freedom; with
//     grain_scale = R / sqrt(a b) > 0 also I_K_grain = I_K R / sqrt(a b) and intensity_grain
//     (intensities per grain length instead of per half-width: comparable between silo widths);
//  6. the verdict on the Janssen fit (fit_verdict.hpp);
//  7. goodness of fit of K_h at options.gof_h (goodness_of_fit.hpp); an alternative law that cannot
//     be fitted is a note (Summary::notes), not a failure;
//  8. predictions on a depth grid (predictions.hpp).
// Invalid data or options throw std::invalid_argument before anything is computed. A numerical
// failure in a stage is reported in the Summary (termination + message naming the stage and the
// solver flag); the stages that do not depend on it are still filled in.
#include <cstdint>
#include <string>
#include <vector>

#include "janssen/estimation/data.hpp"
#include "janssen/estimation/fit_verdict.hpp"
#include "janssen/estimation/goodness_of_fit.hpp"
#include "janssen/estimation/janssen_fit.hpp"
#include "janssen/estimation/predictions.hpp"
#include "janssen/estimation/window_scan.hpp"

namespace janssen::estimation {

enum class JanssenWeighting {
  uniform,                 // ordinary least squares (default: does not lean on the model's variance)
  inverse_model_variance,  // w = 1 / max(Var S(x), 1e-3 Var S(inf)) at a first uniform-weight estimate
};

// How the 95% intervals of the eight quantities are made (the estimates and se are the same).
enum class IntervalMethod {
  jackknife,    // value x exp(-/+ t_{B-1} se / value), B the jackknife blocks
  bootstrap_t,  // studentized parametric bootstrap from the fitted model (bootstrap_intervals.hpp)
};

const char* to_string(IntervalMethod m);

struct IntervalOptions {
  IntervalMethod method = IntervalMethod::bootstrap_t;
  int bootstrap_samples = 199;     // B silos drawn (bootstrap_t); order statistics 5 and 195 at B = 199
  std::uint64_t seed = 20260615;   // replicate b draws with bootstrap_seed(seed, b)
  double cell = 0.01;              // cell length of the drawn silos (units of R)
  // The intensity's t* from a second set of B replicates (plateau only, the same seeds) drawn at
  // mu_m = mean(G_h) / kappa_K, the shear law of G's own windows, instead of mu_m from alpha.
  bool shear_world = true;
  // Throws std::invalid_argument naming the field: bootstrap_samples >= 19, cell finite > 0.
  void validate() const;
};

struct Options {
  ScanOptions scan;      // scan.x_begin, scan.x_end are set from the depth range below
  JanssenFitOptions fit; // fit.x_begin likewise; fit.bottom_layer unless x_max >= 0
  // Depth range (units of R). top_layer: left out below the first section; 1.0 by default, the
  // layer of the DEM fillings where S(x) follows the hydrostatic line (G ~ 0: the quick scene's 8
  // fillings have mean S(1) = 1.00, docs/estimation.md), outside the uniform model. x_min >= 0
  // replaces first section + top_layer, x_max >= 0 ends the scan and the fit there.
  double top_layer = 1.0;
  double x_min = -1.0;
  double x_max = -1.0;
  // R / sqrt(a b) of the filling (half-width over the grain length); 0: unknown, no *_grain estimates.
  double grain_scale = 0;
  FitVerdictOptions verdict;
  IntervalOptions intervals;
  JanssenWeighting weighting = JanssenWeighting::uniform;
  GoodnessOfFitOptions gof;
  // Window lengths of the goodness-of-fit tests: the paper's Fig 2 (0.2, 0.5, 0.8).
  std::vector<double> gof_h = {0.2, 0.5, 0.8};
  // Predictions: window length (0.5, the paper's Figs 3-7) and the number of depths, evenly spaced
  // over (0, last section - h].
  double prediction_h = 0.5;
  int prediction_points = 200;

  // Validates every sub-options struct; gof_h finite > 0; prediction_h finite > 0;
  // prediction_points >= 2; top_layer, grain_scale finite >= 0; x_min, x_max finite, x_max > x_min
  // when both >= 0. Throws std::invalid_argument naming the field.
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
  bool have_intensity = false;    // intensity (I_K mu_I^2 needs no alpha): also set for a runaway fit
  Estimate I_K_grain, intensity_grain;  // x grain_scale; have_grain when grain_scale > 0
  bool have_grain = false;
  double grain_scale = 0;
  double x_min = 0, x_max = 0;    // the depth range used by the scan (the fit: fit.x_begin, fit.x_end)
  bool runaway = false;           // the Janssen fit ran away: alpha, mu_m, kappa, lambda undefined
  std::string runaway_reason;
  FitVerdict verdict;             // "runaway" when runaway
  std::vector<std::string> notes; // what did not degrade the estimate (alternatives not fitted, ...)
  double covariance[4][4] = {};  // theta = (kappa_K, I_K, mu_I, alpha): the joint block jackknife
  double alpha_se_model = 0;      // model-based sandwich se of alpha (janssen_fit_model_se), a diagnostic
  // Interval method used: "bootstrap_t" or "jackknife" (also when the bootstrap was requested but the
  // fit ran away: the wall group and intensity keep jackknife intervals).
  IntervalMethod interval_method = IntervalMethod::jackknife;
  int interval_bootstrap_samples = 0;  // B drawn (0: jackknife)
  double interval_shear_mu_m = 0;      // mu_m of the shear world (0: not drawn)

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
