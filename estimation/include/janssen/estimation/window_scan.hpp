#pragma once
// Step 3: the window scan. For each h of a grid, the non-overlapping window averages K_h of step 1
// (independent under the white-noise model, which the likelihood and its standard errors need) are
// fitted by the gamma MLE of step 2, giving k(h), lambda(h) and
//   kappa_K(h) = k / lambda,      I_K(h) = h k / lambda^2
// (K_h ~ Gamma(shape h kappa_K^2 / I_K, rate h kappa_K / I_K) when K is gamma white noise), with
// standard errors by the delta method from the observed information, and the friction-intensity
// ratio of step 5 over the same windows, with a delete-a-group jackknife standard error (at most 50
// groups of consecutive windows):
//   gamma_intensities (default): mu_I(h) = sqrt(I_G(h) / I_K(h)), both intensities from the gamma MLE
//     (I_G(h) = h k_G / lambda_G^2 of the shear factors G_h): the model's own relation I = mu_I^2 I_K;
//   sd_ratio (the paper's wording): mu_I(h) = sd(G_h) / sd(K_h), sample standard deviations.
// Both estimate the same quantity. On synthetic data the sd ratio's intervals under-cover (the
// sample sd of a skewed law and its jackknife error are correlated), the MLE ratio's hold their
// level (coverage in docs/estimation.md), hence the default. gamma_intensities needs
// G_h >= 0 in every window (shear holding the material up); sd_ratio accepts any sign.
//
// Plateau: the averages of kappa_K(h), I_K(h), mu_I(h) over the grid points h in [h_lo, h_hi].
// The values at different h come from the same data and are strongly correlated, so their
// uncertainty comes from a delete-one-block jackknife: the depth range is cut into B contiguous
// blocks, each window belongs to the block holding its centre, and the whole plateau average is
// recomputed with each block left out. The jackknife runs on the log of each quantity (all are
// positive with right-skewed sampling laws); se = value x jackknife se of the log, and the interval
// is value x exp(-/+ t se_log) with the Student-t quantile t at B - 1 degrees of freedom.
#include <array>
#include <string>
#include <vector>

#include "janssen/estimation/data.hpp"
#include "janssen/estimation/gamma_mle.hpp"
#include "janssen/estimation/moving_average.hpp"

namespace janssen::estimation {

// automatic (default): gamma_intensities when every wall contact's shear force is >= 0 (then every
// G_h >= 0), sd_ratio otherwise (real fillings have contacts, mostly near the top, whose shear pushes
// the material down). The method used is reported (ScanRow::mu_I_method, Plateau::mu_I_method).
enum class FrictionRatioMethod { automatic, gamma_intensities, sd_ratio };

const char* to_string(FrictionRatioMethod m);

struct ScanOptions;
// The method `options.friction_ratio` resolves to for these contacts (never automatic).
FrictionRatioMethod resolve_friction_ratio(FrictionRatioMethod requested, const WallContacts& wall);

struct ScanOptions {
  // Window lengths h (x units). Default 0.1, 0.2, ..., 1.0: the paper's range, from windows holding a
  // few contacts to windows so long that few independent averages are left.
  std::vector<double> h_grid = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0};
  // Plateau range [plateau_lo, plateau_hi]: 0.3 to 0.7, where the paper found kappa_K(h), I_K(h) level.
  double plateau_lo = 0.3;
  double plateau_hi = 0.7;
  // Jackknife blocks B. 0 (default): automatic, B = floor(depth range / h_block) clamped to [3, 20],
  // h_block the longest plateau h, so that every block holds at least one window of every plateau h
  // (shorter blocks leave the jackknife with fewer effective degrees of freedom than B - 1 and its
  // intervals under-cover, docs/estimation.md), and at most 20 blocks, long
  // against the windows. A fixed B >= 3 is used as given.
  int jackknife_blocks = 0;
  // Depth range of the windows (negative: first / last cross-section), see MovingAverageOptions.
  double x_begin = -1.0;
  double x_end = -1.0;
  GammaMleOptions mle;
  FrictionRatioMethod friction_ratio = FrictionRatioMethod::automatic;

  // Throws std::invalid_argument naming the field: h_grid non-empty, finite > 0, strictly increasing;
  // 0 < plateau_lo <= plateau_hi with at least one grid point in the range; jackknife_blocks 0 or >= 3.
  void validate() const;
};

struct ScanRow {
  double h = 0;
  std::size_t windows = 0;
  std::size_t zeros = 0;   // windows with K_h == 0 (left-censored in the MLE)
  bool ok = false;         // false: the MLE of K_h failed for this h (see message); the numbers are 0
  bool mu_I_ok = false;    // false: mu_I could not be estimated at this h (see message)
  FrictionRatioMethod mu_I_method = FrictionRatioMethod::sd_ratio;
  std::string message;
  GammaFit fit;            // k = fit.shape, lambda(h) = fit.rate
  Estimate kappa_K, I_K, mu_I;  // normal-quantile intervals
};

struct Plateau {
  double h_lo = 0, h_hi = 0;
  std::vector<double> h_used;    // grid points averaged
  int blocks = 0;                // B used
  double block_x0 = 0, block_x1 = 0;  // the blocks cut [block_x0, block_x1] into B equal parts
  // log (kappa_K, I_K, mu_I) of the plateau average without block b, b = 0 ... B-1 (for joint
  // covariances with other statistics of the same blocks, procedure.hpp).
  std::vector<std::array<double, 3>> replicate_logs;
  Estimate kappa_K, I_K, mu_I;   // log-scale t_{B-1} intervals
  FrictionRatioMethod mu_I_method = FrictionRatioMethod::sd_ratio;
  double cov[3][3] = {};         // covariance of (kappa_K, I_K, mu_I): v_i v_j x jackknife cov of the logs
  // Mean of the plateau h's mean G windows (the moment estimate of kappa = kappa_K mu_m, E G_h = kappa);
  // the shear law of the interval bootstrap's second world (procedure.hpp).
  double G_mean = 0;
};

// The block holding depth x: floor((x - block_x0) / (block_x1 - block_x0) B), clamped to [0, B - 1].
int jackknife_block(const Plateau& p, double x);

// One row per grid point. A failing MLE marks its row (ok = false) instead of throwing.
// Throws std::invalid_argument for invalid data or options.
std::vector<ScanRow> window_scan(const WallContacts& wall, const CrossSections& sections,
                                 const ScanOptions& options = {});

// The plateau estimate and its jackknife uncertainty. Throws EstimationError("plateau_fit_failed")
// when the MLE fails for a plateau h on the full data or on a jackknife subsample, and
// std::invalid_argument for invalid data or options.
Plateau plateau_estimate(const WallContacts& wall, const CrossSections& sections, const ScanOptions& options = {});

// Step 5, first half: mu_I = sd(G) / sd(K), sample standard deviations (n - 1) of paired values.
// Throws std::invalid_argument for unequal lengths, fewer than 2 pairs or sd(K) == 0.
double friction_intensity_ratio(const std::vector<double>& G, const std::vector<double>& K);

// mu_I = sqrt(I_G / I_K) with I = h k / lambda^2 from fit_gamma of G and of K (window length h).
// Throws as fit_gamma (e.g. for a negative G) and std::invalid_argument for unequal lengths.
double friction_intensity_ratio_mle(const std::vector<double>& G, const std::vector<double>& K,
                                    const GammaMleOptions& mle = {});

}  // namespace janssen::estimation
