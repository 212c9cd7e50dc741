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
  // Control variate (solve_path_control): the same path truncated coarser, at
  // ell_c = control_fraction ell, i.e. the kept jumps with W < control_fraction, drift-compensated
  // for r_c = exp(-ell_c); its mean and covariances are known exactly. In (0, 1); default 0.5.
  double control_fraction = 0.5;
  // Randomized (Rhee-Glynn) truncation (solve_path_levels): level k truncates at
  // ell_k = ell + k log 2 (r_k = r 2^-k), the top level N has P(N >= k) = q^k (q = level_survival)
  // for k <= max_level, N <= max_level. Var(S_k - S_{k-1}) ~ 4^-k, so q in (1/4, 1) gives finite
  // variance; expected extra jump rate a log(2) q / (1 - q). Defaults q = 0.5, max_level = 30
  // (the estimate is then unbiased for the truncation r 2^-30, relative bias ~ 1e-18 x tolerance).
  double level_survival = 0.5;
  int max_level = 30;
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

  // The path of solve_path (same numbers, bit-identical `out`) and, on the same jumps, the control
  // process truncated at ell_c = control_fraction ell (`control`, S_c at each depth).
  void solve_path_control(std::uint64_t seed, std::uint64_t path, double* out, double* control) const;
  // Exact moments of the control process: E S_c(x) and Cov[S_c(x), S_c(y)] = Var S_c(min) exp(-|y - x| P1_c).
  double control_mean(double x) const;
  double control_covariance(double x, double y) const;

  // Randomized truncation: draws the top level N, simulates levels 0..N on one set of jumps
  // (stream streams::kJumpSeriesLevel) and writes S_k(depths()[j]) to rows[k * depths().size() + j]
  // (rows holds (max_level + 1) x depths().size() values). Returns N. Unbiased single-term weights:
  // E f(S_inf) = E[f(S_0) + sum_{k=1}^N (f(S_k) - f(S_{k-1})) / level_probability(k)].
  int solve_path_levels(std::uint64_t seed, std::uint64_t path, double* rows) const;
  double level_probability(int k) const;  // P(N >= k) = q^k
  int max_level() const { return options_.max_level; }

 private:
  NoiseParameters params_;
  JumpSeriesOptions options_;
  double ell_ = 0, rho_ = 0, drift_ = 0;
  double p1_ = 0, p2_ = 0, d_ = 0;  // Phi_r(1), Phi_r(2), 2 Phi_r(1) - Phi_r(2)
  double ell_c_ = 0, drift_c_ = 0, p1c_ = 0, p2c_ = 0, dc_ = 0;  // the control process
  void exponents(double ell, double& q1, double& q2, double& dd, double& c) const;
};

// Moments of S(x) for a subordinator with Laplace exponents P1 = Phi(1), P2 = Phi(2),
// D = 2 P1 - P2 >= 0 given separately (for accuracy): mean psi(P1, x), variance by the D-form
// of eq 11 when P1 x >= 1, else by the moment chain of janssen::variance (a sum of nonnegative
// terms: no cancellation at small x). Used for the truncated processes.
double subordinator_mean(double P1, double x);
double subordinator_variance(double P1, double P2, double D, double x);

}  // namespace janssen::mc
