// `janssen simulate`: Monte Carlo moments of S(x) with standard errors beside the closed forms.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include <fmt/format.h>

#include "cli_common.hpp"
#include "progress.hpp"
#include "simulate_run.hpp"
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

using Column = SimulateColumn;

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

void run_simulate(const SimulateArgs& a, const ProgressSettings& progress_settings) {
  const NoiseParameters p = NoiseParameters::from_kappa_intensity(a.kappa, a.intensity);
  validate_simulate_args(a);
  const std::string ext = a.out.empty() ? "" : std::filesystem::path(a.out).extension().string();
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
  SimulateHooks hooks;
  hooks.rank = mpi.rank();
  hooks.ranks = mpi.size();
  if (hooks.ranks > 1) hooks.sum_across_ranks = [&mpi](double* data, std::size_t n) { mpi.sum(data, n); };
  if (lead) hooks.note = [](const std::string& line) { fmt::print("{}\n", line); };
  // Progress (stderr, rank 0) of a run with a target SE: paths against the budget, the SE against
  // the target; the ETA from N (se / target)^2, the paths the SE ~ N^-1/2 law asks for.
  std::unique_ptr<ProgressReporter> progress;
  if (lead && a.target_se > 0) {
    progress = std::make_unique<ProgressReporter>("janssen simulate", "paths", static_cast<double>(a.max_paths),
                                                  progress_settings);
    hooks.progress = [&progress](const mc::RunProgress& rp) {
      const double done = static_cast<double>(rp.paths);
      std::optional<double> eta;
      if (std::isfinite(rp.se) && rp.se > 0 && rp.target_se > 0) {
        const double need = std::min(static_cast<double>(rp.max_paths), done * (rp.se / rp.target_se) * (rp.se / rp.target_se));
        if (need > done) eta = progress->elapsed() * (need - done) / done;
        else eta = 0.0;
      }
      progress->update(done, fmt::format("SE {:.3g} (target {:.3g})", rp.se, rp.target_se), eta);
    };
  }
  const SimulateOutcome outcome = run_simulation(a, hooks);
  if (progress) progress->finish();
  const mc::MonteCarloResult& r = outcome.result;
  const double seconds = outcome.seconds;
  if (!lead) return;
  const std::vector<Column>& cols = outcome.columns;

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
    write_file_atomically(a.json, a.force, [&](std::ostream& os) { write_simulate_json(os, a, outcome, mpi.size()); });
  if (ext == ".csv") write_file_atomically(a.out, a.force, [&](std::ostream& os) { write_csv(os, r, cols); });
  if (ext == ".h5") write_h5(a.out, a.force, a, r, cols, seconds, mpi.size());
}

}  // namespace

void register_simulate(CLI::App& app) {
  auto args = std::make_shared<SimulateArgs>();
  auto quiet = std::make_shared<bool>(false);
  CLI::App* sub = app.add_subcommand("simulate", "Monte Carlo moments of S(x) with standard errors and closed forms");
  sub->add_option("--kappa", args->kappa, "mean kappa of the noise G")->required()->check(check_option::positive());
  sub->add_option("--intensity", args->intensity, "intensity I of G (lambda = kappa / I)")->required()->check(check_option::nonnegative());
  sub->add_option("--depths", args->depths, "depths x, comma separated")->required()->delimiter(',');
  sub->add_option("--h", args->h, "window h of the window mean and variance")->capture_default_str()->check(check_option::positive());
  auto* paths = sub->add_option("--paths", args->paths, "fixed number of paths (multilevel: total budget)")
      ->check(check_option::integer_at_least(2));
  auto* target = sub->add_option("--target-se", args->target_se, "stop when the largest SE is below this (multilevel: target RMSE)")
      ->check(check_option::positive());
  paths->excludes(target);
  sub->add_option("--max-paths", args->max_paths, "path budget with --target-se")->capture_default_str()
      ->check(check_option::integer_at_least(2));
  sub->add_option("--target-quantity", args->target, "quantity whose SE --target-se bounds")->capture_default_str()
      ->check(check_option::one_of({"mean", "var"}));
  sub->add_option("--solver", args->solver, "path solver")->capture_default_str()->check(check_option::one_of({"series", "grid", "mlmc", "cvode"}));
  sub->add_option("--cell", args->cell, "cell size (grid, cvode: 0.05; mlmc level 0: 0.5)")->check(check_option::positive());
  sub->add_flag("--richardson", args->richardson, "grid: Richardson extrapolation 2 m(d/2) - m(d)");
  sub->add_option("--bias-tol", args->bias_tolerance,
                  "series: relative truncation bias of mean and variance (default: 1/4 of the relative SE, "
                  "sqrt(2/N) with --paths N)")->check(check_option::range(1e-15, 0.5));
  sub->add_option("--estimator", args->estimator,
                  "series: plain; control (control variate: the same path truncated at half the level, exact "
                  "moments); randomized (Rhee-Glynn, unbiased)")->capture_default_str()
      ->check(check_option::one_of({"plain", "control", "randomized"}));
  sub->add_option("--control-fraction", args->control_fraction,
                  "series control variate: truncation level of the control as a fraction of the series' level")
      ->capture_default_str()->check(check_option::range(1e-3, 0.999));
  sub->add_option("--seed", args->seed, "random seed")->capture_default_str();
  sub->add_option("--threads", args->threads, "OpenMP threads (per MPI rank under mpirun)")->capture_default_str()
      ->check(check_option::integer_at_least(1));
  sub->add_option("--out", args->out, "write the table to file.csv or file.h5");
  sub->add_option("--json", args->json, "write the estimates as one JSON object");
  sub->add_flag("--force", args->force, "overwrite existing output files");
  add_quiet_flag(sub, *quiet);
  sub->callback([args, quiet]() { run_simulate(*args, progress_settings(*quiet)); });
}

}  // namespace janssen::cli
