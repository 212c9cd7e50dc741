#pragma once
// Pooled estimation of an ensemble of fillings (docs/ensemble.md).
//
// Per parameter theta (kappa_K, I_K, mu_m, mu_I, alpha) over the n realizations whose estimation
// gave it, with values theta_i and reported standard errors se_i:
//   pooled mean  m = (1/n) sum theta_i,  between-realization sd  s = sqrt(sum (theta_i - m)^2 / (n - 1)),
//   SE of m = s / sqrt(n),  rms within SE = sqrt(mean se_i^2);
//   Cochran's Q = sum w_i (theta_i - m_w)^2, w_i = 1/se_i^2, m_w = sum w_i theta_i / sum w_i,
//   Q ~ chi2(n - 1) when every realization estimates the same theta with its reported se
//   (p = P(chi2 >= Q)).
//
// Consistency of S(x) across realizations with the model at the pooled estimates: at each test
// depth x_k (1, 2, ... above the floor's boundary layer), with the n values S_i(x_k), their mean S and variance s^2, and the model's E S(x_k),
// Var S(x_k):
//   z_k = (S - E S) / sqrt(Var S / n)        ~ N(0, 1),        two-sided p;
//   T_k = (n - 1) s^2 / Var S                ~ chi2(n - 1),    two-sided p = 2 min(F(T), 1 - F(T))
// (exact for normal S; S is gamma-like near the top, so approximate there). The 2K tests are
// combined by Bonferroni: the spread is called inconsistent when some p < alpha / (2K), which has
// false-alarm rate <= alpha under the model whatever the correlation between depths.
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "scene.hpp"

namespace janssen::cli {

struct PooledEstimate {
  std::string name;
  int n = 0;                     // realizations with a finite value
  double mean = 0, sd = 0, se = 0;
  double rms_within_se = 0;      // sqrt(mean se_i^2) over the values with se_i > 0
  double cochran_q = 0, cochran_p = 0;  // nan when n < 2 or some se_i <= 0
};

// values/se: one entry per realization; non-finite values are skipped. Never throws.
PooledEstimate pool_estimates(const std::string& name, const std::vector<double>& values,
                              const std::vector<double>& se);

struct DepthTest {
  double x = 0;
  int n = 0;
  double mean = 0, sd = 0;                // over the realizations
  double model_mean = 0, model_sd = 0;
  double z = 0, z_p = 0;                  // mean against E S
  double chi2 = 0, chi2_p = 0;            // variance against Var S, n - 1 degrees of freedom
};

// samples: S_i(x) for one x. Throws std::invalid_argument for n < 2 or model_sd not finite > 0.
DepthTest depth_test(double x, const std::vector<double>& samples, double model_mean, double model_sd);

struct EnsembleAnalysisOptions {
  double h = 0.5;               // window of the K S and K functions (units of R)
  double step_fraction = 0.05;  // window starts every step_fraction h
  double grid = 0.05;           // depth step of the S(x) functions (units of R)
  double alpha = 0.05;          // false-alarm rate of the consistency test (Bonferroni family)
  // Test depths are x = 1, 2, ... <= (deepest common section) - bottom_layer: the floor's boundary
  // layer, which the Janssen fit also leaves out (JanssenFitOptions::bottom_layer, same default).
  double bottom_layer = 2.0;
  void validate() const;        // std::invalid_argument naming the field
};

struct EnsembleSummary {
  int realizations = 0;  // analysed (complete) realizations
  int estimated = 0;     // of those, with estimates
  std::vector<int> missing;  // indices < count without a complete realization
  std::vector<std::pair<int, std::string>> unestimated;  // complete, estimation failed: index, message
  std::vector<PooledEstimate> pooled;
  std::vector<DepthTest> tests;
  double x_lo = 0, x_hi = 0;  // common depth range of the sections
  bool tested = false;        // false: fewer than 2 realizations or no model (see note)
  bool consistent = false;    // every test p >= alpha / (2K)
  double min_p = 1;
  std::string note;
};

// Reads the complete realizations 0 ... count-1 of DIR (realization_dir), writes in DIR
//   realizations.csv  one row per realization: seed, filling scalars, estimates and their SEs
//   pooled.csv        one row per parameter (PooledEstimate)
//   functions_S.csv   x, n, mean, sd of S(x) over the realizations, model mean and sd
//   functions_windows.csv  window start and centre, K S and K: ensemble mean, sd, model mean, sd
//   profiles_S.csv, profiles_windows.csv  the same functions per realization (long format)
//   consistency.csv   the depth tests
//   ensemble.json     all of the above but the profiles (no timings: identical for any jobs/ranks)
// Throws std::runtime_error when no realization is complete.
EnsembleSummary analyse_ensemble(const std::filesystem::path& out, const Scene& base, int count,
                                 const EnsembleAnalysisOptions& options);

// DIR/ensemble.md from the summary; `figures` lists the PNG files present (empty: `figures_note`
// says why there are none).
void write_ensemble_markdown(const std::filesystem::path& out, const Scene& base, int count,
                             const EnsembleSummary& summary, const EnsembleAnalysisOptions& options,
                             const std::string& command, const std::vector<std::string>& figures,
                             const std::string& figures_note);

}  // namespace janssen::cli
