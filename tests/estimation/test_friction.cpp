// Step 5: mu_I from the standard deviations / intensities, mu_m from alpha.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <stdexcept>

#include "janssen/estimation/friction.hpp"
#include "janssen/estimation/window_scan.hpp"

using namespace janssen::estimation;

TEST_CASE("solve_mu_m: inverts alpha_of to 1e-14 relative, including the paper's Table 3 points", "[estimation]") {
  // Tables 2 and 3 of the paper: (kappa_K, I_K, mu_m, mu_I).
  const double rows[4][4] = {{0.90, 0.25, 0.330, 0.425}, {0.70, 0.15, 0.412, 0.528},
                             {0.80, 0.18, 0.458, 0.534}, {0.86, 0.71, 0.521, 0.625}};
  for (const auto& r : rows) {
    const double alpha = alpha_of(r[0], r[1], r[2], r[3]);
    CHECK(std::abs(solve_mu_m(alpha, r[0], r[1], r[3]) - r[2]) < 1e-14 * r[2]);
  }
  // The paper's Tables 2-3 worked through: alpha = 3.617, 3.713, 2.916, 2.867 (4 printed digits).
  const double alpha_table[4] = {3.617, 3.713, 2.916, 2.867};
  for (int i = 0; i < 4; ++i)
    CHECK(alpha_of(rows[i][0], rows[i][1], rows[i][2], rows[i][3]) == Approx(alpha_table[i]).margin(5e-4));
}

TEST_CASE("solve_mu_m: the deterministic limit gives mu_m = 1 / (alpha kappa_K)", "[estimation]") {
  CHECK(solve_mu_m(3.0, 0.9, 0.25, 0.0) == Approx(1 / (3.0 * 0.9)).epsilon(1e-15));
  // With noise, mu_m exceeds the deterministic value (Phi(1) < kappa).
  CHECK(solve_mu_m(3.0, 0.9, 0.25, 0.4) > 1 / (3.0 * 0.9));
}

TEST_CASE("solve_mu_m: invalid arguments throw std::invalid_argument", "[estimation]") {
  CHECK_THROWS_WITH(solve_mu_m(-1.0, 0.9, 0.25, 0.4), Catch::Contains("alpha"));
  CHECK_THROWS_WITH(solve_mu_m(3.0, 0.0, 0.25, 0.4), Catch::Contains("kappa_K"));
  CHECK_THROWS_WITH(solve_mu_m(3.0, 0.9, NAN, 0.4), Catch::Contains("I_K"));
}

TEST_CASE("friction ratios: sd ratio and MLE intensity ratio recover mu_I for scaled gamma data",
          "[estimation][statistical]") {
  // G = c K exactly: both estimators return c to rounding.
  std::mt19937_64 rng(3);
  std::gamma_distribution<double> g(1.5, 0.4);
  std::vector<double> K(500), G(500);
  for (std::size_t i = 0; i < K.size(); ++i) { K[i] = g(rng); G[i] = 0.43 * K[i]; }
  CHECK(friction_intensity_ratio(G, K) == Approx(0.43).epsilon(1e-13));
  CHECK(friction_intensity_ratio_mle(G, K) == Approx(0.43).epsilon(1e-9));
  CHECK_THROWS_AS(friction_intensity_ratio({1.0}, {1.0}), std::invalid_argument);
  CHECK_THROWS_WITH(friction_intensity_ratio_mle({0.5, -0.1, 0.7}, {1.0, 1.2, 0.9}), Catch::Contains("sd_ratio"));
  CHECK(friction_intensity_ratio({0.5, -0.1, 0.7}, {1.0, 1.2, 0.9}) > 0);  // the sd ratio accepts either sign
  CHECK_THROWS_AS(friction_intensity_ratio({1.0, 2.0}, {1.0, 1.0}), std::invalid_argument);
}
