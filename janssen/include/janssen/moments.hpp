#pragma once
// Closed-form moments of S(x), the pathwise solution of dS/dx + G(x) S = 1, S(0) = 0, with G
// gamma white noise (paper eqs 10-16; verified forms and stable evaluation in docs/theory.md).
// x is depth / R (dimensionless), S = sigma_v / (R gamma).
//
// Domain of every function: x, y finite and > 0 (the tested accuracy domain is x in [1e-6, 1e3]),
// h finite and > 0, n in 1..8. Arguments outside throw std::invalid_argument naming the function,
// the argument and its value. No function returns NaN or a negative variance inside the domain.
#include "janssen/noise_parameters.hpp"

namespace janssen {

// E S(x) = psi(P1, x) = -expm1(-P1 x) / P1 (eq 10).
double mean(const NoiseParameters& p, double x);
// Var S(x) (eq 11).
double variance(const NoiseParameters& p, double x);
// Cov[S(x), S(y)] = exp(-P1 |y - x|) Var S(min(x, y)) for any order of x and y (eq 12 corrected).
double covariance(const NoiseParameters& p, double x, double y);
// Cov[S(x), S(x + dx)] with the lag given separately (avoids rounding x + dx - x); dx of either
// sign with x + dx > 0.
double covariance_lag(const NoiseParameters& p, double x, double dx);
// Corr[S(x), S(y)] = Cov / sqrt(V(x) V(y)); 1 when x == y; 0 in the deterministic limit.
double correlation(const NoiseParameters& p, double x, double y);
// Window mean E M_h(x), M_h(x) = (1/h) int_x^{x+h} G S = 1 - [S(x+h) - S(x)]/h (eq 15).
double window_mean(const NoiseParameters& p, double x, double h);
// Window variance Var M_h(x) = [V(x+h) + (1 - 2 exp(-P1 h)) V(x)] / h^2 (eq 16).
double window_variance(const NoiseParameters& p, double x, double h);
// E[G S](x) = 1 - exp(-P1 x) (eq 14).
double mean_gs(const NoiseParameters& p, double x);
// Raw moment E S(x)^n = n! [exp(x A_n)]_{n,0}, n = 1..8.
double raw_moment(const NoiseParameters& p, double x, int n);

// x -> infinity.
// alpha = E S(inf) = 1 / P1.
double mean_inf(const NoiseParameters& p);
// Var S(inf) = D / (P1^2 P2).
double variance_inf(const NoiseParameters& p);
// CV^2 of S(inf) = D / P2 (eq 13).
double cv2_inf(const NoiseParameters& p);
// lim_{x->inf} Var M_h(x) = (2 / h^2)(1 - exp(-P1 h)) Var S(inf) (eq 16, sign corrected).
double window_variance_inf(const NoiseParameters& p, double h);
// E S(inf)^n = n! / prod_{j=1..n} Phi(j), n = 1..8.
double raw_moment_inf(const NoiseParameters& p, int n);

// Classical deterministic Janssen (1895): S(x) = (1 - exp(-kappa x)) / kappa, kappa > 0, x >= 0.
double janssen_classical(double kappa, double x);

}  // namespace janssen
