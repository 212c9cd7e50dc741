// Step 6: predictions through the closed forms, and the model-based standard error of alpha.
#include <catch2/catch.hpp>

#include <cmath>
#include <stdexcept>

#include "janssen/estimation/predictions.hpp"
#include "janssen/estimation/synthetic.hpp"
#include "janssen/moments.hpp"

using namespace janssen::estimation;

TEST_CASE("predictions: S, windowed normal stress and K follow the closed forms with the paper's scalings",
          "[estimation]") {
  const double kK = 0.9, IK = 0.25, mum = 0.33, muI = 0.425, h = 0.5;
  const auto p = janssen::NoiseParameters::from_paper(kK, IK, mum, muI);
  const Predictions pr = predict(kK, IK, mum, muI, {0.1, 1.0, 5.0, 200.0}, h);
  REQUIRE(pr.x.size() == 4);
  for (std::size_t i = 0; i < pr.x.size(); ++i) {
    const double x = pr.x[i];
    CHECK(pr.S_mean[i] == Approx(janssen::mean(p, x)).epsilon(1e-15));
    CHECK(pr.S_sd[i] == Approx(std::sqrt(janssen::variance(p, x))).epsilon(1e-15));
    CHECK(pr.normal_mean[i] == Approx(janssen::window_mean(p, x, h) / mum).epsilon(1e-15));
    CHECK(pr.normal_sd[i] == Approx(std::sqrt(janssen::window_variance(p, x, h)) / muI).epsilon(1e-15));
    CHECK(pr.K_mean[i] == kK);
    CHECK(pr.K_sd[i] == Approx(std::sqrt(IK / h)).epsilon(1e-15));
  }
  // Deep in the silo the mean normal wall stress tends to 1 / mu_m (docs/theory.md) and E S to alpha.
  CHECK(pr.normal_mean[3] == Approx(1 / mum).epsilon(1e-12));
  CHECK(pr.S_mean[3] == Approx(1 / p.P1()).epsilon(1e-12));
}

TEST_CASE("predictions: the deterministic limit has zero standard deviations of S and K S", "[estimation]") {
  const Predictions pr = predict(0.9, 0.0, 0.33, 0.0, {2.0}, 0.5);
  CHECK(pr.S_sd[0] == 0.0);
  CHECK(pr.normal_sd[0] == 0.0);
  CHECK(pr.S_mean[0] == Approx(janssen::janssen_classical(0.9 * 0.33, 2.0)).epsilon(1e-14));
  CHECK_THROWS_AS(predict(0.9, 0.25, 0.33, 0.4, {0.0}, 0.5), std::invalid_argument);
  CHECK_THROWS_AS(predict(0.9, 0.25, 0.33, 0.4, {1.0}, -0.5), std::invalid_argument);
}

TEST_CASE("model standard error of alpha: the O(n) recursion equals the O(n^2) double sum to 1e-12", "[estimation]") {
  SyntheticSiloOptions o;
  o.depth = 10;
  o.section_spacing = 0.1;
  const SyntheticSilo silo = synthetic_silo(o);
  const JanssenFit fit = fit_janssen(silo.sections);
  const auto p = janssen::NoiseParameters::from_paper(0.9, 0.25, 0.33, 0.425);
  auto w = [](double x) { return 1 + 0.1 * x; };
  double quad = 0, info = 0;
  for (std::size_t i = 0; i < silo.sections.size(); ++i) {
    const double xi = silo.sections.x[i];
    if (xi < fit.x_begin || xi > fit.x_end || xi == 0) continue;
    const double ui = w(xi) * janssen_mean_dalpha(fit.alpha, xi);
    info += w(xi) * std::pow(janssen_mean_dalpha(fit.alpha, xi), 2);
    for (std::size_t j = 0; j < silo.sections.size(); ++j) {
      const double xj = silo.sections.x[j];
      if (xj < fit.x_begin || xj > fit.x_end || xj == 0) continue;
      quad += ui * w(xj) * janssen_mean_dalpha(fit.alpha, xj) * janssen::covariance(p, xi, xj);
    }
  }
  CHECK(janssen_fit_model_se(fit, silo.sections, p, w) == Approx(std::sqrt(quad) / info).epsilon(1e-12));
}
