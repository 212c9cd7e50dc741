// Step 3: window scan and plateau estimate, on synthetic silos drawn from the model.
#include <catch2/catch.hpp>

#include <cmath>
#include <stdexcept>

#include "janssen/estimation/synthetic.hpp"
#include "janssen/estimation/window_scan.hpp"

using namespace janssen::estimation;

namespace {

// A deep synthetic silo (depth 400 R) so that the standard errors are a few per cent.
const SyntheticSilo& deep_silo() {
  static const SyntheticSilo silo = [] {
    SyntheticSiloOptions o;
    o.depth = 400;
    o.seed = 11;
    return synthetic_silo(o);
  }();
  return silo;
}

}  // namespace

TEST_CASE("window scan: kappa_K(h), I_K(h) and mu_I(h) are within 4.5 standard errors of the truth at every h",
          "[estimation][statistical]") {
  // 30 comparisons at 4.5 se: family-wise false-alarm rate about 2e-4 (seed fixed).
  const SyntheticSiloOptions truth;
  const auto rows = window_scan(deep_silo().wall, deep_silo().sections);
  REQUIRE(rows.size() == 10);
  for (const ScanRow& r : rows) {
    INFO("h = " << r.h << " " << r.message);
    REQUIRE(r.ok);
    CHECK(r.windows == static_cast<std::size_t>(std::floor(400 / r.h + 1e-9)));
    CHECK(std::abs(r.kappa_K.value - truth.kappa_K) < 4.5 * r.kappa_K.se);
    CHECK(std::abs(r.I_K.value - truth.I_K) < 4.5 * r.I_K.se);
    CHECK(std::abs(r.mu_I.value - truth.mu_I) < 4.5 * r.mu_I.se);
    // k(h) = h kappa_K^2 / I_K grows linearly with h.
    CHECK(std::abs(r.fit.shape - r.h * truth.kappa_K * truth.kappa_K / truth.I_K) < 4.5 * r.fit.shape_se);
  }
}

TEST_CASE("plateau: estimates within 4 jackknife standard errors of the truth, intervals contain the estimate",
          "[estimation][statistical]") {
  const SyntheticSiloOptions truth;
  const Plateau p = plateau_estimate(deep_silo().wall, deep_silo().sections);
  CHECK(p.h_used.size() == 5);
  CHECK(std::abs(p.kappa_K.value - truth.kappa_K) < 4 * p.kappa_K.se);
  CHECK(std::abs(p.I_K.value - truth.I_K) < 4 * p.I_K.se);
  CHECK(std::abs(p.mu_I.value - truth.mu_I) < 4 * p.mu_I.se);
  for (const Estimate& e : {p.kappa_K, p.I_K, p.mu_I}) {
    CHECK(e.lower < e.value);
    CHECK(e.value < e.upper);
    CHECK(e.se > 0);
  }
  CHECK(p.cov[0][1] == Approx(p.cov[1][0]));
}

TEST_CASE("plateau: the paper's sd-ratio estimator of mu_I agrees with the MLE ratio within 4 se",
          "[estimation][statistical]") {
  ScanOptions o;
  o.friction_ratio = FrictionRatioMethod::sd_ratio;
  const Plateau sd = plateau_estimate(deep_silo().wall, deep_silo().sections, o);
  CHECK(std::abs(sd.mu_I.value - SyntheticSiloOptions{}.mu_I) < 4 * sd.mu_I.se);
}

TEST_CASE("window scan: invalid options throw std::invalid_argument naming the field", "[estimation]") {
  ScanOptions o;
  o.h_grid = {};
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("h_grid"));
  o = {};
  o.h_grid = {0.2, 0.1};
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("strictly increasing"));
  o = {};
  o.plateau_lo = 0.75;
  o.plateau_hi = 0.78;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("plateau range"));
  o = {};
  o.jackknife_blocks = 2;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("jackknife_blocks"));
}

TEST_CASE("window scan: automatic mu_I method uses the MLE ratio for shear >= 0 and the sd ratio otherwise; "
          "a failing mu_I keeps the row's kappa_K and I_K",
          "[estimation]") {
  SyntheticSiloOptions so;
  so.depth = 20;
  SyntheticSilo s = synthetic_silo(so);
  CHECK(resolve_friction_ratio(FrictionRatioMethod::automatic, s.wall) == FrictionRatioMethod::gamma_intensities);
  s.wall.shear[0] = -0.5;  // one contact pushing the material down, in the first window
  CHECK(resolve_friction_ratio(FrictionRatioMethod::automatic, s.wall) == FrictionRatioMethod::sd_ratio);
  CHECK(plateau_estimate(s.wall, s.sections).mu_I_method == FrictionRatioMethod::sd_ratio);
  ScanOptions forced;
  forced.friction_ratio = FrictionRatioMethod::gamma_intensities;
  forced.h_grid = {0.5};
  forced.plateau_lo = forced.plateau_hi = 0.5;
  const auto rows = window_scan(s.wall, s.sections, forced);
  REQUIRE(rows.size() == 1);
  CHECK(rows[0].ok);
  CHECK_FALSE(rows[0].mu_I_ok);
  CHECK(rows[0].kappa_K.se > 0);
  CHECK_THAT(rows[0].message, Catch::Contains("sd_ratio"));
}
