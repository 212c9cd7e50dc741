// Step 7: goodness of fit of the gamma law, bootstrap p-values, AIC against alternatives.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>

#include "janssen/estimation/goodness_of_fit.hpp"

using namespace janssen::estimation;

TEST_CASE("goodness of fit: uncensored statistics equal the textbook KS and AD formulas", "[estimation]") {
  std::vector<double> u = {0.03, 0.1, 0.22, 0.5, 0.61, 0.77, 0.9, 0.97};
  const double n = static_cast<double>(u.size());
  double D = 0, A = -n;
  for (std::size_t i = 0; i < u.size(); ++i) {
    D = std::max({D, (i + 1) / n - u[i], u[i] - i / n});
    A -= (2.0 * (i + 1) - 1) / n * (std::log(u[i]) + std::log1p(-u[u.size() - 1 - i]));
  }
  CHECK(ks_statistic(u, 0, 0.0) == Approx(D).epsilon(1e-15));
  CHECK(ad_statistic(u, 0, 0.0) == Approx(A).epsilon(1e-12));
}

TEST_CASE("goodness of fit: gamma data are not rejected and win the AIC comparison", "[estimation][statistical]") {
  std::mt19937_64 rng(5);
  std::gamma_distribution<double> g(3.0, 0.3);
  std::vector<double> v(400);
  for (double& y : v) y = g(rng);
  const GoodnessOfFit r = goodness_of_fit(v);
  // Under the null the p-values are uniform; 0.001 bounds a false alarm at 0.1% each (seed fixed).
  CHECK(r.ks_p_value > 0.001);
  CHECK(r.ad_p_value > 0.001);
  CHECK(r.bootstrap_samples + r.bootstrap_failures == 199);
  CHECK(r.best_by_aic == "gamma");
  CHECK(r.exponential.aic > r.gamma_aic.aic + 10);
}

TEST_CASE("goodness of fit: lognormal data are rejected by Anderson-Darling and AIC prefers the lognormal",
          "[estimation][statistical]") {
  std::mt19937_64 rng(6);
  std::lognormal_distribution<double> ln(0.0, 1.2);
  std::vector<double> v(1000);
  for (double& y : v) y = ln(rng);
  const GoodnessOfFit r = goodness_of_fit(v);
  CHECK(r.ad_p_value < 0.01);
  CHECK(r.best_by_aic == "lognormal");
  CHECK(r.lognormal.parameter2 == Approx(1.2).epsilon(0.1));
}

TEST_CASE("goodness of fit: zeros are censored in the statistics and the alternatives", "[estimation]") {
  std::mt19937_64 rng(7);
  std::gamma_distribution<double> g(0.5, 1.0);
  std::vector<double> v(300);
  for (double& y : v) y = g(rng) < 0.02 ? 0.0 : g(rng);
  const GoodnessOfFit r = goodness_of_fit(v);
  CHECK(r.n_censored > 0);
  CHECK(r.detection_limit > 0);
  CHECK(r.ks >= 0);
  CHECK(r.ks_p_value > 0);
  CHECK(std::isfinite(r.exponential.aic));
  CHECK(std::isfinite(r.lognormal.aic));
  GoodnessOfFitOptions o;
  o.bootstrap_samples = 5;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("bootstrap_samples"));
}

TEST_CASE("lognormal alternative: the censored fit is a maximum of the likelihood even with many zeros",
          "[estimation]") {
  // Gamma(0.4) values with 40% set to 0 (censored at the smallest positive value): the fitted
  // (m, sigma) must beat every neighbour at +-1e-3 in m and in log sigma (a maximum, to the
  // search's tolerance of about 1e-6 in the log-likelihood per value).
  std::mt19937_64 rng(4242);
  std::gamma_distribution<double> g(0.4, 1.0);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<double> v;
  for (int i = 0; i < 60; ++i) v.push_back(u(rng) < 0.4 ? 0.0 : g(rng));
  double d = 1e300;
  for (double y : v)
    if (y > 0) d = std::min(d, y);
  const AlternativeFit f = fit_lognormal(v, d);
  REQUIRE(std::isfinite(f.log_likelihood));
  auto loglik = [&](double m, double sg) {
    double l = 0;
    for (double y : v) {
      if (y < d) {
        l += std::log(0.5 * std::erfc(-(std::log(d) - m) / sg / std::sqrt(2.0)));
      } else {
        const double z = (std::log(y) - m) / sg;
        l += -std::log(y) - std::log(sg) - 0.9189385332046728 - 0.5 * z * z;
      }
    }
    return l;
  };
  CHECK(loglik(f.parameter1, f.parameter2) == Approx(f.log_likelihood).epsilon(1e-12));
  for (double dm : {-1e-3, 1e-3}) CHECK(loglik(f.parameter1 + dm, f.parameter2) <= f.log_likelihood + 1e-6 * v.size());
  for (double ds : {-1e-3, 1e-3})
    CHECK(loglik(f.parameter1, f.parameter2 * std::exp(ds)) <= f.log_likelihood + 1e-6 * v.size());
}
