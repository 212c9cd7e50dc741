// validate_moments: Monte Carlo against the closed forms on a grid of parameter points.
//
// Points: the paper's four (Tables 2 and 3), lambda = 1e4 (nearly
// deterministic), lambda = 0.01 (very noisy), kappa = 2 with lambda = 0.5. Depths 0.1 to 20,
// windows h = 0.2, 0.5, 0.8. For each solver (jump series: plain, randomized truncation, control
// variate; grid with Richardson extrapolation; multilevel grid; CVODE) every quantity gets z = (MC - closed form) / SE. The grid scheme's
// first-order mean bias is checked separately with plain cells of size d = 1 against its exact
// expectation beta(d) E S and its first-order coefficient -a[(lambda + 1/2) log1p(1/lambda) - 1].
// All |z| share one threshold k = Phi^{-1}(1 - alpha / (2 M)) for M checks (Bonferroni), so the
// family-wise false-alarm rate is at most alpha. Exit status 1 if any |z| > k, 2 on bad usage.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <boost/math/distributions/normal.hpp>
#include <boost/math/special_functions/expint.hpp>
#include <fmt/format.h>

#include "janssen/mc/cvode.hpp"
#include "janssen/mc/estimators.hpp"
#include "janssen/mc/grid.hpp"
#include "janssen/mc/jump_series.hpp"
#include "janssen/moments.hpp"
#include "janssen/noise_parameters.hpp"
#include "cli_common.hpp"
#include "progress.hpp"

using namespace janssen;

namespace {

struct Point {
  std::string name;
  NoiseParameters p;
};

struct Check {
  std::string point, solver, quantity;
  double closed, mc, se, z, skew;
  double events;  // expected number of paths with a jump > eps in the interval the quantity hinges on
  bool tested() const { return std::abs(skew) <= 0.2 && events >= 100; }
};

// z is compared with the normal threshold only where the estimator is close to normal: the
// skewness of its sampling distribution at most 0.2, and at least 100 paths expected to carry a
// jump larger than eps = min(0.01, 0.1 / lambda) in the interval the quantity hinges on (x for
// moments of S(x), min(x_i) for a covariance, h for a window). Jumps > eps arrive at rate
// nu = a E1(lambda eps) per unit depth. Rare-event estimates (shallow depths at lambda = 0.01,
// where a handful of paths carry a jump, and whose sample skewness misses unseen events) are
// listed but not tested.
double jump_events(const NoiseParameters& p, std::uint64_t paths, double length) {
  if (p.deterministic()) return INFINITY;
  const double eps = std::min(0.01, 0.1 / p.lambda());
  const double nu = p.shape_rate() * boost::math::expint(1, p.lambda() * eps);
  return static_cast<double>(paths) * -std::expm1(-nu * length);
}

struct Config {
  std::uint64_t series_paths, series_paths_dense, series_paths_sparse, grid_paths, mlmc_paths, cvode_paths, bias_paths;
  double mlmc_rel_rmse;  // multilevel target RMSE relative to E S(deepest depth)
  std::vector<double> depths, cvode_depths;
  std::size_t cvode_points;  // CVODE on the first n points of cvode_order
};

double z_of(double mc, double closed, double se) {
  if (se > 0) return (mc - closed) / se;
  return mc == closed ? 0.0 : INFINITY;
}

void add_result(std::vector<Check>& out, const Point& pt, const mc::MonteCarloResult& r) {
  const NoiseParameters& p = pt.p;
  // Multilevel: level 0 carries the estimate.
  const std::uint64_t n = r.level_paths.empty() ? r.paths : r.level_paths[0];
  auto add = [&](const std::string& q, double closed, const mc::Estimate& e, double length) {
    out.push_back({pt.name, r.solver, q, closed, e.value, e.se, z_of(e.value, closed, e.se), e.skewness,
                   jump_events(p, n, length)});
  };
  const std::size_t nd = r.depths.size();
  for (std::size_t j = 0; j < nd; ++j) {
    const double x = r.depths[j];
    add(fmt::format("E S({:g})", x), mean(p, x), r.mean[j], x);
    add(fmt::format("Var S({:g})", x), variance(p, x), r.variance[j], x);
    for (std::size_t w = 0; w < r.windows.size(); ++w) {
      const double h = r.windows[w];
      add(fmt::format("E M_{:g}({:g})", h, x), window_mean(p, x, h), r.window_mean[w][j], h);
      add(fmt::format("Var M_{:g}({:g})", h, x), window_variance(p, x, h), r.window_variance[w][j], h);
    }
    for (std::size_t k = 0; k < r.raw_moments.size(); ++k)
      add(fmt::format("E S({:g})^{}", x, k + 1), raw_moment(p, x, static_cast<int>(k + 1)), r.raw_moments[k][j], x);
  }
  for (std::size_t i = 0; i < r.covariance.size(); ++i)
    for (std::size_t j = i + 1; j < r.covariance.size(); ++j)
      add(fmt::format("Cov(S({:g}), S({:g}))", r.depths[i], r.depths[j]), covariance(p, r.depths[i], r.depths[j]),
          r.covariance[i][j], std::min(r.depths[i], r.depths[j]));
}

}  // namespace

// Over 80 lines: the list of solver runs, each with the settings its comment explains, reads as one table.
int main(int argc, char** argv) {
  CLI::App app{"validate_moments: Monte Carlo solvers against the closed-form moments"};
  bool quick = false;
  double alpha = 0.01;
  std::uint64_t seed = 20261213;
  int threads = 2;
  std::string csv, only;
  bool quiet = false;
  app.add_flag("--quick", quick, "small path counts (under a minute on 2 cores); CVODE on 3 points, depths <= 5");
  app.add_option("--alpha", alpha, "family-wise false-alarm rate")->capture_default_str()->check(janssen::cli::check_option::range(1e-12, 0.5));
  app.add_option("--seed", seed, "random seed")->capture_default_str();
  app.add_option("--threads", threads, "OpenMP threads")->capture_default_str()->check(janssen::cli::check_option::integer_range(1, 256));
  app.add_option("--csv", csv, "also write every check to this CSV file");
  app.add_option("--only", only, "run only the points whose name contains this text (e.g. 'kappa=2')");
  janssen::cli::add_quiet_flag(&app, quiet);
  CLI11_PARSE(app, argc, argv);

  try {
    const auto t_start = std::chrono::steady_clock::now();
    // Paper Tables 2 and 3: kappa = kappa_K mu_m, I = mu_I^2 I_K; lambda = kappa / I.
    const std::vector<Point> points = {
        {"paper e=1.21", NoiseParameters::from_kappa_intensity(0.2970, 0.04516)},
        {"paper e=2.25", NoiseParameters::from_kappa_intensity(0.2884, 0.04182)},
        {"paper e=3.00", NoiseParameters::from_kappa_intensity(0.3664, 0.05133)},
        {"paper e=4.00", NoiseParameters::from_kappa_intensity(0.4481, 0.2773)},
        {"lambda=1e4", NoiseParameters::from_kappa_lambda(0.297, 1e4)},
        {"lambda=0.01", NoiseParameters::from_kappa_lambda(0.297, 0.01)},
        {"kappa=2 lambda=0.5", NoiseParameters::from_kappa_lambda(2.0, 0.5)},
    };
    const std::vector<std::size_t> cvode_order = {0, 6, 4, 1, 2, 3, 5};
    Config cfg;
    if (quick)
      cfg = {20000, 1000, 1000000, 10000, 400000, 400, 20000, 3e-3, {0.1, 0.5, 1, 2, 5, 10, 20}, {0.1, 0.5, 1, 2, 5}, 3};
    else
      cfg = {400000, 20000, 4000000, 200000, 8000000, 4000, 400000, 1.5e-3, {0.1, 0.5, 1, 2, 5, 10, 20},
             {0.1, 0.5, 1, 2, 5, 10, 20}, 7};
    const std::vector<double> windows = {0.2, 0.5, 0.8};

    std::vector<Check> checks;
    std::vector<std::string> notes;
    mc::RunOptions ro;
    ro.seed = seed;
    ro.threads = threads;
    std::size_t selected = 0, points_done = 0;
    for (const Point& pt : points) selected += only.empty() || pt.name.find(only) != std::string::npos ? 1 : 0;
    janssen::cli::ProgressReporter progress("validate_moments", "points", double(selected),
                                            janssen::cli::progress_settings(quiet));
    for (std::size_t ip = 0; ip < points.size(); ++ip) {
      const Point& pt = points[ip];
      if (!only.empty() && pt.name.find(only) == std::string::npos) continue;
      auto step = [&](const char* what) { progress.update(double(points_done), pt.name + ": " + what); };
      step("jump series");
      mc::MomentRequest req;
      req.depths = cfg.depths;
      req.windows = windows;
      req.covariance = true;
      req.max_raw_moment = 3;
      const std::vector<double> obs = req.observation_depths();
      const auto t0 = std::chrono::steady_clock::now();

      // Jump series: truncation bias <= 0.1 x the relative SE of a variance, sqrt(2 / N).
      mc::JumpSeriesOptions so;
      // Dense jumps (lambda > 1e3) are costly; sparse ones (lambda < 0.1) are cheap but rare.
      ro.max_paths = pt.p.lambda() > 1e3   ? cfg.series_paths_dense
                     : pt.p.lambda() < 0.1 ? cfg.series_paths_sparse
                                           : cfg.series_paths;
      so.bias_tolerance = 0.1 * std::sqrt(2.0 / static_cast<double>(ro.max_paths));
      mc::JumpSeriesSolver series(pt.p, obs, so);
      add_result(checks, pt, mc::run_monte_carlo(series, req, ro));
      notes.push_back(fmt::format("{}: series bias tolerance {:.2g}, {:.4g} jumps per unit depth", pt.name,
                                  so.bias_tolerance, series.jump_rate()));

      // Streaming series estimators (no raw moments; skewness not computed, so points with
      // lambda < 0.1, whose rare-jump estimates the skewness rule screens, are left out):
      // randomized truncation (unbiased), and the control variate with a bias tolerance 10x
      // tighter (its SE is several times smaller, docs/benchmarks.md).
      if (pt.p.lambda() >= 0.1) {
        mc::MomentRequest sreq = req;
        sreq.max_raw_moment = 0;
        step("series randomized and control variate");
        add_result(checks, pt, mc::run_randomized_truncation(series, sreq, ro));
        mc::JumpSeriesOptions co = so;
        co.bias_tolerance = 0.1 * so.bias_tolerance;
        add_result(checks, pt, mc::run_control_variate(mc::JumpSeriesSolver(pt.p, obs, co), sreq, ro));
      }

      // Grid with Richardson extrapolation: cells 0.1 and 0.05, graded near the surface
      // (cell ~ 0.05 x below x = 2) so that x = 0.1 and h = 0.2 span many cells.
      step("grid + Richardson");
      mc::GridOptions go;
      go.cell = 0.1;
      go.surface_grading = 0.05;
      ro.max_paths = cfg.grid_paths;
      add_result(checks, pt, mc::run_richardson(mc::GridSolver(pt.p, obs, go), req, ro));

      // Multilevel, adaptive (Giles): d_0 = 0.4 (graded as above), levels added until the bias
      // estimate of E S(20) is below eps / sqrt(2), samples N_l from V_l and C_l for RMSE eps;
      // eps = mlmc_rel_rmse x E S(20) (closed form used only as the scale of the target).
      step("multilevel");
      mc::MlmcOptions mo;
      mo.coarse_cell = 0.4;
      mo.surface_grading = 0.1;
      mo.min_levels = 3;
      mo.max_levels = 12;
      mo.pilot_paths = 1000;
      mo.target = mc::TargetQuantity::mean;
      mo.target_rmse = cfg.mlmc_rel_rmse * mean(pt.p, req.depths.back());
      ro.max_paths = cfg.mlmc_paths;
      mc::MomentRequest mreq = req;
      mreq.max_raw_moment = 0;
      const mc::MonteCarloResult mr = mc::run_mlmc(pt.p, mreq, mo, ro);
      add_result(checks, pt, mr);
      {
        std::string lv;
        for (auto n : mr.level_paths) lv += " " + std::to_string(n);
        notes.push_back(fmt::format("{}: multilevel target RMSE {:.3g} on E S({:g}): {} levels, paths per level{}; "
                                    "bias estimate {:.3g}; {}", pt.name, mo.target_rmse, req.depths.back(),
                                    mr.level_paths.size(), lv, mr.bias_estimate, mr.message));
      }

      // CVODE (cells 0.05 graded as above, rtol 1e-6) on a subset in quick mode.
      bool run_cvode = false;
      for (std::size_t k = 0; k < cfg.cvode_points; ++k) run_cvode = run_cvode || cvode_order[k] == ip;
      if (run_cvode) {
        step("CVODE");
        mc::MomentRequest creq = req;
        creq.depths = cfg.cvode_depths;
        mc::CvodeOptions co;
        co.cell = 0.05;
        co.surface_grading = 0.05;
        co.rtol = 1e-6;
        co.atol = 1e-12;
        ro.max_paths = cfg.cvode_paths;
        add_result(checks, pt, mc::run_monte_carlo(mc::CvodeSolver(pt.p, creq.observation_depths(), co), creq, ro));
      }

      // Grid first-order bias: plain cells d = 1, E S_N = beta(d) E S(x) exactly at grid points.
      {
        step("grid d = 1 bias");
        const double d = 1.0;
        mc::MomentRequest breq;
        breq.depths = {1, 2, 5, 10, 20};
        ro.max_paths = cfg.bias_paths;
        const auto r = mc::run_monte_carlo(mc::GridSolver(pt.p, breq.depths, mc::GridOptions{d}), breq, ro);
        const double beta = mc::GridSolver::mean_bias_factor(pt.p, d);
        for (std::size_t j = 0; j < breq.depths.size(); ++j) {
          const double x = breq.depths[j], es = mean(pt.p, x);
          checks.push_back({pt.name, "grid d=1", fmt::format("E S({:g}) = beta(1) E S", x), beta * es, r.mean[j].value,
                            r.mean[j].se, z_of(r.mean[j].value, beta * es, r.mean[j].se), r.mean[j].skewness,
                            jump_events(pt.p, r.paths, x)});
        }
        // Coefficient estimate at x = 20 against the exact (beta - 1)/d and the first-order one.
        const double es = mean(pt.p, 20.0), c_hat = (r.mean[4].value / es - 1) / d, c_se = r.mean[4].se / (es * d);
        const double c_exact = (beta - 1) / d, c1 = mc::GridSolver::mean_bias_coefficient(pt.p);
        checks.push_back({pt.name, "grid d=1", "(beta-1)/d from E S(20)", c_exact, c_hat, c_se,
                          z_of(c_hat, c_exact, c_se), r.mean[4].skewness, jump_events(pt.p, r.paths, 20.0)});
        notes.push_back(fmt::format("{}: grid mean bias coefficient: first order {:.5g}, exact at d = 1 {:.5g}, "
                                    "Monte Carlo {:.5g} +- {:.2g} ({:.1f} SE from 0)",
                                    pt.name, c1, c_exact, c_hat, c_se, c_hat / c_se));
      }
      progress.update(double(++points_done), pt.name + ": done");
      notes.push_back(fmt::format("{}: lambda {:.6g}, kappa {:.6g}, {:.1f} s", pt.name, pt.p.lambda(), pt.p.kappa(),
                                  std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()));
      std::fflush(stdout);
    }
    progress.finish();

    std::size_t tested = 0;
    for (const Check& c : checks) tested += c.tested();
    const double M = static_cast<double>(tested);
    const double k = boost::math::quantile(boost::math::complement(boost::math::normal(), alpha / (2 * M)));
    std::size_t failures = 0;
    std::string last;
    for (const Check& c : checks) {
      const std::string table = c.point + " / " + c.solver;
      if (table != last) {
        fmt::print("\n== {}\n{:<28} {:>15} {:>15} {:>11} {:>8} {:>7}\n", table, "quantity", "closed form", "Monte Carlo",
                   "SE", "z", "skew");
        last = table;
      }
      const bool test = c.tested();
      const bool bad = test && !(std::abs(c.z) <= k);
      failures += bad;
      fmt::print("{:<28} {:>15.8g} {:>15.8g} {:>11.3g} {:>8.2f} {:>7.3f}{}\n", c.quantity, c.closed, c.mc, c.se, c.z,
                 c.skew, bad ? "  FAIL" : (test ? "" : c.events < 100 ? "  (not tested: rare jumps)" : "  (not tested: skewed)"));
    }
    fmt::print("\n");
    for (const std::string& n : notes) fmt::print("{}\n", n);
    double zmax = 0;
    for (const Check& c : checks)
      if (c.tested()) zmax = std::max(zmax, std::abs(c.z));
    fmt::print("\n{} checks tested ({} listed, {} not tested: estimator skewness > 0.2 or < 100 jump events); family-wise false-alarm "
               "rate alpha = {:g}: threshold |z| <= {:.3f} (Bonferroni); largest tested |z| = {:.3f}; {} failure(s); "
               "mode {}, seed {}, {} thread(s), {:.1f} s\n",
               tested, checks.size(), checks.size() - tested, alpha, k, zmax, failures,
               quick ? "quick" : "full", seed, threads,
               std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count());
    if (!csv.empty()) {
      std::ofstream f(csv);
      f << "point,solver,quantity,closed_form,monte_carlo,se,z,skewness,tested\n";
      for (const Check& c : checks)
        f << '"' << c.point << "\",\"" << c.solver << "\",\"" << c.quantity << "\","
          << fmt::format("{:.17g},{:.17g},{:.17g},{:.6g},{:.4g},{}\n", c.closed, c.mc, c.se, c.z, c.skew,
                         c.tested() ? 1 : 0);
      if (!f) throw std::runtime_error("writing " + csv + " failed");
    }
    fmt::print("{}\n", failures ? "validate_moments: FAILED" : "validate_moments: passed");
    return failures ? 1 : 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "validate_moments: error: %s\n", e.what());
    return 1;
  }
}
