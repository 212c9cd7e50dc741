// Numerical stress: extreme noise, tiny cell shapes, stiff CVODE cells, deep silos.
// Property checked: every S is finite and in [0, x] (0 <= S(x) <= x holds pathwise), and
// failures surface as exceptions, never as NaN.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "janssen/mc/cvode.hpp"
#include "janssen/mc/estimators.hpp"
#include "janssen/mc/grid.hpp"
#include "janssen/mc/jump_series.hpp"

using namespace janssen;
using namespace janssen::mc;

namespace {
void check_paths(const PathSolver& s, std::uint64_t paths) {
  auto ws = s.make_workspace();
  std::vector<double> out(s.depths().size());
  for (std::uint64_t i = 0; i < paths; ++i) {
    s.solve_path(*ws, 17, i, out.data());
    for (std::size_t j = 0; j < out.size(); ++j) {
      INFO(s.name() << " path " << i << " depth " << s.depths()[j] << " S " << out[j]);
      REQUIRE(std::isfinite(out[j]));
      REQUIRE(out[j] >= 0);
      REQUIRE(out[j] <= s.depths()[j] * (1 + 1e-12));
    }
  }
}
}  // namespace

TEST_CASE("stress: grid and series paths stay finite and in [0, x] for lambda from 1e-3 to 1e7",
          "[janssen][montecarlo]") {
  for (double lambda : {1e-3, 1e-2, 1.0, 1e2, 1e4, 1e7}) {
    for (double kappa : {0.05, 5.0}) {
      const auto p = NoiseParameters::from_kappa_lambda(kappa, lambda);
      check_paths(GridSolver(p, {1e-3, 1, 20}, GridOptions{0.1}), 200);
      JumpSeriesOptions o;
      o.bias_tolerance = 0.5;  // lambda = 1e7 needs ~1e6 jumps per unit depth even so
      check_paths(JumpSeriesSolver(p, {1e-3, 0.05}, o), 3);
    }
  }
}

TEST_CASE("stress: cell shapes down to 1e-8 give finite, nonnegative S", "[janssen][montecarlo]") {
  // a d = kappa lambda d = 1e-8: almost every increment underflows to 0 (S grows by d).
  const auto p = NoiseParameters::from_kappa_lambda(0.01, 1e-3);  // a = 1e-5
  check_paths(GridSolver(p, {1e-3, 0.5}, GridOptions{1e-3}), 50);
  const auto q = NoiseParameters::from_kappa_lambda(1e-4, 1e-2);  // a = 1e-6, d = 1e-2: shape 1e-8
  check_paths(GridSolver(q, {1, 10}, GridOptions{1e-2}), 50);
}

TEST_CASE("stress: depths up to 1e3 give finite S for series, grid and Richardson", "[janssen][montecarlo]") {
  const auto p = NoiseParameters::from_kappa_lambda(0.297, 6.577162629757786);
  check_paths(GridSolver(p, {1, 100, 1000}, GridOptions{0.5}), 20);
  check_paths(JumpSeriesSolver(p, {1, 100, 1000}), 20);
  MomentRequest q;
  q.depths = {1000};
  RunOptions o;
  o.max_paths = 2000;
  const auto r = run_richardson(GridSolver(p, {1000}, GridOptions{1.0}), q, o);
  CHECK(std::isfinite(r.mean[0].value));
  CHECK(std::isfinite(r.variance[0].se));
  // S(1000) is at its stationary law: the mean is alpha = 1/P1 within 5 SE.
  CHECK(std::abs(r.mean[0].value - 1 / p.P1()) < 5 * r.mean[0].se);
}

TEST_CASE("stress: stiff CVODE cells (G d up to 1e6) stay finite and nonnegative", "[janssen][montecarlo]") {
  // kappa = 1e4 with noisy lambda: G per cell spans many decades, S ~ 1/G in heavy cells.
  const auto p = NoiseParameters::from_kappa_lambda(1e4, 0.5);
  CvodeOptions co;
  co.cell = 0.1;
  co.rtol = 1e-6;
  co.atol = 1e-14;
  check_paths(CvodeSolver(p, {0.5, 2}, co), 30);
  const auto det = NoiseParameters::from_kappa_lambda(1e5, std::numeric_limits<double>::infinity());
  CvodeSolver stiff(det, {1.0}, co);
  auto ws = stiff.make_workspace();
  double out[1];
  stiff.solve_path(*ws, 1, 0, out);
  CHECK(out[0] == Approx(1e-5).epsilon(1e-5));  // S -> 1/kappa
}

TEST_CASE("stress: an unreachable series tolerance or jump rate is an error, not a NaN", "[janssen][montecarlo]") {
  const auto p = NoiseParameters::from_kappa_lambda(5.0, 1e7);
  JumpSeriesOptions o;
  o.bias_tolerance = 1e-6;  // needs ~5e7 * 7 jumps per unit depth
  CHECK_THROWS_AS(JumpSeriesSolver(p, {1.0}, o), std::domain_error);
}

TEST_CASE("stress: control and randomized-truncation series paths stay finite and in [0, x] for lambda 1e-3 to 1e7",
          "[janssen][montecarlo]") {
  for (double lambda : {1e-3, 1.0, 1e4, 1e7}) {
    for (double kappa : {0.05, 5.0}) {
      const auto p = NoiseParameters::from_kappa_lambda(kappa, lambda);
      JumpSeriesOptions o;
      o.bias_tolerance = 0.5;
      o.max_level = lambda > 1e3 ? 3 : 30;  // dense jumps: keep the top levels affordable
      const JumpSeriesSolver s(p, {1e-3, 0.05, lambda > 1e3 ? 0.1 : 20.0}, o);
      const std::size_t n = s.depths().size();
      std::vector<double> out(n), control(n), rows((static_cast<std::size_t>(s.max_level()) + 1) * n);
      for (std::uint64_t i = 0; i < 3; ++i) {
        s.solve_path_control(17, i, out.data(), control.data());
        const int N = s.solve_path_levels(17, i, rows.data());
        REQUIRE(N >= 0);
        REQUIRE(N <= s.max_level());
        for (std::size_t j = 0; j < n; ++j) {
          const double x = s.depths()[j] * (1 + 1e-12);
          INFO("lambda " << lambda << " kappa " << kappa << " path " << i << " depth " << s.depths()[j]);
          REQUIRE((std::isfinite(control[j]) && control[j] >= 0 && control[j] <= x));
          for (int k = 0; k <= N; ++k) {
            const double v = rows[static_cast<std::size_t>(k) * n + j];
            REQUIRE((std::isfinite(v) && v >= 0 && v <= x));
          }
        }
      }
    }
  }
}
