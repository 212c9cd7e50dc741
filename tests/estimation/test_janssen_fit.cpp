// Step 4: the least-squares Janssen fit.
#include <catch2/catch.hpp>

#include <cmath>
#include <stdexcept>

#include "janssen/estimation/janssen_fit.hpp"

using namespace janssen::estimation;

namespace {

CrossSections exact_profile(double alpha, double depth, double spacing) {
  CrossSections s;
  for (int j = 0; j * spacing <= depth + 1e-12; ++j) s.add(j * spacing, janssen_mean(alpha, j * spacing));
  return s;
}

}  // namespace

TEST_CASE("Janssen fit: recovers alpha of an exact profile to 1e-10 relative", "[estimation]") {
  for (double alpha : {0.5, 3.617, 20.0}) {
    const JanssenFit f = fit_janssen(exact_profile(alpha, 40, 0.05));
    CHECK(std::abs(f.alpha - alpha) < 1e-10 * alpha);
    CHECK(f.kappa_deterministic == Approx(1 / f.alpha).epsilon(1e-15));
    CHECK(f.gsl_status == "success");
    CHECK(f.x_end == Approx(38.0));  // default bottom layer 2 excluded
    CHECK(f.rss < 1e-18);
  }
}

TEST_CASE("Janssen fit: the bottom layer is excluded from the fit", "[estimation]") {
  CrossSections s = exact_profile(3.0, 20, 0.1);
  for (std::size_t j = 0; j < s.size(); ++j)
    if (s.x[j] > 18.5) s.S[j] *= 1.5;  // bottom boundary layer: S rises near the floor
  const JanssenFit f = fit_janssen(s);  // excludes x > 18
  CHECK(std::abs(f.alpha - 3.0) < 1e-9);
  JanssenFitOptions all;
  all.bottom_layer = 0;
  CHECK(fit_janssen(s, all).alpha > 3.05);
}

TEST_CASE("Janssen fit: weights enter the least squares; uniform weights give the lsq se from the residuals",
          "[estimation]") {
  CrossSections s = exact_profile(3.0, 30, 0.1);
  for (std::size_t j = 0; j < s.size(); ++j) s.S[j] += (j % 2 ? 1 : -1) * 0.01;  // +-0.01 alternating
  const JanssenFit u = fit_janssen(s);
  CHECK(u.residual_sd == Approx(0.01).epsilon(0.05));
  CHECK(u.alpha_se_lsq > 0);
  // Weight 1e6 on the points x < 5 only: the fit follows them.
  const JanssenFit w = fit_janssen(s, {}, [](double x) { return x < 5 ? 1e6 : 1.0; });
  CHECK(std::abs(w.alpha - u.alpha) > 1e-6);
  CHECK_THROWS_WITH(fit_janssen(s, {}, [](double) { return 0.0; }), Catch::Contains("weight"));
}

TEST_CASE("Janssen fit: invalid input throws std::invalid_argument", "[estimation]") {
  JanssenFitOptions o;
  o.bottom_layer = -1;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("bottom_layer"));
  CHECK_THROWS_WITH(fit_janssen(exact_profile(3.0, 2.0, 0.5)), Catch::Contains("at least 3"));
}
