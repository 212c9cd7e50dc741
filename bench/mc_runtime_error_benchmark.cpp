// Run time against error of the Monte Carlo solvers at the paper point (e = 1.21: kappa = 0.2970,
// I = 0.04516) for E S(10), Var S(10) and Var M_0.5(5). Error = RMSE over R independent
// replications (seeds 1..R) against the closed forms; time = median wall time of a replication
// (and its process CPU time). Jump series plain, with the control variate (series-cv) and with
// randomized truncation (series-rg). Also: CVODE cost per cell next to the exact update's, the
// 2-thread speed-up, and the time for the jump series (plain and control variate, 1 and 2
// threads) to reach a relative SE of 1e-3 on Var S(10).
// Usage: mc_runtime_error_benchmark [out.csv]   (default: mc_runtime_error.csv beside the executable)
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "janssen/mc/cvode.hpp"
#include "janssen/mc/estimators.hpp"
#include "janssen/mc/grid.hpp"
#include "janssen/mc/jump_series.hpp"
#include "janssen/moments.hpp"

using namespace janssen;

namespace {

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

std::string loadavg() {
  std::ifstream f("/proc/loadavg");
  std::string s;
  std::getline(f, s);
  return s;
}

struct Timed {
  mc::MonteCarloResult r;
  double wall, cpu;
};

Timed timed(const std::function<mc::MonteCarloResult()>& run) {
  const double c0 = cpu_seconds();
  const auto t0 = std::chrono::steady_clock::now();
  Timed t{run(), 0, 0};
  t.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  t.cpu = cpu_seconds() - c0;
  return t;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

int main(int argc, char** argv) {
  // Default: beside the executable (build/bench/), whatever the working directory.
  const std::string out = argc > 1 ? std::string(argv[1])
                                   : (std::filesystem::path(argv[0]).parent_path() / "mc_runtime_error.csv").string();
  const NoiseParameters p = NoiseParameters::from_kappa_intensity(0.2970, 0.04516);
  mc::MomentRequest req;
  req.depths = {5, 10};
  req.windows = {0.5};
  const std::vector<double> obs = req.observation_depths();
  const double exact[3] = {mean(p, 10), variance(p, 10), window_variance(p, 5, 0.5)};
  const char* names[3] = {"E S(10)", "Var S(10)", "Var M_0.5(5)"};
  auto values = [](const mc::MonteCarloResult& r, int q) {
    return q == 0 ? r.mean[1] : q == 1 ? r.variance[1] : r.window_variance[0][0];
  };

  std::ofstream csv(out);
  if (!csv) {
    std::fprintf(stderr, "mc_runtime_error_benchmark: cannot open %s for writing\n", out.c_str());
    return 1;
  }
  csv << "solver,setting,threads,paths,wall_s,cpu_s,quantity,exact,estimate,se,rmse,replications\n";
  std::printf("mc_runtime_error_benchmark: paper point kappa 0.2970, I 0.04516 (lambda %.6g); load average at start: %s\n",
              p.lambda(), loadavg().c_str());
  std::printf("%-7s %-14s %3s %9s %9s %9s  %-13s %11s %11s %11s\n", "solver", "setting", "thr", "paths", "wall_s",
              "cpu_s", "quantity", "estimate", "mean SE", "RMSE");

  // One sweep point: R replications of `run(seed)`.
  auto sweep = [&](const std::string& solver, const std::string& setting, int threads, int R,
                   const std::function<mc::MonteCarloResult(std::uint64_t seed)>& run) {
    std::vector<double> walls, cpus;
    double err2[3] = {0, 0, 0}, se[3] = {0, 0, 0}, est[3] = {0, 0, 0};
    std::uint64_t paths = 0;
    for (int rep = 1; rep <= R; ++rep) {
      const Timed t = timed([&] { return run(static_cast<std::uint64_t>(rep)); });
      walls.push_back(t.wall);
      cpus.push_back(t.cpu);
      paths = t.r.paths;
      for (int q = 0; q < 3; ++q) {
        const mc::Estimate e = values(t.r, q);
        err2[q] += (e.value - exact[q]) * (e.value - exact[q]) / R;
        se[q] += e.se / R;
        est[q] += e.value / R;
      }
    }
    for (int q = 0; q < 3; ++q) {
      const double rmse = std::sqrt(err2[q]);
      std::printf("%-7s %-14s %3d %9llu %9.4f %9.4f  %-13s %11.6g %11.3g %11.3g\n", solver.c_str(), setting.c_str(),
                  threads, static_cast<unsigned long long>(paths), median(walls), median(cpus), names[q], est[q], se[q],
                  rmse);
      csv << solver << ',' << setting << ',' << threads << ',' << paths << ',' << median(walls) << ',' << median(cpus)
          << ',' << names[q] << ',' << exact[q] << ',' << est[q] << ',' << se[q] << ',' << rmse << ',' << R << '\n';
    }
    std::fflush(stdout);
  };

  // Every run: 2 threads, the given seed and path budget.
  auto options = [](std::uint64_t seed, std::uint64_t paths) {
    mc::RunOptions o;
    o.threads = 2;
    o.seed = seed;
    o.max_paths = paths;
    return o;
  };
  // Jump series (bias tolerance 3e-4 relative, below every SE reached here).
  mc::JumpSeriesOptions so;
  so.bias_tolerance = 3e-4;
  const mc::JumpSeriesSolver series(p, obs, so);
  for (std::uint64_t n : {2000ull, 8000ull, 32000ull, 128000ull, 512000ull, 2048000ull})
    sweep("series", "bias 3e-4", 2, 4, [&](std::uint64_t seed) {
      const mc::RunOptions o = options(seed, n);
      return mc::run_monte_carlo(series, req, o);
    });
  // Control variate (coarser truncation at ell / 2 of the same path) and randomized truncation.
  for (std::uint64_t n : {2000ull, 8000ull, 32000ull, 128000ull, 512000ull})
    sweep("series-cv", "bias 3e-4", 2, 4, [&](std::uint64_t seed) {
      const mc::RunOptions o = options(seed, n);
      return mc::run_control_variate(series, req, o);
    });
  for (std::uint64_t n : {2000ull, 8000ull, 32000ull, 128000ull, 512000ull})
    sweep("series-rg", "base 3e-4", 2, 4, [&](std::uint64_t seed) {
      const mc::RunOptions o = options(seed, n);
      return mc::run_randomized_truncation(series, req, o);
    });
  // Grid with N ~ d^-2 (bias and SE shrink together).
  for (double d : {0.8, 0.4, 0.2, 0.1}) {
    const mc::GridSolver grid(p, obs, mc::GridOptions{d});
    const auto n = static_cast<std::uint64_t>(4000 * (0.8 / d) * (0.8 / d));
    sweep("grid", "d " + std::to_string(d).substr(0, 4), 2, 4, [&](std::uint64_t seed) {
      const mc::RunOptions o = options(seed, n);
      return mc::run_monte_carlo(grid, req, o);
    });
  }
  // Multilevel, adaptive for a target RMSE on Var S(10).
  for (double eps : {0.02, 0.01, 0.005, 0.0025, 0.00125}) {
    sweep("mlmc", "eps " + std::to_string(eps).substr(0, 6), 2, 3, [&](std::uint64_t seed) {
      const mc::RunOptions o = options(seed, 100000000);
      mc::MlmcOptions mo;
      mo.coarse_cell = 0.5;
      mo.target_rmse = eps;
      mo.target = mc::TargetQuantity::variance;
      mo.pilot_paths = 500;
      return mc::run_mlmc(p, req, mo, o);
    });
  }
  // CVODE (cells 0.1, rtol 1e-6).
  mc::CvodeOptions co;
  co.cell = 0.1;
  co.rtol = 1e-6;
  co.atol = 1e-12;
  const mc::CvodeSolver cvode(p, obs, co);
  for (std::uint64_t n : {100ull, 400ull, 1600ull})
    sweep("cvode", "d 0.1", 2, 2, [&](std::uint64_t seed) {
      const mc::RunOptions o = options(seed, n);
      return mc::run_monte_carlo(cvode, req, o);
    });

  // Cost per cell, one thread: CVODE against the exact cell update on the same cells.
  {
    const mc::GridSolver grid(p, obs, mc::GridOptions{0.1});
    const double cells = static_cast<double>(grid.boundaries().size() - 1);
    mc::RunOptions o;
    o.threads = 1;
    o.max_paths = 20000;
    const Timed g = timed([&] { return mc::run_monte_carlo(grid, req, o); });
    o.max_paths = 200;
    const Timed c = timed([&] { return mc::run_monte_carlo(cvode, req, o); });
    const double g_cell = g.cpu / (20000 * cells), c_cell = c.cpu / (200 * cells);
    std::printf("cost per cell (1 thread, CPU time): exact update %.3g s, CVODE %.3g s, ratio %.0f\n", g_cell, c_cell,
                c_cell / g_cell);
    csv << "cell_cost,exact update,1,20000," << g.wall << ',' << g.cpu << ",per cell," << g_cell << ",,,,1\n";
    csv << "cell_cost,cvode,1,200," << c.wall << ',' << c.cpu << ",per cell," << c_cell << ",,,,1\n";
  }
  // Thread speed-up of the jump series at 500000 paths (median of 3).
  {
    double w[3], c[3];
    for (int threads : {1, 2}) {
      std::vector<double> ws, cs;
      for (int rep = 0; rep < 3; ++rep) {
        mc::RunOptions o;
        o.threads = threads;
        o.max_paths = 500000;
        const Timed t = timed([&] { return mc::run_monte_carlo(series, req, o); });
        ws.push_back(t.wall);
        cs.push_back(t.cpu);
      }
      w[threads] = median(ws);
      c[threads] = median(cs);
    }
    std::printf("series 500000 paths: 1 thread %.3f s wall (%.3f s CPU), 2 threads %.3f s wall (%.3f s CPU): "
                "speed-up %.2f, CPU-time ratio %.2f\n", w[1], c[1], w[2], c[2], w[1] / w[2], c[1] / c[2]);
    csv << "speedup,series,1,500000," << w[1] << ',' << c[1] << ",,,,,,3\n";
    csv << "speedup,series,2,500000," << w[2] << ',' << c[2] << ",,,,,,3\n";
  }
  // Jump series to a relative SE of 1e-3 on Var S(10): truncation bias <= 1/4 of it (2.5e-4),
  // plain and with the control variate, 1 and 2 threads (the CLI runs of docs/benchmarks.md).
  {
    mc::MomentRequest vreq;
    vreq.depths = {10};
    vreq.windows = {0.5};
    mc::JumpSeriesOptions vo;
    vo.bias_tolerance = 2.5e-4;
    const mc::JumpSeriesSolver vs(p, vreq.observation_depths(), vo);
    for (const char* kind : {"plain", "control"})
      for (int threads : {1, 2}) {
        mc::RunOptions o;
        o.threads = threads;
        o.max_paths = 20000000;
        o.target_se = 1e-3;
        o.target_relative = true;
        o.target = mc::TargetQuantity::variance;
        const bool cv = std::string(kind) == "control";
        const Timed t = timed([&] { return cv ? mc::run_control_variate(vs, vreq, o) : mc::run_monte_carlo(vs, vreq, o); });
        std::printf("series (%s) to relative SE 1e-3 on Var S(10), %d thread(s): %llu paths, wall %.3f s, CPU %.3f s, "
                    "Var S(10) = %.6g +- %.3g (exact %.6g; %s)\n", kind, threads,
                    static_cast<unsigned long long>(t.r.paths), t.wall, t.cpu, t.r.variance[0].value,
                    t.r.variance[0].se, exact[1], t.r.message.c_str());
        csv << "target,series " << kind << " rel SE 1e-3," << threads << ',' << t.r.paths << ',' << t.wall << ','
            << t.cpu << ",Var S(10)," << exact[1] << ',' << t.r.variance[0].value << ',' << t.r.variance[0].se
            << ",,1\n";
      }
  }
  std::printf("load average at end: %s\nCSV: %s\n", loadavg().c_str(), out.c_str());
  return csv ? 0 : 1;
}
