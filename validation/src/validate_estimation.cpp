// validate_estimation: the section-4 procedure on synthetic silos drawn from the model with known
// parameters (janssen::estimation::synthetic_silo). For each of kappa_K, I_K, mu_m, mu_I, alpha (and
// the derived kappa, I, lambda) it prints the bias, the spread of the estimates against the mean
// reported standard error, and the coverage of the reported 95% intervals. Exit status 1 when a
// coverage of the five estimated parameters leaves 95% +- tolerance (default 3 points; in --quick
// mode 8 points, which at 100 replicates is 3.7 binomial standard errors).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "janssen/estimation/friction.hpp"
#include "janssen/estimation/procedure.hpp"
#include "janssen/estimation/synthetic.hpp"
#include "janssen/noise_parameters.hpp"

using namespace janssen::estimation;

int main(int argc, char** argv) {
  CLI::App app{"validate_estimation: bias and coverage of the section-4 procedure on synthetic silos"};
  int replicates = 1000;
  bool quick = false;
  double depth = 40.0;
  double tolerance = -1;
  std::uint64_t seed = 20260613;
  app.add_option("--replicates", replicates, "number of synthetic silos (default 1000; --quick: 100)")->check(CLI::Range(10, 1000000));
  app.add_flag("--quick", quick, "100 replicates, coverage tolerance 8 points (for the default ctest run)");
  app.add_option("--depth", depth, "fill depth in units of R (default 40)")->check(CLI::PositiveNumber);
  app.add_option("--seed", seed, "seed of replicate 0; replicate r uses seed + r");
  app.add_option("--tolerance", tolerance, "allowed |coverage - 0.95| (default 0.03; --quick: 0.08)");
  std::string mu_I_method = "auto";
  app.add_option("--mu-I-method", mu_I_method,
                 "mu_I estimator: auto (default; mle here, the synthetic shear is >= 0), mle, or sd (the paper's sd ratio)")
      ->check(CLI::IsMember({"auto", "mle", "sd"}));
  std::string export_dir;
  app.add_option("--export-csv", export_dir,
                 "write replicate 0 as <dir>/wall.csv and <dir>/section.csv (the `janssen estimate` inputs) and exit");
  CLI11_PARSE(app, argc, argv);
  if (quick && app.count("--replicates") == 0) replicates = 100;
  if (tolerance < 0) tolerance = quick ? 0.08 : 0.03;

  SyntheticSiloOptions truth;
  truth.depth = depth;
  const janssen::NoiseParameters p = janssen::NoiseParameters::from_paper(truth.kappa_K, truth.I_K, truth.mu_m, truth.mu_I);
  const char* names[8] = {"kappa_K", "I_K", "mu_m", "mu_I", "alpha", "kappa", "intensity", "lambda"};
  const double true_value[8] = {truth.kappa_K, truth.I_K, truth.mu_m, truth.mu_I, 1 / p.P1(), p.kappa(), p.intensity(), p.lambda()};
  if (!export_dir.empty()) {
    SyntheticSiloOptions o = truth;
    o.seed = seed;
    const SyntheticSilo silo = synthetic_silo(o);
    std::ofstream wall(export_dir + "/wall.csv"), sec(export_dir + "/section.csv");
    wall << "x,side,normal,shear\n" << std::setprecision(17);
    for (std::size_t i = 0; i < silo.wall.size(); ++i)
      wall << silo.wall.x[i] << "," << (silo.wall.side[i] == Side::left ? "left" : "right") << ","
           << silo.wall.normal[i] << "," << silo.wall.shear[i] << "\n";
    sec << "x,S\n" << std::setprecision(17);
    for (std::size_t j = 0; j < silo.sections.size(); ++j) sec << silo.sections.x[j] << "," << silo.sections.S[j] << "\n";
    if (!wall || !sec) {
      std::fprintf(stderr, "validate_estimation: cannot write %s/wall.csv or section.csv\n", export_dir.c_str());
      return 1;
    }
    std::printf("wrote %s/wall.csv (%zu contacts) and %s/section.csv (%zu sections), seed %llu\n", export_dir.c_str(),
                silo.wall.size(), export_dir.c_str(), silo.sections.size(), static_cast<unsigned long long>(seed));
    return 0;
  }
  Options options;
  options.gof_h = {};  // goodness of fit is not part of this validation
  if (mu_I_method == "sd") options.scan.friction_ratio = FrictionRatioMethod::sd_ratio;
  if (mu_I_method == "mle") options.scan.friction_ratio = FrictionRatioMethod::gamma_intensities;
  options.prediction_points = 2;

  std::vector<std::vector<double>> values(8), ses(8);
  std::vector<int> covered(8, 0);
  int failures = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int r = 0; r < replicates; ++r) {
    SyntheticSiloOptions o = truth;
    o.seed = seed + static_cast<std::uint64_t>(r);
    const SyntheticSilo silo = synthetic_silo(o);
    const Summary s = estimate(silo.wall, silo.sections, options);
    if (!s.have_parameters) {
      ++failures;
      std::fprintf(stderr, "replicate %d (seed %llu): %s\n", r, static_cast<unsigned long long>(o.seed), s.message.c_str());
      continue;
    }
    const Estimate e[8] = {s.kappa_K, s.I_K, s.mu_m, s.mu_I, s.alpha, s.kappa, s.intensity, s.lambda};
    for (int q = 0; q < 8; ++q) {
      values[q].push_back(e[q].value);
      ses[q].push_back(e[q].se);
      covered[q] += e[q].lower <= true_value[q] && true_value[q] <= e[q].upper;
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const int n = replicates - failures;
  std::printf("validate_estimation: %d synthetic silos (depth %g R, cell %g, sections every %g), seeds %llu..%llu, %.1f s\n",
              replicates, depth, truth.cell, truth.section_spacing, static_cast<unsigned long long>(seed),
              static_cast<unsigned long long>(seed + replicates - 1), seconds);
  std::printf("truth: kappa_K = %g, I_K = %g, mu_m = %g, mu_I = %g (paper e = 1.21); mu_I method %s; failed replicates: %d\n",
              truth.kappa_K, truth.I_K, truth.mu_m, truth.mu_I, mu_I_method.c_str(), failures);
  std::printf("%-10s %10s %10s %9s %10s %10s %9s %9s\n", "parameter", "truth", "mean", "rel.bias", "sd", "mean se",
              "coverage", "+-2se");
  bool ok = n > 0 && failures <= replicates / 100;
  for (int q = 0; q < 8; ++q) {
    double m = 0, m2 = 0, mse = 0;
    for (std::size_t i = 0; i < values[q].size(); ++i) {
      m += values[q][i];
      m2 += values[q][i] * values[q][i];
      mse += ses[q][i];
    }
    m /= n;
    mse /= n;
    const double sd = std::sqrt(std::max(m2 / n - m * m, 0.0));
    const double cov = static_cast<double>(covered[q]) / n;
    const double cov_se = std::sqrt(cov * (1 - cov) / n);
    const bool checked = q < 5;
    const bool pass = !checked || std::abs(cov - 0.95) <= tolerance;
    ok = ok && pass;
    std::printf("%-10s %10.5g %10.5g %+8.2f%% %10.4g %10.4g %8.1f%% %8.1f%% %s\n", names[q], true_value[q], m,
                100 * (m - true_value[q]) / true_value[q], sd, mse, 100 * cov, 200 * cov_se,
                checked ? (pass ? "ok" : "FAIL") : "(not checked)");
  }
  std::printf("coverage required: 95%% +- %.1f points for kappa_K, I_K, mu_m, mu_I, alpha: %s\n", 100 * tolerance,
              ok ? "PASS" : "FAIL");
  return ok ? 0 : 1;
}
