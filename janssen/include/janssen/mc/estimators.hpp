#pragma once
// Ensemble estimators with standard errors, a stopping rule, Richardson extrapolation and
// multilevel Monte Carlo. Paths are simulated in chunks of `chunk_paths` (OpenMP over chunks,
// optionally spread over processes: RunOptions::ranks); every sample is stored by path index and
// statistics are formed serially in path order, so a run gives bit-identical results for any
// thread and process count.
//
// Estimators over N paths (x_i = S_i(x), w_i = M_h,i(x) = 1 - (S_i(x+h) - S_i(x))/h):
//   mean  m = (1/N) sum x_i;                         var   s2 = sum (x_i - m)^2 / (N - 1);
//   cov   sum (x_i - m_x)(y_i - m_y) / (N - 1);      raw   (1/N) sum x_i^n;
//   window mean/variance: mean/var of w_i.
// Standard errors by the influence function psi_i of each estimator (x_i - m for the mean,
// (x_i - m)^2 - s2 for the variance, (x_i - m_x)(y_i - m_y) - c for the covariance):
//   SE = sd(psi) / sqrt(N)  (for the variance this is sqrt((m4 - m2^2) / N)),
//   skewness of the estimator = E[(psi - mean)^3] / (sd(psi)^3 sqrt(N)).
// Quantiles: order statistic x_(ceil(N p)); distribution-free interval from the ranks
// N p -+ z sqrt(N p (1 - p)), z the normal quantile of (1 + confidence)/2.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "janssen/mc/grid.hpp"
#include "janssen/mc/jump_series.hpp"
#include "janssen/mc/solver.hpp"
#include "janssen/noise_parameters.hpp"

namespace janssen::mc {

struct Estimate {
  double value = 0;
  double se = 0;        // standard error
  // Skewness of the estimator's sampling distribution, skew(psi) / sqrt(N) (multilevel: third
  // cumulant sum_l mu3_l / N_l^2 over SE^3). Large values (rare events dominate, e.g. a few
  // jumps at shallow depth for small lambda) mean the normal approximation of z is poor.
  double skewness = 0;
};

struct QuantileEstimate {
  double level = 0;  // p
  double value = 0;  // sample p-quantile
  double lower = 0, upper = 0;  // confidence interval
};

enum class StopReason { target_reached, budget_exhausted };
const char* to_string(StopReason reason);

enum class TargetQuantity { mean, variance };  // SE checked by the stopping rule

struct MomentRequest {
  std::vector<double> depths;           // finite > 0
  std::vector<double> windows;          // h > 0 of M_h(x) at each depth; empty = no window estimates
  int max_raw_moment = 0;               // E S^n, n = 1..max_raw_moment (0..8)
  bool covariance = false;              // Cov[S(x_i), S(x_j)], i < j
  std::vector<double> quantile_levels;  // in (0, 1); not available from multilevel runs
  double confidence = 0.95;             // of the quantile intervals, in (0, 1)
  void validate() const;                // std::invalid_argument naming the field
  // Depths the solver must observe: depths and depths + h for every window h.
  std::vector<double> observation_depths() const;
};

// What a run reports after each round of paths (RunOptions::progress).
struct RunProgress {
  std::uint64_t paths = 0;      // paths simulated so far (all levels for multilevel)
  std::uint64_t max_paths = 0;  // the budget
  double se = 0;                // largest SE (multilevel: RMSE estimate) of the target quantity so far; inf
                                //   before it is known, 0 when the run has no target
  double target_se = 0;         // the target (RunOptions::target_se, MlmcOptions::target_rmse); 0 = none
};

struct RunOptions {
  std::uint64_t seed = 1;
  int threads = 1;                     // OpenMP threads, >= 1
  std::uint64_t max_paths = 100000;    // path budget (>= 2)
  // Stop as soon as the largest SE over the depths of the target quantity (relative to
  // |estimate| when target_relative) is <= target_se; 0 = run the whole budget.
  double target_se = 0;
  bool target_relative = false;
  TargetQuantity target = TargetQuantity::mean;
  std::uint64_t chunk_paths = 1024;    // paths per work item (>= 1)
  // Cooperating processes (e.g. MPI ranks; the library has no MPI dependency): every process runs
  // the same call with the same options except `rank`; process `rank` simulates the chunks
  // c = rank, rank + ranks, ... of every round, and `sum_across_ranks(data, n)` must replace
  // data[0..n) by its elementwise sum over all processes (an all-reduce, called collectively and
  // in the same order by every process). Each shared value comes from exactly one process (the
  // others add +0.0), so every process ends with the same result, bit-identical to ranks = 1.
  // A path that throws on one process makes every process throw.
  int rank = 0, ranks = 1;                                    // 0 <= rank < ranks
  std::function<void(double* data, std::size_t n)> sum_across_ranks;  // required when ranks > 1
  // Called on the calling thread after every round of paths (not inside the parallel loop); empty =
  // none. The library never prints: front ends report progress through this.
  std::function<void(const RunProgress&)> progress;
  void validate() const;
};

struct MonteCarloResult {
  std::string solver;
  std::vector<double> depths;
  std::vector<double> windows;
  std::vector<Estimate> mean, variance;                                 // [depth]
  std::vector<std::vector<Estimate>> window_mean, window_variance;      // [window][depth]
  std::vector<std::vector<Estimate>> covariance;                        // [i][j], symmetric
  std::vector<std::vector<Estimate>> raw_moments;                       // [n - 1][depth]
  std::vector<std::vector<QuantileEstimate>> quantiles;                 // [depth][level]
  std::uint64_t paths = 0;                    // total over levels for multilevel
  std::vector<std::uint64_t> level_paths;     // multilevel: paths per level
  double bias_estimate = 0;                   // multilevel: |top-level correction| (first order)
  StopReason reason = StopReason::budget_exhausted;
  std::string message;                        // one line: why the run stopped
};

// Plain Monte Carlo with any path solver (built for request.observation_depths() or a superset).
MonteCarloResult run_monte_carlo(const PathSolver& solver, const MomentRequest& request,
                                 const RunOptions& options);

// Richardson extrapolation of the grid scheme: every estimate is 2 theta(d/2) - theta(d) from
// coupled paths (grid.solve_path_coupled); bias O(d^2). Quantiles are those of the d/2 level.
MonteCarloResult run_richardson(const GridSolver& grid, const MomentRequest& request,
                                const RunOptions& options);

// Streaming second-order estimators of the jump series: per path, a_i estimates E S(x_i) - mu_i
// and b_ij estimates E (S_i - mu_i)(S_j - mu_j) - K_ij without bias (mu, K known constants); only
// running means and co-moments are kept (Welford within a chunk of paths, Chan's merge of chunks
// in path order: bit-identical for any thread count, memory independent of the number of paths).
//   E S(x_i) = mu_i + mean(a_i);
//   Cov[S(x_i), S(x_j)] = K_ij + mean(b_ij) - mean(a_i) mean(a_j) + cov(a_i, a_j) / N  (unbiased);
// windows from these (M_h linear in S). SEs by the delta method (influence b_ij - A_j a_i - A_i a_j);
// skewness is not computed (0). Available: means, variances, covariances, window moments; not
// raw moments or quantiles (std::invalid_argument). Stopping rule as run_monte_carlo.
//
// Plain Monte Carlo without stored samples: a_i = S(x_i) - c_i, b_ij = a_i a_j, mu = c, K = 0
// (c = path 0's values, a centring shift). Same estimates as run_monte_carlo up to rounding
// (mean; unbiased sample variance and covariance); no skewness, raw moments or quantiles.
MonteCarloResult run_monte_carlo_streaming(const PathSolver& solver, const MomentRequest& request,
                                           const RunOptions& options);
// Control variate: a_i = S(x_i) - S_c(x_i), b_ij = (S_i - mu_i)(S_j - mu_j) - (S_c,i - mu_i)(S_c,j - mu_j)
// with S_c the coarser truncation of the same path (JumpSeriesSolver::solve_path_control), mu its
// exact mean and K its exact covariance.
// Same expectation as plain Monte Carlo of the truncated process (bias as `bias_tolerance`);
// the variance is that of the difference. Note: the offsets come from the closed-form moments of
// the control process, so this is not an independent check of those formulas.
MonteCarloResult run_control_variate(const JumpSeriesSolver& solver, const MomentRequest& request,
                                     const RunOptions& options);
// Randomized (Rhee-Glynn) truncation: with T_k = S_k - mu (mu = the level-0 process's exact mean,
// only a centring shift), a_i = T_0 + sum_{k=1}^N (T_k - T_{k-1}) / P(N >= k) at x_i (b_ij alike with
// products T_i T_j), levels from JumpSeriesSolver::solve_path_levels; K = 0.
// Unbiased for the untruncated process (up to the level cap, see JumpSeriesOptions::max_level).
MonteCarloResult run_randomized_truncation(const JumpSeriesSolver& solver, const MomentRequest& request,
                                           const RunOptions& options);

struct MlmcOptions {
  double coarse_cell = 0.5;            // level-0 cell size d_0; level l bisects level l-1's cells
  double surface_grading = 0;          // GridOptions::surface_grading of the level-0 grid
  double target_rmse = 0;              // > 0: adaptive levels and samples (Giles); 0: fixed
                                       //   min_levels levels sharing options.max_paths
  TargetQuantity target = TargetQuantity::variance;  // quantity whose RMSE drives the run, at
                                                     //   the deepest requested depth
  int min_levels = 3;                  // >= 2
  int max_levels = 12;                 // >= min_levels
  std::uint64_t pilot_paths = 2000;    // first paths on every new level
  void validate() const;
};

// Multilevel Monte Carlo of the grid scheme: level l estimates E[F(S_l) - F(S_{l-1})] from
// coupled paths (coarse increments = sums of fine ones). Functionals are centred on level-0
// means; variances and covariances are combined from level sums with delta-method SEs.
// Stops when the estimated RMSE (sqrt(sum V_l / N_l + bias^2)) is below target_rmse
// (reason target_reached) or the path budget options.max_paths is spent (budget_exhausted).
MonteCarloResult run_mlmc(const NoiseParameters& params, const MomentRequest& request,
                          const MlmcOptions& mlmc, const RunOptions& options);

}  // namespace janssen::mc
