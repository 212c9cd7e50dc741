#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "janssen/noise_parameters.hpp"

using janssen::NoiseParameters;

TEST_CASE("parameters: the paper's four parameters give kappa = kappa_K mu_m and I = I_K mu_I^2", "[janssen]") {
  // Paper Tables 2-3, e = 1.21: kappa_K = 0.90, I_K = 0.25, mu_m = 0.330, mu_I = 0.425
  // (paper Table 2: kappa = 0.2970, I = 0.04516, lambda = 6.577).
  const auto p = NoiseParameters::from_paper(0.90, 0.25, 0.330, 0.425);
  CHECK(p.kappa() == Approx(0.297).epsilon(1e-15));
  CHECK(p.intensity() == Approx(0.25 * 0.425 * 0.425).epsilon(1e-15));
  CHECK(p.lambda() == Approx(6.577162629757786).epsilon(1e-14));
}

TEST_CASE("parameters: rates satisfy D = 2 P1 - P2 and P21 = P2 - P1 to a few ulps", "[janssen]") {
  for (double lambda : {1e-3, 0.5, 6.577, 1e3}) {
    const auto p = NoiseParameters::from_kappa_lambda(0.3, lambda);
    CHECK(p.P21() == Approx(p.P2() - p.P1()).epsilon(1e-12));
    CHECK(p.D() == Approx(2 * p.P1() - p.P2()).epsilon(1e-9));
    CHECK(p.D() > 0);
  }
}

TEST_CASE("parameters: large lambda joins the deterministic branch continuously", "[janssen]") {
  const auto det = NoiseParameters::from_kappa_lambda(0.3, std::numeric_limits<double>::infinity());
  const auto near = NoiseParameters::from_kappa_lambda(0.3, 1e12);
  CHECK(det.deterministic());
  CHECK(det.intensity() == 0);
  CHECK(near.P1() == Approx(det.P1()).epsilon(1e-11));
  CHECK(near.P2() == Approx(det.P2()).epsilon(1e-11));
  CHECK(near.D() < 1e-12);
}

TEST_CASE("parameters: invalid values are rejected with the function, argument and value named", "[janssen]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_AS(NoiseParameters::from_kappa_lambda(nan, 1.0), std::invalid_argument);
  CHECK_THROWS_AS(NoiseParameters::from_kappa_lambda(-1.0, 1.0), std::invalid_argument);
  CHECK_THROWS_AS(NoiseParameters::from_kappa_lambda(1.0, 0.0), std::invalid_argument);
  CHECK_THROWS_AS(NoiseParameters::from_kappa_intensity(1.0, -0.1), std::invalid_argument);
  CHECK_THROWS_AS(NoiseParameters::from_paper(1.0, 0.1, 0.0, 0.4), std::invalid_argument);
  try {
    NoiseParameters::from_kappa_lambda(0.3, -2.5);
    FAIL("no exception");
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    CHECK(msg.find("from_kappa_lambda") != std::string::npos);
    CHECK(msg.find("lambda") != std::string::npos);
    CHECK(msg.find("-2.5") != std::string::npos);
  }
}
