#pragma once
// The run behind `janssen simulate` and `janssen.simulate` (python/): checks the arguments, picks
// the solver and estimator, runs janssen::mc, and writes the result as the JSON of `--json`.
#include <cstdint>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "janssen/mc/estimators.hpp"
#include "janssen/noise_parameters.hpp"

namespace janssen::cli {

struct SimulateArgs {
  double kappa = 0, intensity = 0, h = 0.5, target_se = 0, cell = 0, bias_tolerance = 0, control_fraction = 0.5;  // bias 0 = from the SE
  std::vector<double> depths;
  std::uint64_t paths = 0, max_paths = 10000000, seed = 1;
  int threads = 1;
  std::string solver = "series", target = "mean", out, json, estimator = "plain";
  bool richardson = false, force = false;
};

// One table: name, values, standard errors and closed forms over the depths.
struct SimulateColumn {
  std::string name;
  std::vector<double> value, se, closed;
};

struct SimulateOutcome {
  mc::MonteCarloResult result;
  std::vector<SimulateColumn> columns;  // mean, var, ma_mean, ma_var (window h)
  double seconds = 0;                   // wall time of the run
};

// What the caller may add to the run: cooperating processes (rank, ranks, sum_across_ranks of
// mc::RunOptions), the progress callback, and a note printed before the run (the series' truncation).
struct SimulateHooks {
  int rank = 0, ranks = 1;
  std::function<void(double* data, std::size_t n)> sum_across_ranks;
  std::function<void(const mc::RunProgress&)> progress;
  std::function<void(const std::string&)> note;
};

// Throws std::invalid_argument naming the option (--depths, --h, --paths/--target-se, --threads,
// --estimator, --out) for arguments the option checks cannot see. Does not look at files.
void validate_simulate_args(const SimulateArgs& a);

// validate_simulate_args, then the run (kappa, intensity via NoiseParameters::from_kappa_intensity).
SimulateOutcome run_simulation(const SimulateArgs& a, const SimulateHooks& hooks = {});

// The JSON object of `janssen simulate --json`: depths, <q>, <q>_se, <q>_closed_form for q in mean,
// var, ma_mean, ma_var; h, paths, solver, seed, threads, ranks, seconds, stop_reason.
void write_simulate_json(std::ostream& os, const SimulateArgs& a, const SimulateOutcome& o, int ranks);

}  // namespace janssen::cli
