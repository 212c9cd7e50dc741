// Coverage of the default 95% intervals (bootstrap-t, B = 199) on silos drawn from the model, at a
// shallow cell where the jackknife's t intervals covered 83-92% (docs/estimation.md). Label `long`.
#include <catch2/catch.hpp>

#include <cmath>

#include "janssen/estimation/procedure.hpp"
#include "janssen/estimation/synthetic.hpp"
#include "janssen/noise_parameters.hpp"

using namespace janssen::estimation;

TEST_CASE("estimate: over 200 silos at depth 10 R the bootstrap-t intervals cover within 3 binomial SE of 95%",
          "[estimation][bootstrap][long]") {
  SyntheticSiloOptions truth;  // the paper's e = 2.25 values
  truth.kappa_K = 0.70;
  truth.I_K = 0.15;
  truth.mu_m = 0.412;
  truth.mu_I = 0.528;
  truth.depth = 10;
  const janssen::NoiseParameters p = janssen::NoiseParameters::from_paper(truth.kappa_K, truth.I_K, truth.mu_m, truth.mu_I);
  const double true_value[8] = {truth.kappa_K, truth.I_K, truth.mu_m, truth.mu_I, 1 / p.P1(), p.kappa(), p.intensity(), p.lambda()};
  const char* names[8] = {"kappa_K", "I_K", "mu_m", "mu_I", "alpha", "kappa", "intensity", "lambda"};
  Options o;
  o.top_layer = 0;
  o.gof_h = {};
  o.verdict.bootstrap_samples = 0;
  o.prediction_points = 2;
  const int n = 200;
  int covered[8] = {}, estimated = 0;
  for (int r = 0; r < n; ++r) {
    SyntheticSiloOptions t = truth;
    t.seed = 20270101 + static_cast<std::uint64_t>(r);  // not the seeds of the docs' table
    const SyntheticSilo silo = synthetic_silo(t);
    Options rep = o;
    rep.intervals.seed = o.intervals.seed + static_cast<std::uint64_t>(r);
    const Summary s = estimate(silo.wall, silo.sections, rep);
    if (!s.have_parameters) continue;
    ++estimated;
    REQUIRE(s.interval_method == IntervalMethod::bootstrap_t);
    const Estimate e[8] = {s.kappa_K, s.I_K, s.mu_m, s.mu_I, s.alpha, s.kappa, s.intensity, s.lambda};
    for (int q = 0; q < 8; ++q) covered[q] += e[q].lower <= true_value[q] && true_value[q] <= e[q].upper;
  }
  REQUIRE(estimated >= n - 2);
  const double tolerance = 3 * std::sqrt(0.95 * 0.05 / estimated);  // 4.6 points at 200
  for (int q = 0; q < 8; ++q) {
    INFO(names[q] << ": " << covered[q] << " of " << estimated);
    CHECK(std::abs(static_cast<double>(covered[q]) / estimated - 0.95) <= tolerance);
  }
}
