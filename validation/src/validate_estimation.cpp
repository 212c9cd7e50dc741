// validate_estimation: the section-4 procedure on synthetic silos drawn from the model with known
// parameters (janssen::estimation::synthetic_silo). For each of kappa_K, I_K, mu_m, mu_I, alpha and
// the derived kappa, I, lambda it prints the bias, the spread of the estimates against the mean
// reported standard error (and sqrt(mean se^2) / sd), the rms z-score (estimate - truth) / se, the
// coverage of the reported 95% intervals and the share of misses on each side (truth below the
// lower / above the upper end; --dump writes every silo's estimates and intervals as CSV).
// Intervals: --interval-method bootstrap (the procedure's default, bootstrap-t with
// --interval-samples silos, seed --interval-seed + replicate) or jackknife.
//  - single-cell mode (default): the paper's e = 1.21 values at --depth; exit status 1 when a
//    coverage of the five estimated parameters leaves 95% +- tolerance (default 3 points; in --quick
//    mode, 100 replicates at depth 5 R with B = 39, 8 points: 3.7 binomial standard errors);
//  - coverage-table mode (--sets, --depths): one cell per parameter set and depth, a markdown table
//    of the coverage of all eight quantities (docs/estimation.md); exit status 1 when one leaves
//    [93%, 97%].
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "janssen/estimation/friction.hpp"
#include "janssen/estimation/procedure.hpp"
#include "janssen/estimation/synthetic.hpp"
#include "janssen/noise_parameters.hpp"
#include "cli_common.hpp"

using namespace janssen::estimation;

namespace {

const char* const kNames[8] = {"kappa_K", "I_K", "mu_m", "mu_I", "alpha", "kappa", "intensity", "lambda"};

struct ParameterSet {
  const char* name;
  double kappa_K, I_K, mu_m, mu_I;
};

// The paper's Tables 2 and 3.
const ParameterSet kSets[] = {
    {"e1.21", 0.90, 0.25, 0.330, 0.425},
    {"e2.25", 0.70, 0.15, 0.412, 0.528},
    {"e3.00", 0.80, 0.18, 0.458, 0.534},
    {"e4.00", 0.86, 0.71, 0.521, 0.625},
};

struct Cell {
  std::vector<std::vector<double>> values, ses;  // [quantity][replicate]
  std::vector<double> truth;
  std::vector<int> covered, defined, below, above;  // interval misses: truth below lower / above upper
  int replicates = 0, failures = 0, flagged = 0;
  double seconds = 0;
};

std::vector<double> true_values(const SyntheticSiloOptions& t) {
  const janssen::NoiseParameters p = janssen::NoiseParameters::from_paper(t.kappa_K, t.I_K, t.mu_m, t.mu_I);
  return {t.kappa_K, t.I_K, t.mu_m, t.mu_I, 1 / p.P1(), p.kappa(), p.intensity(), p.lambda()};
}

Cell run_cell(const SyntheticSiloOptions& truth, int replicates, std::uint64_t seed, const Options& base,
              std::FILE* dump = nullptr, const char* set_name = "e1.21") {
  Cell c;
  c.truth = true_values(truth);
  c.values.assign(8, {});
  c.ses.assign(8, {});
  c.covered.assign(8, 0);
  c.defined.assign(8, 0);
  c.below.assign(8, 0);
  c.above.assign(8, 0);
  c.replicates = replicates;
  const auto t0 = std::chrono::steady_clock::now();
  for (int r = 0; r < replicates; ++r) {
    SyntheticSiloOptions o = truth;
    o.seed = seed + static_cast<std::uint64_t>(r);
    const SyntheticSilo silo = synthetic_silo(o);
    Options options = base;
    options.intervals.seed = base.intervals.seed + static_cast<std::uint64_t>(r);  // independent bootstraps
    const Summary s = estimate(silo.wall, silo.sections, options);
    if (!s.have_parameters) {
      ++c.failures;
      std::fprintf(stderr, "replicate %d (seed %llu): %s\n", r, static_cast<unsigned long long>(o.seed), s.message.c_str());
      continue;
    }
    const Estimate e[8] = {s.kappa_K, s.I_K, s.mu_m, s.mu_I, s.alpha, s.kappa, s.intensity, s.lambda};
    for (int q = 0; q < 8; ++q) {
      c.values[q].push_back(e[q].value);
      c.ses[q].push_back(e[q].se);
      c.covered[q] += e[q].lower <= c.truth[q] && c.truth[q] <= e[q].upper;
      c.below[q] += c.truth[q] < e[q].lower;
      c.above[q] += c.truth[q] > e[q].upper;
      if (dump)
        std::fprintf(dump, "%s,%g,%d,%s,%.17g,%.17g,%.17g,%.17g,%.17g\n", set_name, truth.depth, r, kNames[q], c.truth[q],
                     e[q].value, e[q].se, e[q].lower, e[q].upper);
    }
  }
  c.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return c;
}

struct Row {
  double mean, sd, mean_se, rms_z, coverage, below, above, se_ratio;  // se_ratio = sqrt(mean se^2) / sd
};

Row row_of(const Cell& c, int q) {
  const std::vector<double>& v = c.values[q];
  const double n = static_cast<double>(v.size());
  double m = 0, m2 = 0, mse = 0, z2 = 0, se2 = 0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    m += v[i];
    m2 += v[i] * v[i];
    mse += c.ses[q][i];
    se2 += c.ses[q][i] * c.ses[q][i];
    const double z = (v[i] - c.truth[q]) / c.ses[q][i];
    z2 += z * z;
  }
  m /= n;
  const double sd = std::sqrt(std::max(m2 / n - m * m, 0.0));
  return {m, sd, mse / n, std::sqrt(z2 / n), c.covered[q] / n, c.below[q] / n, c.above[q] / n, std::sqrt(se2 / n) / sd};
}

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(item);
  return out;
}

void print_cell(const Cell& c, int n) {
  std::printf("%-10s %10s %10s %9s %10s %10s %8s %7s %9s %9s %7s %7s\n", "parameter", "truth", "mean", "rel.bias", "sd",
              "mean se", "rmsse/sd", "rms z", "coverage", "+-2se", "low", "high");
  for (int q = 0; q < 8; ++q) {
    const Row r = row_of(c, q);
    std::printf("%-10s %10.5g %10.5g %+8.2f%% %10.4g %10.4g %8.3f %7.3f %8.1f%% %8.1f%% %6.1f%% %6.1f%%\n", kNames[q],
                c.truth[q], r.mean, 100 * (r.mean - c.truth[q]) / c.truth[q], r.sd, r.mean_se, r.se_ratio, r.rms_z,
                100 * r.coverage,
                200 * std::sqrt(r.coverage * (1 - r.coverage) / n), 100 * r.below, 100 * r.above);
  }
}

int table_mode(const std::string& sets_text, const std::string& depths_text, int replicates, std::uint64_t seed,
               const Options& options, std::FILE* dump) {
  std::vector<double> depths;
  for (const std::string& d : split(depths_text.empty() ? "5,10,20" : depths_text)) depths.push_back(std::stod(d));
  std::vector<const ParameterSet*> sets;
  for (const std::string& name : split(sets_text)) {
    const ParameterSet* found = nullptr;
    for (const ParameterSet& s : kSets)
      if (name == s.name) found = &s;
    if (!found) {
      std::fprintf(stderr, "validate_estimation: --sets: unknown set '%s' (expected e1.21, e2.25, e3.00, e4.00)\n", name.c_str());
      return 2;
    }
    sets.push_back(found);
  }
  bool ok = true;
  std::string table = "| set | depth | n | kappa_K | I_K | mu_m | mu_I | alpha | kappa | intensity | lambda | s/silo |\n"
                      "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const ParameterSet* ps : sets)
    for (double depth : depths) {
      SyntheticSiloOptions truth;
      truth.kappa_K = ps->kappa_K;
      truth.I_K = ps->I_K;
      truth.mu_m = ps->mu_m;
      truth.mu_I = ps->mu_I;
      truth.depth = depth;
      const Cell c = run_cell(truth, replicates, seed, options, dump, ps->name);
      const int n = c.replicates - c.failures;
      std::printf("\nset %s (kappa_K %g, I_K %g, mu_m %g, mu_I %g), depth %g R: %d silos, %d failed, %.1f s\n", ps->name,
                  ps->kappa_K, ps->I_K, ps->mu_m, ps->mu_I, depth, c.replicates, c.failures, c.seconds);
      print_cell(c, n);
      std::fflush(stdout);
      char buf[128];
      std::snprintf(buf, sizeof buf, "| %s | %g | %d |", ps->name, depth, n);
      table += buf;
      for (int q = 0; q < 8; ++q) {
        const double cov = row_of(c, q).coverage;
        ok = ok && cov >= 0.93 && cov <= 0.97;
        std::snprintf(buf, sizeof buf, " %.1f%s |", 100 * cov, cov >= 0.93 && cov <= 0.97 ? "" : " *");
        table += buf;
      }
      std::snprintf(buf, sizeof buf, " %.3f |\n", c.seconds / c.replicates);
      table += buf;
      ok = ok && c.failures <= c.replicates / 100;
    }
  std::printf("\ncoverage of the 95%% intervals (%s, %d silos per cell, seeds %llu..; * outside [93%%, 97%%])\n\n%s",
              options.intervals.method == IntervalMethod::jackknife
                  ? "joint jackknife"
                  : ("bootstrap-t, B = " + std::to_string(options.intervals.bootstrap_samples) + ", interval seeds " +
                     std::to_string(options.intervals.seed) + "..").c_str(),
              replicates, static_cast<unsigned long long>(seed), table.c_str());
  std::printf("\nall cells within [93%%, 97%%]: %s\n", ok ? "PASS" : "FAIL");
  return ok ? 0 : 1;
}

int export_csv(const std::string& dir, const SyntheticSiloOptions& truth, std::uint64_t seed) {
  SyntheticSiloOptions o = truth;
  o.seed = seed;
  const SyntheticSilo silo = synthetic_silo(o);
  std::ofstream wall(dir + "/wall.csv"), sec(dir + "/section.csv");
  wall << "x,side,normal,shear\n" << std::setprecision(17);
  for (std::size_t i = 0; i < silo.wall.size(); ++i)
    wall << silo.wall.x[i] << "," << (silo.wall.side[i] == Side::left ? "left" : "right") << "," << silo.wall.normal[i]
         << "," << silo.wall.shear[i] << "\n";
  sec << "x,S\n" << std::setprecision(17);
  for (std::size_t j = 0; j < silo.sections.size(); ++j) sec << silo.sections.x[j] << "," << silo.sections.S[j] << "\n";
  if (!wall || !sec) {
    std::fprintf(stderr, "validate_estimation: cannot write %s/wall.csv or section.csv\n", dir.c_str());
    return 1;
  }
  std::printf("wrote %s/wall.csv (%zu contacts) and %s/section.csv (%zu sections), seed %llu\n", dir.c_str(),
              silo.wall.size(), dir.c_str(), silo.sections.size(), static_cast<unsigned long long>(seed));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"validate_estimation: bias and coverage of the section-4 procedure on synthetic silos"};
  int replicates = 1000;
  bool quick = false;
  double depth = 40.0;
  double tolerance = -1;
  std::uint64_t seed = 20260613;
  app.add_option("--replicates", replicates, "number of synthetic silos (per cell; default 1000; --quick: 100)")
      ->check(janssen::cli::check_option::integer_range(10, 1000000));
  app.add_flag("--quick", quick, "100 replicates at depth 5 R, B = 39, coverage tolerance 8 points (for the default ctest run)");
  app.add_option("--depth", depth, "fill depth in units of R (default 40)")->check(janssen::cli::check_option::positive());
  app.add_option("--seed", seed, "seed of replicate 0; replicate r uses seed + r");
  app.add_option("--tolerance", tolerance, "allowed |coverage - 0.95| (default 0.03; --quick: 0.08)");
  std::string mu_I_method = "auto";
  app.add_option("--mu-I-method", mu_I_method,
                 "mu_I estimator: auto (default; mle here, the synthetic shear is >= 0), mle, or sd (the paper's sd ratio)")
      ->check(janssen::cli::check_option::one_of({"auto", "mle", "sd"}));
  std::string interval_method = "bootstrap";
  app.add_option("--interval-method", interval_method,
                 "95% intervals: bootstrap (default; studentized parametric bootstrap) or jackknife (t_{B-1})")
      ->check(janssen::cli::check_option::one_of({"bootstrap", "jackknife"}));
  int interval_samples = 199;
  app.add_option("--interval-samples", interval_samples, "silos per interval bootstrap (default 199; --quick: 39)")
      ->check(janssen::cli::check_option::integer_range(19, 100000));
  std::uint64_t interval_seed = 20260615;
  app.add_option("--interval-seed", interval_seed, "interval bootstrap seed of replicate 0; replicate r uses seed + r");
  std::string shear_world = "on";
  app.add_option("--shear-world", shear_world,
                 "on (default): the intensity's t* from the shear world (mu_m = mean(G_h) / kappa_K); off: from the "
                 "fitted model")
      ->check(janssen::cli::check_option::one_of({"on", "off"}));
  int jackknife_blocks = 0;
  app.add_option("--jackknife-blocks", jackknife_blocks, "jackknife blocks B (default 0: automatic)");
  std::string plateau;
  app.add_option("--plateau", plateau, "plateau range lo,hi of h (default 0.3,0.7)");
  std::string export_dir;
  app.add_option("--export-csv", export_dir,
                 "write replicate 0 as <dir>/wall.csv and <dir>/section.csv (the `janssen estimate` inputs) and exit");
  std::string sets_text, depths_text;
  app.add_option("--sets", sets_text,
                 "coverage-table mode: comma list of parameter sets e1.21, e2.25, e3.00, e4.00 (the paper's Tables 2-3)");
  app.add_option("--depths", depths_text, "coverage-table mode: comma list of fill depths in units of R (default 5,10,20)");
  std::string dump_path;
  app.add_option("--dump", dump_path,
                 "write one CSV line per silo and quantity (set, depth, replicate, quantity, truth, value, se, lower, upper)");
  CLI11_PARSE(app, argc, argv);
  std::FILE* dump = nullptr;
  if (!dump_path.empty()) {
    dump = std::fopen(dump_path.c_str(), "w");
    if (!dump) {
      std::fprintf(stderr, "validate_estimation: --dump %s: cannot open the file for writing\n", dump_path.c_str());
      return 2;
    }
    std::fprintf(dump, "set,depth,replicate,quantity,truth,value,se,lower,upper\n");
  }
  if (quick && app.count("--replicates") == 0) replicates = 100;
  if (quick && app.count("--interval-samples") == 0) interval_samples = 39;  // order statistics 1 and 39: 2.5% tails
  if (quick && app.count("--depth") == 0) depth = 5;  // shallow, where the interval method matters (and cheap)
  if (tolerance < 0) tolerance = quick ? 0.08 : 0.03;

  SyntheticSiloOptions truth;
  truth.depth = depth;
  if (!export_dir.empty()) return export_csv(export_dir, truth, seed);
  Options options;
  options.gof_h = {};                    // goodness of fit is not part of this validation,
  options.verdict.bootstrap_samples = 0;  // nor the fit verdict (tested in tests/estimation)
  options.top_layer = 0;                  // synthetic silos have no hydrostatic top layer
  if (mu_I_method == "sd") options.scan.friction_ratio = FrictionRatioMethod::sd_ratio;
  if (mu_I_method == "mle") options.scan.friction_ratio = FrictionRatioMethod::gamma_intensities;
  options.prediction_points = 2;
  options.scan.jackknife_blocks = jackknife_blocks;
  if (!plateau.empty()) {
    const std::vector<std::string> p = split(plateau);
    if (p.size() != 2) {
      std::fprintf(stderr, "validate_estimation: --plateau %s: expected lo,hi\n", plateau.c_str());
      return 2;
    }
    options.scan.plateau_lo = std::stod(p[0]);
    options.scan.plateau_hi = std::stod(p[1]);
  }
  options.validate();
  options.intervals.method = interval_method == "jackknife" ? IntervalMethod::jackknife : IntervalMethod::bootstrap_t;
  options.intervals.bootstrap_samples = interval_samples;
  options.intervals.seed = interval_seed;
  options.intervals.shear_world = shear_world == "on";
  if (!sets_text.empty()) {
    const int status = table_mode(sets_text, depths_text, replicates, seed, options, dump);
    if (dump) std::fclose(dump);
    return status;
  }

  const Cell c = run_cell(truth, replicates, seed, options, dump);
  const int n = replicates - c.failures;
  std::printf("validate_estimation: %d synthetic silos (depth %g R, cell %g, sections every %g), seeds %llu..%llu, %.1f s\n",
              replicates, depth, truth.cell, truth.section_spacing, static_cast<unsigned long long>(seed),
              static_cast<unsigned long long>(seed + replicates - 1), c.seconds);
  std::printf("truth: kappa_K = %g, I_K = %g, mu_m = %g, mu_I = %g (paper e = 1.21); mu_I method %s; intervals %s; "
              "failed replicates: %d\n",
              truth.kappa_K, truth.I_K, truth.mu_m, truth.mu_I, mu_I_method.c_str(), interval_method.c_str(), c.failures);
  print_cell(c, n);
  bool ok = n > 0 && c.failures <= replicates / 100;
  for (int q = 0; q < 5; ++q) ok = ok && std::abs(row_of(c, q).coverage - 0.95) <= tolerance;
  std::printf("coverage required: 95%% +- %.1f points for kappa_K, I_K, mu_m, mu_I, alpha: %s\n", 100 * tolerance,
              ok ? "PASS" : "FAIL");
  if (dump) std::fclose(dump);
  return ok ? 0 : 1;
}
