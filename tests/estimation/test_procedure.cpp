// Step 8: the whole procedure in one call.
#include <catch2/catch.hpp>

#include <cmath>
#include <stdexcept>

#include "janssen/estimation/procedure.hpp"
#include "janssen/estimation/synthetic.hpp"

using namespace janssen::estimation;

namespace {

const SyntheticSilo& silo() {
  static const SyntheticSilo s = [] {
    SyntheticSiloOptions o;
    o.seed = 99;
    return synthetic_silo(o);
  }();
  return s;
}

}  // namespace

TEST_CASE("estimate: a synthetic silo gives every estimate with a standard error, within 4 se of the truth",
          "[estimation][statistical]") {
  // 5 comparisons at 4 se: false-alarm rate about 3e-4 (seed fixed). Coverage itself is measured by
  // validate_estimation over many silos.
  Options o;
  o.gof.bootstrap_samples = 49;
  o.intervals.bootstrap_samples = 39;  // the default method (bootstrap_t) with fewer silos
  const Summary s = estimate(silo().wall, silo().sections, o);
  INFO(s.message);
  REQUIRE(s.termination == Termination::success);
  REQUIRE(s.have_parameters);
  const SyntheticSiloOptions truth;
  const double alpha_true = 1 / janssen::NoiseParameters::from_paper(truth.kappa_K, truth.I_K, truth.mu_m, truth.mu_I).P1();
  CHECK(std::abs(s.kappa_K.value - truth.kappa_K) < 4 * s.kappa_K.se);
  CHECK(std::abs(s.I_K.value - truth.I_K) < 4 * s.I_K.se);
  CHECK(std::abs(s.mu_I.value - truth.mu_I) < 4 * s.mu_I.se);
  CHECK(std::abs(s.mu_m.value - truth.mu_m) < 4 * s.mu_m.se);
  CHECK(std::abs(s.alpha.value - alpha_true) < 4 * s.alpha.se);
  for (const Estimate& e : {s.kappa_K, s.I_K, s.mu_m, s.mu_I, s.alpha, s.kappa, s.intensity, s.lambda}) {
    CHECK(e.se > 0);
    CHECK(e.lower < e.value);
    CHECK(e.upper > e.value);
  }
  // Relations of section 4.
  CHECK(s.kappa.value == Approx(s.kappa_K.value * s.mu_m.value).epsilon(1e-12));
  CHECK(s.intensity.value == Approx(s.I_K.value * s.mu_I.value * s.mu_I.value).epsilon(1e-12));
  CHECK(s.lambda.value == Approx(s.kappa.value / s.intensity.value).epsilon(1e-12));
  CHECK(s.mu_m_deterministic < s.mu_m.value);
  CHECK(s.scan.size() == 10);
  CHECK(s.goodness_of_fit.size() == 3);
  CHECK(s.predictions.x.size() == 200);
  // The GSL standard error ignores the autocorrelation of S and is far below the model-based one.
  CHECK(s.fit.alpha_se_lsq < 0.2 * s.alpha.se);
  CHECK(s.full_report().find("kappa_K") != std::string::npos);
  CHECK(s.brief_report().find("success") != std::string::npos);
}

TEST_CASE("estimate: with inverse-model-variance weights the fit still recovers alpha within 4 se",
          "[estimation][statistical]") {
  Options o;
  o.weighting = JanssenWeighting::inverse_model_variance;
  o.gof_h = {};
  o.intervals.method = IntervalMethod::jackknife;  // intervals: test_bootstrap_intervals.cpp
  const Summary s = estimate(silo().wall, silo().sections, o);
  REQUIRE(s.have_parameters);
  const SyntheticSiloOptions t;
  CHECK(std::abs(s.alpha.value - 1 / janssen::NoiseParameters::from_paper(t.kappa_K, t.I_K, t.mu_m, t.mu_I).P1()) <
        4 * s.alpha.se);
}

TEST_CASE("estimate: a failing stage gives a failure termination with a message naming the stage", "[estimation]") {
  Options o;
  o.fit.bottom_layer = 39.99;  // leaves too few sections for the Janssen fit
  o.gof_h = {};
  const Summary s = estimate(silo().wall, silo().sections, o);
  CHECK(s.termination == Termination::failure);
  CHECK(s.have_plateau);
  CHECK_FALSE(s.have_parameters);
  CHECK(s.message.find("janssen fit") != std::string::npos);
  CHECK(s.brief_report().find("failure") != std::string::npos);
}

TEST_CASE("estimate: a goodness-of-fit window longer than the silo gives a partial termination", "[estimation]") {
  Options o;
  o.gof_h = {100.0};
  o.gof.bootstrap_samples = 19;
  o.intervals.method = IntervalMethod::jackknife;
  const Summary s = estimate(silo().wall, silo().sections, o);
  CHECK(s.termination == Termination::partial);
  CHECK(s.have_parameters);
  CHECK(s.message.find("goodness of fit at h = 100") != std::string::npos);
}

TEST_CASE("estimate: invalid options throw std::invalid_argument naming the field", "[estimation]") {
  Options o;
  o.prediction_points = 1;
  CHECK_THROWS_WITH(estimate(silo().wall, silo().sections, o), Catch::Contains("prediction_points"));
  o = {};
  o.gof_h = {-1.0};
  CHECK_THROWS_WITH(estimate(silo().wall, silo().sections, o), Catch::Contains("gof_h"));
  o = {};
  o.scan.plateau_lo = 2.0;
  o.scan.plateau_hi = 3.0;
  CHECK_THROWS_WITH(estimate(silo().wall, silo().sections, o), Catch::Contains("plateau"));
}

TEST_CASE("estimate: I_K_grain and intensity_grain are I_K and I times R / sqrt(a b)", "[estimation]") {
  Options o;
  o.gof_h = {};
  o.verdict.bootstrap_samples = 0;
  o.grain_scale = 20.0;  // e.g. R = 0.2 m, a b = 1e-4 m^2
  o.intervals.bootstrap_samples = 19;
  const Summary s = estimate(silo().wall, silo().sections, o);
  REQUIRE(s.have_grain);
  CHECK(s.I_K_grain.value == s.I_K.value * 20.0);
  CHECK(s.I_K_grain.se == s.I_K.se * 20.0);
  CHECK(s.I_K_grain.lower == s.I_K.lower * 20.0);
  CHECK(s.I_K_grain.upper == s.I_K.upper * 20.0);
  CHECK(s.intensity_grain.value == s.intensity.value * 20.0);
  o.grain_scale = 0;
  CHECK_FALSE(estimate(silo().wall, silo().sections, o).have_grain);
  o.grain_scale = -1;
  CHECK_THROWS_WITH(estimate(silo().wall, silo().sections, o), Catch::Contains("grain_scale"));
}

TEST_CASE("estimate: with a hydrostatic top ramp mu_I stays unbiased within 3 SE once the top layer is left out",
          "[estimation][statistical]") {
  // 40 silos (depth 20 R) whose walls carry nothing at the top: G ramps from 0 to its law over the
  // top 1 R. With the default top layer (1 R) left out, the mean of the 40 mu_I estimates lies
  // within 3 standard errors of the mean (sd / sqrt(40)) of the truth 0.425 (the run with the
  // ramp scanned too, top_layer = 0, is printed for comparison: in these silos the 1 R ramp moves
  // mu_I by less than its SE).
  Options o;
  o.gof_h = {};
  o.prediction_points = 2;
  o.verdict.bootstrap_samples = 0;
  o.intervals.method = IntervalMethod::jackknife;  // mu_I's value only
  Options from_top = o;
  from_top.top_layer = 0;
  std::vector<double> mu, mu_top;
  for (std::uint64_t seed = 900; seed < 940; ++seed) {
    SyntheticSiloOptions so;
    so.seed = seed;
    so.depth = 20;
    so.top_ramp = 1.0;
    const SyntheticSilo s = synthetic_silo(so);
    mu.push_back(estimate(s.wall, s.sections, o).mu_I.value);
    mu_top.push_back(estimate(s.wall, s.sections, from_top).mu_I.value);
  }
  auto mean_se = [](const std::vector<double>& v) {
    double m = 0, s2 = 0;
    for (double x : v) m += x;
    m /= v.size();
    for (double x : v) s2 += (x - m) * (x - m);
    return std::make_pair(m, std::sqrt(s2 / (v.size() - 1) / v.size()));
  };
  const auto [m, se] = mean_se(mu);
  const auto [mt, set] = mean_se(mu_top);
  INFO("mu_I below the top layer " << m << " +- " << se << ", from the top " << mt << " +- " << set);
  CHECK(std::abs(m - 0.425) < 3 * se);
}
