#pragma once
// Pooled estimation of an ensemble of fillings (docs/ensemble.md): plain arrays in, statistics out,
// no files. `janssen ensemble` reads the realizations and writes these results; a user can call the
// same functions on their own ensembles.
//
// Per parameter theta over the n realizations that gave it, with values theta_i and reported
// standard errors se_i (pool_estimates):
//   pooled mean  m = (1/n) sum theta_i,  between-realization sd  s = sqrt(sum (theta_i - m)^2 / (n - 1)),
//   SE of m = s / sqrt(n),  rms within SE = sqrt(mean se_i^2);
//   Cochran's Q = sum w_i (theta_i - m_w)^2, w_i = 1/se_i^2, m_w = sum w_i theta_i / sum w_i,
//   Q ~ chi2(n - 1) when every realization estimates the same theta with its reported se
//   (p = P(chi2 >= Q)).
//
// Consistency of S(x) across realizations with the model at the pooled estimates (depth_test,
// spread_test): at each test depth x_k with the n values S_i(x_k), their mean S and variance s^2,
// and the model's E S(x_k), Var S(x_k):
//   z_k = (S - E S) / sqrt(Var S / n)        ~ N(0, 1),        two-sided p;
//   T_k = (n - 1) s^2 / Var S                ~ chi2(n - 1),    two-sided p = 2 min(F(T), 1 - F(T))
// (exact for normal S; S is gamma-like near the top, so approximate there). The 2K tests are
// combined by Bonferroni: the spread is called inconsistent when some p < alpha / (2K), which has
// false-alarm rate <= alpha under the model whatever the correlation between depths.
#include <string>
#include <vector>

#include "janssen/estimation/data.hpp"
#include "janssen/estimation/moving_average.hpp"
#include "janssen/estimation/predictions.hpp"

namespace janssen::estimation {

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

// S at x from the piecewise-linear interpolation of the sections (the first / last S outside them).
double stress_at(const CrossSections& sections, double x);

struct EnsembleOptions {
  double h = 0.5;               // window of the K S and K functions (units of R)
  double step_fraction = 0.05;  // window starts every step_fraction h
  double grid = 0.05;           // depth step of the S(x) functions (units of R)
  double alpha = 0.05;          // false-alarm rate of the consistency test (Bonferroni family)
  // Test depths are the integers x > top_layer with x <= (deepest common section) - bottom_layer:
  // below the hydrostatic top layer and above the floor's boundary layer, which the estimation also
  // leaves out (Options::top_layer, JanssenFitOptions::bottom_layer, same defaults). The top layer
  // is tested separately (x = top_layer / 2 and the integers <= top_layer), outside the verdict.
  double top_layer = 1.0;
  double bottom_layer = 2.0;
  void validate() const;        // std::invalid_argument naming the field
};

// One realization: its label (for notes), its estimates and the data they came from.
struct EnsembleMember {
  std::string label;
  bool estimated = false;          // false: left out of the pooled estimates, kept in the S(x) functions
  std::string flagged;             // non-empty (why): the model does not describe this member (e.g. the
                                   // Janssen fit verdict "rejected" or "runaway"): left out of the
                                   // pooled estimates, kept in the S(x) functions
  std::vector<double> value, se;   // one entry per name of `parameters` (NaN: not available)
  WallContacts wall;               // as measured (not validated: moving_averages may refuse them)
  CrossSections sections;          // at least one section
};

// The mean and sd over the members of a function sampled on a common grid.
struct EnsembleFunction {
  std::vector<double> mean, sd;    // one entry per grid point (sd NaN for one member)
};

struct EnsembleWindows {
  double h = 0;
  std::vector<double> x_begin;            // common window starts
  std::vector<std::size_t> members;       // member index of each series
  std::vector<WindowSeries> series;       // moving_averages of those members
  EnsembleFunction KS, K;                 // normal wall stress (WindowSeries::normal) and K_h
  Predictions model;                      // at max(x_begin, 1e-12), empty without a model
};

struct EnsembleAnalysis {
  int members = 0, estimated = 0;
  int flagged = 0;                        // estimated members left out of the pooling as flagged
  std::vector<PooledEstimate> pooled;     // one per name of `parameters`
  bool have_model = false;                // pooled kappa_K, I_K, mu_m, mu_I all usable
  double x_lo = 0, x_hi = 0;              // common depth range of the sections
  std::vector<double> x;                  // S grid: multiples of options.grid in [max(x_lo, grid), x_hi]
  std::vector<std::vector<double>> S;     // [member][grid point]
  EnsembleFunction S_function;
  Predictions model_S;                    // at the pooled estimates, empty without a model
  EnsembleWindows windows;
  std::vector<DepthTest> tests;
  std::vector<DepthTest> top_tests;       // in the top layer: reported, not part of the verdict
  bool tested = false;        // false: fewer than 2 realizations or no model (see note)
  bool consistent = false;    // every test p >= alpha / (2K)
  double min_p = 1;
  std::string note;
};

// parameters: the names of EnsembleMember::value; kappa_K, I_K, mu_m and mu_I must be among them
// for the model functions and the test. Throws std::invalid_argument for no member, a member
// without sections or with value/se sizes other than parameters.size(), or invalid options.
EnsembleAnalysis analyse_ensemble(const std::vector<EnsembleMember>& members,
                                  const std::vector<std::string>& parameters, const EnsembleOptions& options = {});

}  // namespace janssen::estimation
