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
