#pragma once
// Step 6: predictions of the fitted model through the closed forms of janssen/moments.hpp, for
// plots like the paper's Figs 3-7 (mean and mean +- one standard deviation), and the model-based
// standard error of the Janssen fit.
//
// With the four estimates, kappa = kappa_K mu_m, I = I_K mu_I^2 (NoiseParameters::from_paper):
//   S(x):                  E S(x) = mean(p, x),            sd = sqrt(variance(p, x));
//   normal wall stress, averaged over [x, x + h): (1/h) int K S. With K = G / mu_m in mean and
//                          K's intensity I / mu_I^2 (section 3 of the paper, eqs 15-16 divided by
//                          mu_m and mu_I^2):  mean = window_mean(p, x, h) / mu_m,
//                          sd = sqrt(window_variance(p, x, h)) / mu_I;
//   K averaged over a window h: mean kappa_K, sd sqrt(I_K / h) (gamma white noise);
//   mu(x): the model has only the constant mu_m (no standard deviation).
#include <functional>
#include <vector>

#include "janssen/estimation/data.hpp"
#include "janssen/estimation/janssen_fit.hpp"
#include "janssen/noise_parameters.hpp"

namespace janssen::estimation {

struct Predictions {
  double h = 0;                   // window of the normal-stress and K predictions
  double mu_m = 0;                // the model's friction coefficient
  std::vector<double> x;          // depth (window start for the windowed quantities)
  std::vector<double> S_mean, S_sd;
  std::vector<double> normal_mean, normal_sd;
  std::vector<double> K_mean, K_sd;
};

// x: depths, each finite > 0; h finite > 0; kappa_K, mu_m > 0, I_K, mu_I >= 0.
// Throws std::invalid_argument naming the argument.
Predictions predict(double kappa_K, double I_K, double mu_m, double mu_I, const std::vector<double>& x, double h);

// Model-based (sandwich) standard error of the fitted alpha:
//   Var(alpha) = sum_ij u_i u_j Cov[S(x_i), S(x_j)] / (sum_i w_i J_i^2)^2,   u_i = w_i J_i,
// J_i = dm/dalpha at the fitted alpha, w the fit's weights (empty: uniform), Cov from the model p
// (Cov = exp(-P1 |x_j - x_i|) Var S(min), summed in O(n) by a recursion over the sorted depths).
// Uses the sections in the fitted range [fit.x_begin, fit.x_end].
double janssen_fit_model_se(const JanssenFit& fit, const CrossSections& sections, const NoiseParameters& p,
                            const std::function<double(double)>& weight = {});

}  // namespace janssen::estimation
