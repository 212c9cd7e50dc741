// `janssen simulate`: Monte Carlo moments of S(x) with standard errors beside the closed forms.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include <fmt/format.h>

#include "cli_common.hpp"
#include "commands.hpp"
#include "ensemble_mpi.hpp"
#include "h5.hpp"
#include "janssen/mc/cvode.hpp"
#include "janssen/mc/estimators.hpp"
#include "janssen/mc/grid.hpp"
#include "janssen/mc/jump_series.hpp"
#include "janssen/moments.hpp"

namespace janssen::cli {

namespace {

struct SimulateArgs {
  double kappa = 0, intensity = 0, h = 0.5, target_se = 0, cell = 0, bias_tolerance = 0, control_fraction = 0.5;  // bias 0 = from the SE
  std::vector<double> depths;
  std::uint64_t paths = 0, max_paths = 10000000, seed = 1;
  int threads = 1;
  std::string solver = "series", target = "mean", out, json, estimator = "plain";
  bool richardson = false, force = false;
};

// One table: name, values, standard errors and closed forms over the depths.
struct Column {
  std::string name;
  std::vector<double> value, se, closed;
};

std::vector<Column> columns(const mc::MonteCarloResult& r, const NoiseParameters& p, double h) {
  std::vector<Column> c(4);
  c[0].name = "mean";
  c[1].name = "var";
  c[2].name = "ma_mean";
  c[3].name = "ma_var";
  for (std::size_t j = 0; j < r.depths.size(); ++j) {
    const double x = r.depths[j];
    auto add = [](Column& col, const mc::Estimate& e, double cf) {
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

void write_json(std::ostream& os, const SimulateArgs& a, const mc::MonteCarloResult& r,
                const std::vector<Column>& cols, double seconds, int ranks) {
  os << "{\n  \"depths\": " << json_array(r.depths) << ",\n";
  for (const Column& c : cols) {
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
  os << "  \"seconds\": " << format_double(seconds) << ",\n";
  os << "  \"stop_reason\": \"" << mc::to_string(r.reason) << "\"\n}\n";
}

void write_csv(std::ostream& os, const mc::MonteCarloResult& r, const std::vector<Column>& cols) {
  os << "depth,quantity,estimate,se,closed_form\n";
  for (std::size_t j = 0; j < r.depths.size(); ++j)
    for (const Column& c : cols)
      os << format_double(r.depths[j]) << ',' << c.name << ',' << format_double(c.value[j]) << ','
         << format_double(c.se[j]) << ',' << format_double(c.closed[j]) << '\n';
}

// HDF5: one dataset per array (/depths, /mean, /mean_se, /mean_closed_form, ...) and attributes
// paths, seed, threads, ranks, seconds, h (doubles) and solver (a fixed-length string), written
// sealed through a temporary renamed on success (silo/h5/h5.hpp).
void write_h5(const std::filesystem::path& path, bool force, const SimulateArgs& a, const mc::MonteCarloResult& r,
              const std::vector<Column>& cols, double seconds, int ranks) {
  std::error_code ec;
  if (!force && std::filesystem::exists(path, ec))
    throw std::runtime_error("output file " + path.string() + " exists; pass --force to overwrite it");
  silo::h5::write_atomically(path.string(), [&](silo::h5::File& f) {
    f.write("depths", r.depths);
    for (const Column& c : cols) {
      f.write(c.name, c.value);
      f.write(c.name + "_se", c.se);
      f.write(c.name + "_closed_form", c.closed);
    }
    f.attr("/", "paths", static_cast<double>(r.paths));
    f.attr("/", "seed", static_cast<double>(a.seed));
    f.attr("/", "threads", static_cast<double>(a.threads));
    f.attr("/", "ranks", static_cast<double>(ranks));
    f.attr("/", "seconds", seconds);
    f.attr("/", "h", a.h);
    f.attr_fixed_string("/", "solver", r.solver);
  });
}

// Default series truncation: relative bias <= 1/4 of the relative SE asked for, so the bias
// adds at most 3% to the RMSE (sqrt(1 + 1/16)). With --paths N the relative SE of a variance is
// about sqrt(2 / N) (normal kurtosis; / 10 for the control variate); with --target-se E it is E
// over the closed form of the target quantity (smallest over the depths). Clamped to [1e-6, 1e-2].
double series_bias_tolerance(const SimulateArgs& a, const NoiseParameters& p) {
  double rel = 0;
  if (a.paths > 0) {
    rel = std::sqrt(2.0 / static_cast<double>(a.paths));
    if (a.estimator == "control") rel /= 10;  // its SE is 3-6x smaller at the paper point
  } else {
    rel = INFINITY;
    for (double x : a.depths) {
      const double q = a.target == "var" ? variance(p, x) : mean(p, x);
      if (q > 0) rel = std::min(rel, a.target_se / q);
    }
  }
  return std::min(1e-2, std::max(1e-6, 0.25 * rel));
}

void run_simulate(const SimulateArgs& a) {
  const NoiseParameters p = NoiseParameters::from_kappa_intensity(a.kappa, a.intensity);
  for (double x : a.depths)
    if (!(std::isfinite(x) && x > 0))
      throw std::invalid_argument("--depths: value " + format_double(x) + " is invalid: expected finite depths > 0");
  if (!(a.h > 0 && std::isfinite(a.h)))
    throw std::invalid_argument("--h: value " + format_double(a.h) + " is invalid: expected a finite window > 0");
  if ((a.paths > 0) == (a.target_se > 0))
    throw std::invalid_argument("give exactly one of --paths N (N >= 2) and --target-se E (E > 0)");
  if (a.threads < 1) throw std::invalid_argument("--threads: value " + std::to_string(a.threads) + " is invalid: expected >= 1");
  if (a.estimator != "plain" && a.solver != "series")
    throw std::invalid_argument("--estimator: value " + a.estimator + " is invalid with --solver " + a.solver +
                                ": expected plain (control and randomized need --solver series)");
  const std::string ext = a.out.empty() ? "" : std::filesystem::path(a.out).extension().string();
  if (!a.out.empty() && ext != ".csv" && ext != ".h5")
    throw std::invalid_argument("--out: file " + a.out + " has extension '" + ext + "': expected .csv or .h5");
  for (const std::string* f : {&a.out, &a.json}) {  // before the run, not after it
    std::error_code ec;
    if (!f->empty() && !a.force && std::filesystem::exists(*f, ec))
      throw std::runtime_error("output file " + *f + " exists; pass --force to overwrite it");
  }

  // Under mpirun every rank runs this with the same arguments; rank r simulates chunks r, r + P, ...
  // and the chunk statistics are summed over the ranks (RunOptions::ranks): every rank gets the
  // same, bit-identical result, and rank 0 prints and writes it.
  const MpiSession mpi(mpi_wanted());
  const bool lead = mpi.rank() == 0;

  mc::MomentRequest req;
  req.depths = a.depths;
  req.windows = {a.h};
  mc::RunOptions ro;
  ro.seed = a.seed;
  ro.threads = a.threads;
  ro.max_paths = a.paths > 0 ? a.paths : a.max_paths;
  ro.target_se = a.target_se;
  ro.target = a.target == "var" ? mc::TargetQuantity::variance : mc::TargetQuantity::mean;
  ro.rank = mpi.rank();
  ro.ranks = mpi.size();
  if (ro.ranks > 1) ro.sum_across_ranks = [&mpi](double* data, std::size_t n) { mpi.sum(data, n); };
  const std::vector<double> obs = req.observation_depths();

  const auto t0 = std::chrono::steady_clock::now();
  mc::MonteCarloResult r;
  if (a.solver == "series") {
    mc::JumpSeriesOptions o;
    o.bias_tolerance = a.bias_tolerance > 0 ? a.bias_tolerance : series_bias_tolerance(a, p);
    o.control_fraction = a.control_fraction;
    const mc::JumpSeriesSolver series(p, obs, o);
    if (lead)
      fmt::print("series: relative bias tolerance {:.3g}, {:.4g} jumps per unit depth (ell = {:.4g})\n",
                 o.bias_tolerance, series.jump_rate(), series.log_inverse_truncation());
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
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!lead) return;
  const std::vector<Column> cols = columns(r, p, a.h);

  fmt::print("janssen simulate: solver {}, kappa {}, intensity {}, lambda {}, h {}\n", r.solver, a.kappa,
             a.intensity, p.lambda(), a.h);
  fmt::print("{:>10} {:>8} {:>14} {:>11} {:>14} {:>8}\n", "depth", "quantity", "estimate", "SE", "closed form", "z");
  for (std::size_t j = 0; j < r.depths.size(); ++j)
    for (const Column& c : cols)
      fmt::print("{:>10.6g} {:>8} {:>14.8g} {:>11.4g} {:>14.8g} {:>8.2f}\n", r.depths[j], c.name, c.value[j],
                 c.se[j], c.closed[j], c.se[j] > 0 ? (c.value[j] - c.closed[j]) / c.se[j] : 0.0);
  if (mpi.size() > 1)
    fmt::print("paths {}, wall time {:.3f} s, {} thread(s) on each of {} MPI ranks, seed {}\n", r.paths, seconds,
               a.threads, mpi.size(), a.seed);
  else
    fmt::print("paths {}, wall time {:.3f} s, {} thread(s), seed {}\n", r.paths, seconds, a.threads, a.seed);
  if (!r.level_paths.empty()) {
    std::string lv;
    for (auto n : r.level_paths) lv += " " + std::to_string(n);
    fmt::print("multilevel paths per level:{}; bias estimate {:.3g}\n", lv, r.bias_estimate);
  }
  fmt::print("stop: {} ({})\n", mc::to_string(r.reason), r.message);

  if (!a.json.empty())
    write_file_atomically(a.json, a.force, [&](std::ostream& os) { write_json(os, a, r, cols, seconds, mpi.size()); });
  if (ext == ".csv") write_file_atomically(a.out, a.force, [&](std::ostream& os) { write_csv(os, r, cols); });
  if (ext == ".h5") write_h5(a.out, a.force, a, r, cols, seconds, mpi.size());
}

}  // namespace

void register_simulate(CLI::App& app) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* sub = app.add_subcommand("simulate", "Monte Carlo moments of S(x) with standard errors and closed forms");
  sub->add_option("--kappa", args->kappa, "mean kappa of the noise G")->required()->check(CLI::PositiveNumber);
  sub->add_option("--intensity", args->intensity, "intensity I of G (lambda = kappa / I)")->required()->check(CLI::NonNegativeNumber);
  sub->add_option("--depths", args->depths, "depths x, comma separated")->required()->delimiter(',');
  sub->add_option("--h", args->h, "window h of the window mean and variance")->capture_default_str();
  auto* paths = sub->add_option("--paths", args->paths, "fixed number of paths (multilevel: total budget)");
  auto* target = sub->add_option("--target-se", args->target_se, "stop when the largest SE is below this (multilevel: target RMSE)");
  paths->excludes(target);
  sub->add_option("--max-paths", args->max_paths, "path budget with --target-se")->capture_default_str();
  sub->add_option("--target-quantity", args->target, "quantity whose SE --target-se bounds")->capture_default_str()
      ->check(CLI::IsMember({"mean", "var"}));
  sub->add_option("--solver", args->solver, "path solver")->capture_default_str()->check(CLI::IsMember({"series", "grid", "mlmc", "cvode"}));
  sub->add_option("--cell", args->cell, "cell size (grid, cvode: 0.05; mlmc level 0: 0.5)")->check(CLI::PositiveNumber);
  sub->add_flag("--richardson", args->richardson, "grid: Richardson extrapolation 2 m(d/2) - m(d)");
  sub->add_option("--bias-tol", args->bias_tolerance,
                  "series: relative truncation bias of mean and variance (default: 1/4 of the relative SE, "
                  "sqrt(2/N) with --paths N)")->check(CLI::Range(1e-15, 0.5));
  sub->add_option("--estimator", args->estimator,
                  "series: plain; control (control variate: the same path truncated at half the level, exact "
                  "moments); randomized (Rhee-Glynn, unbiased)")->capture_default_str()
      ->check(CLI::IsMember({"plain", "control", "randomized"}));
  sub->add_option("--control-fraction", args->control_fraction,
                  "series control variate: truncation level of the control as a fraction of the series' level")
      ->capture_default_str()->check(CLI::Range(1e-3, 0.999));
  sub->add_option("--seed", args->seed, "random seed")->capture_default_str();
  sub->add_option("--threads", args->threads, "OpenMP threads (per MPI rank under mpirun)")->capture_default_str();
  sub->add_option("--out", args->out, "write the table to file.csv or file.h5");
  sub->add_option("--json", args->json, "write the estimates as one JSON object");
  sub->add_flag("--force", args->force, "overwrite existing output files");
  sub->callback([args]() { run_simulate(*args); });
}

}  // namespace janssen::cli
