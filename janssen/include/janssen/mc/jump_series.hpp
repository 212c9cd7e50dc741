#pragma once
// Jump-series solver (the reference). Bondesson's series for the gamma subordinator on [0, T],
// J_i = exp(-G_i / (a T)) V_i / lambda at T U_i, truncated at G_i <= tau, is a compound Poisson
// process: given their number the G_i are iid uniform on [0, tau]. With
// ell = tau / (a T) = log(1 / r) it has jump rate rho = a ell per unit depth and jump sizes
// J = exp(-ell W) V / lambda (W ~ U(0,1), V ~ Exp(1)); it is generated here in depth order by
// exponential spacings, so no sorting and no horizon T are needed.
// Between jumps dS/dx = 1 - c S (c = drift compensation), at a jump S <- S exp(-J): exact.
// The dropped small jumps are a gamma process of rate lambda / r, mean c = a r / lambda per unit
// depth; adding c as a drift leaves a mean bias O(r^2). The simulated process has the Laplace
// exponent Phi_r(q) = Phi(q) - a log1p(q r / lambda) + c q, so its moments are known exactly and
// r is chosen (bisection on ell) so that the relative bias of E S and Var S at every observation
// depth is at most bias_tolerance.
#include "janssen/mc/solver.hpp"
#include "janssen/noise_parameters.hpp"

namespace janssen::mc {

struct JumpSeriesOptions {
  // Relative bias of E S(x) and Var S(x) at every observation depth; in (0, 1). Default 1e-4.
  double bias_tolerance = 1e-4;
  // Add the dropped jumps' mean back as a drift. Default true.
  bool drift_compensation = true;
  // Refuse (std::domain_error) a truncation needing more jumps per unit depth. Default 1e8.
  double max_jump_rate = 1e8;
  void validate() const;  // std::invalid_argument naming the field
};

class JumpSeriesSolver : public PathSolver {
 public:
  JumpSeriesSolver(const NoiseParameters& params, std::vector<double> depths,
                   const JumpSeriesOptions& options = {});
  std::string name() const override { return "series"; }
  void solve_path(PathWorkspace& workspace, std::uint64_t seed, std::uint64_t path,
                  double* out) const override;

  double log_inverse_truncation() const { return ell_; }  // ell = log(1 / r)
  double jump_rate() const { return rho_; }               // rho = a ell, jumps per unit depth
  double drift() const { return drift_; }                 // c (0 without compensation)
  // Exact E S(x) and Var S(x) of the simulated (truncated, compensated) process.
  double simulated_mean(double x) const;
  double simulated_variance(double x) const;

 private:
  NoiseParameters params_;
  JumpSeriesOptions options_;
  double ell_ = 0, rho_ = 0, drift_ = 0;
  double p1_ = 0, p2_ = 0, d_ = 0;  // Phi_r(1), Phi_r(2), 2 Phi_r(1) - Phi_r(2)
};

// Moments of S(x) for a subordinator with Laplace exponents P1 = Phi(1), P2 = Phi(2),
// D = 2 P1 - P2 >= 0 given separately (for accuracy): mean psi(P1, x), variance by the D-form
// of eq 11 when P1 x >= 1, else from the exact moment ODE (exp of a 3x3 matrix). Used for the
// truncated processes; relative accuracy about eps / (D x) at small x.
double subordinator_mean(double P1, double x);
double subordinator_variance(double P1, double P2, double D, double x);

}  // namespace janssen::mc
