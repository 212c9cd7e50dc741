#pragma once
// Step 5, second half: the mean friction coefficient mu_m from the fitted asymptote alpha.
// With kappa = kappa_K mu_m and I = I_K mu_I^2 (section 4), alpha = 1 / Phi(1) with
//   Phi(1) = (kappa^2 / I) log(1 + I / kappa).
// Phi(1) increases strictly with kappa (d Phi(1)/d kappa = 2 log(1+u)/u - 1/(1+u) > 0, u = I/kappa),
// from 0 to inf, so alpha falls strictly with mu_m and every alpha > 0 has exactly one root.
// Since Phi(1) <= kappa, the root is >= mu_det = 1 / (alpha kappa_K), the deterministic value;
// the upper end of the bracket doubles until the sign changes, and TOMS748 finds the root.
// (mu_I is estimated from the wall data: friction_intensity_ratio in window_scan.hpp.)

namespace janssen::estimation {

// alpha = 1 / Phi(1) for the paper's four parameters (kappa_K, mu_m > 0; I_K, mu_I >= 0).
double alpha_of(double kappa_K, double I_K, double mu_m, double mu_I);

// The unique mu_m with alpha_of(kappa_K, I_K, mu_m, mu_I) == alpha, to about 1e-15 relative.
// alpha, kappa_K finite > 0; I_K, mu_I finite >= 0 (std::invalid_argument otherwise).
// Throws EstimationError("toms748_max_iterations") if the root finder does not converge.
double solve_mu_m(double alpha, double kappa_K, double I_K, double mu_I);

}  // namespace janssen::estimation
