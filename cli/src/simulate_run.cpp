#include "simulate_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include <fmt/format.h>

#include "cli_common.hpp"
#include "janssen/mc/cvode.hpp"
#include "janssen/mc/grid.hpp"
#include "janssen/mc/jump_series.hpp"
#include "janssen/moments.hpp"

namespace janssen::cli {

namespace {

std::vector<SimulateColumn> columns(const mc::MonteCarloResult& r, const NoiseParameters& p, double h) {
  std::vector<SimulateColumn> c(4);
  c[0].name = "mean";
  c[1].name = "var";
  c[2].name = "ma_mean";
  c[3].name = "ma_var";
  for (std::size_t j = 0; j < r.depths.size(); ++j) {
    const double x = r.depths[j];
    auto add = [](SimulateColumn& col, const mc::Estimate& e, double cf) {
      col.value.push_back(e.value);
      col.se.push_back(e.se);
      col.closed.push_back(cf);
    };
    add(c[0], r.mean[j], mean(p, x));
    add(c[1], r.variance[j], variance(p, x));
    add(c[2], r.window_mean[0][j], window_mean(p, x, h));
    add(c[3], r.window_variance[0][j], window_variance(p, x, h));
  }
  return c;
}

std::string json_array(const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + format_double(v[i]);
  return s + "]";
}

// Default series truncation: relative bias <= 1/4 of the relative SE asked for, so the bias
// adds at most 3% to the RMSE (sqrt(1 + 1/16)). With --paths N the relative SE of a variance is
// about sqrt(2 / N) (normal kurtosis; / 10 for the control variate); with --target-se E it is E
// over the closed form of the target quantity (smallest over the depths). Clamped to [1e-6, 1e-2].
double series_bias_tolerance(const SimulateArgs& a, const NoiseParameters& p) {
  double rel = 0;
  if (a.paths > 0) {
    rel = std::sqrt(2.0 / static_cast<double>(a.paths));
    if (a.estimator == "control") rel /= 10;  // its SE is several times smaller (docs/benchmarks.md)
  } else {
    rel = INFINITY;
    for (double x : a.depths) {
      const double q = a.target == "var" ? variance(p, x) : mean(p, x);
      if (q > 0) rel = std::min(rel, a.target_se / q);
    }
  }
  return std::min(1e-2, std::max(1e-6, 0.25 * rel));
}

}  // namespace

void validate_simulate_args(const SimulateArgs& a) {
  for (double x : a.depths)
    if (!(std::isfinite(x) && x > 0))
      throw std::invalid_argument("--depths: value " + format_double(x) + " is invalid: expected finite depths > 0");
  if (a.depths.empty()) throw std::invalid_argument("--depths: no depth given: expected at least one depth > 0");
  if (!(a.h > 0 && std::isfinite(a.h)))
    throw std::invalid_argument("--h: value " + format_double(a.h) + " is invalid: expected a finite window > 0");
  if ((a.paths > 0) == (a.target_se > 0))
    throw std::invalid_argument("give exactly one of --paths N (N >= 2) and --target-se E (E > 0)");
  if (a.threads < 1) throw std::invalid_argument("--threads: value " + std::to_string(a.threads) + " is invalid: expected >= 1");
  if (a.solver != "series" && a.solver != "grid" && a.solver != "mlmc" && a.solver != "cvode")
    throw std::invalid_argument("--solver: value " + a.solver + " is invalid: expected series, grid, mlmc or cvode");
  if (a.estimator != "plain" && a.estimator != "control" && a.estimator != "randomized")
    throw std::invalid_argument("--estimator: value " + a.estimator + " is invalid: expected plain, control or randomized");
  if (a.target != "mean" && a.target != "var")
    throw std::invalid_argument("--target-quantity: value " + a.target + " is invalid: expected mean or var");
  if (a.estimator != "plain" && a.solver != "series")
    throw std::invalid_argument("--estimator: value " + a.estimator + " is invalid with --solver " + a.solver +
                                ": expected plain (control and randomized need --solver series)");
  const std::string ext = a.out.empty() ? "" : std::filesystem::path(a.out).extension().string();
  if (!a.out.empty() && ext != ".csv" && ext != ".h5")
    throw std::invalid_argument("--out: file " + a.out + " has extension '" + ext + "': expected .csv or .h5");
}

SimulateOutcome run_simulation(const SimulateArgs& a, const SimulateHooks& hooks) {
  const NoiseParameters p = NoiseParameters::from_kappa_intensity(a.kappa, a.intensity);
  validate_simulate_args(a);

  mc::MomentRequest req;
  req.depths = a.depths;
  req.windows = {a.h};
  mc::RunOptions ro;
  ro.seed = a.seed;
  ro.threads = a.threads;
  ro.max_paths = a.paths > 0 ? a.paths : a.max_paths;
  ro.target_se = a.target_se;
  ro.target = a.target == "var" ? mc::TargetQuantity::variance : mc::TargetQuantity::mean;
  ro.rank = hooks.rank;
  ro.ranks = hooks.ranks;
  ro.sum_across_ranks = hooks.sum_across_ranks;
  ro.progress = hooks.progress;
  const std::vector<double> obs = req.observation_depths();

  SimulateOutcome out;
  const auto t0 = std::chrono::steady_clock::now();
  mc::MonteCarloResult& r = out.result;
  if (a.solver == "series") {
    mc::JumpSeriesOptions o;
    o.bias_tolerance = a.bias_tolerance > 0 ? a.bias_tolerance : series_bias_tolerance(a, p);
    o.control_fraction = a.control_fraction;
    const mc::JumpSeriesSolver series(p, obs, o);
    if (hooks.note)
      hooks.note(fmt::format("series: relative bias tolerance {:.3g}, {:.4g} jumps per unit depth (ell = {:.4g})",
                             o.bias_tolerance, series.jump_rate(), series.log_inverse_truncation()));
    if (a.estimator == "control")
      r = mc::run_control_variate(series, req, ro);
    else if (a.estimator == "randomized")
      r = mc::run_randomized_truncation(series, req, ro);
    else
      r = mc::run_monte_carlo_streaming(series, req, ro);
  } else if (a.solver == "grid") {
    mc::GridSolver g(p, obs, mc::GridOptions{a.cell > 0 ? a.cell : 0.05});
    r = a.richardson ? mc::run_richardson(g, req, ro) : mc::run_monte_carlo_streaming(g, req, ro);
  } else if (a.solver == "mlmc") {
    mc::MlmcOptions mo;
    mo.coarse_cell = a.cell > 0 ? a.cell : 0.5;
    mo.target_rmse = a.target_se;
    mo.target = ro.target;
    r = mc::run_mlmc(p, req, mo, ro);
  } else {
    mc::CvodeOptions co;
    co.cell = a.cell > 0 ? a.cell : 0.05;
    r = mc::run_monte_carlo_streaming(mc::CvodeSolver(p, obs, co), req, ro);
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.columns = columns(r, p, a.h);
  return out;
}

void write_simulate_json(std::ostream& os, const SimulateArgs& a, const SimulateOutcome& o, int ranks) {
  const mc::MonteCarloResult& r = o.result;
  os << "{\n  \"depths\": " << json_array(r.depths) << ",\n";
  for (const SimulateColumn& c : o.columns) {
    os << "  \"" << c.name << "\": " << json_array(c.value) << ",\n";
    os << "  \"" << c.name << "_se\": " << json_array(c.se) << ",\n";
    os << "  \"" << c.name << "_closed_form\": " << json_array(c.closed) << ",\n";
  }
  os << "  \"h\": " << format_double(a.h) << ",\n";
  os << "  \"paths\": " << r.paths << ",\n";
  os << "  \"solver\": \"" << r.solver << "\",\n";
  os << "  \"seed\": " << a.seed << ",\n";
  os << "  \"threads\": " << a.threads << ",\n";
  os << "  \"ranks\": " << ranks << ",\n";
  os << "  \"seconds\": " << format_double(o.seconds) << ",\n";
  os << "  \"stop_reason\": \"" << mc::to_string(r.reason) << "\"\n}\n";
}

}  // namespace janssen::cli
