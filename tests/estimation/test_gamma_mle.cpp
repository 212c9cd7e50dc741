// Step 2: gamma maximum likelihood, with left-censored zeros.
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <boost/math/special_functions/gamma.hpp>

#include "janssen/estimation/gamma_mle.hpp"

using namespace janssen::estimation;

namespace {

struct Reference {
  std::string name;
  double d, shape, rate, shape_se, rate_se, loglik;
  std::vector<double> values;
};

std::vector<Reference> load_references() {
  std::ifstream in(std::string(JANSSEN_TEST_DATA_DIR) + "/estimation/gamma_mle_reference.txt");
  REQUIRE(in.good());
  std::vector<Reference> refs;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream is(line);
    Reference r;
    std::size_t n = 0;
    is >> r.name >> r.d >> n >> r.shape >> r.rate >> r.shape_se >> r.rate_se >> r.loglik;
    r.values.resize(n);
    for (double& v : r.values) is >> v;
    REQUIRE(!is.fail());
    refs.push_back(r);
  }
  REQUIRE(refs.size() == 5);
  return refs;
}

double rel(double a, double b) { return std::abs(a - b) / std::abs(b); }

}  // namespace

TEST_CASE("gamma MLE: shape, rate and log-likelihood agree with the 40-digit mpmath reference to 1e-10",
          "[estimation]") {
  // The reference (tests/data/estimation/make_gamma_mle_reference.py) maximises the likelihood with
  // mpmath.findroot on numerically differentiated gradients, censored terms through mpmath.gammainc.
  for (const Reference& r : load_references()) {
    INFO(r.name);
    GammaMleOptions o;
    o.detection_limit = r.name.find("limit") != std::string::npos ? r.d : 0.0;
    const GammaFit f = fit_gamma(r.values, o);
    CHECK(rel(f.shape, r.shape) < 1e-10);
    CHECK(rel(f.rate, r.rate) < 1e-10);
    CHECK(rel(f.log_likelihood, r.loglik) < 1e-10);
    CHECK(f.detection_limit == Approx(r.d).epsilon(1e-15));
  }
}

TEST_CASE("gamma MLE: observed-information standard errors agree with the mpmath Hessian to 1e-8", "[estimation]") {
  // The C++ Hessian is analytic (trigamma, censored-series derivatives), the reference's numerical.
  for (const Reference& r : load_references()) {
    INFO(r.name);
    GammaMleOptions o;
    o.detection_limit = r.name.find("limit") != std::string::npos ? r.d : 0.0;
    const GammaFit f = fit_gamma(r.values, o);
    CHECK(rel(f.shape_se, r.shape_se) < 1e-8);
    CHECK(rel(f.rate_se, r.rate_se) < 1e-8);
  }
}

TEST_CASE("gamma MLE: zeros are left-censored at the smallest positive value, not dropped", "[estimation]") {
  const Reference r = load_references()[3];  // 40 gamma values and 3 zeros
  const GammaFit f = fit_gamma(r.values);
  CHECK(f.n == 43);
  CHECK(f.n_censored == 3);
  std::vector<double> positives;
  for (double v : r.values)
    if (v > 0) positives.push_back(v);
  const GammaFit dropped = fit_gamma(positives);
  // Censored zeros pull the mean down: the fit differs from the one that drops them.
  CHECK(f.mean() < dropped.mean() * 0.98);
}

TEST_CASE("log_gamma_p: value and derivatives match Boost's gamma_p and central differences", "[estimation]") {
  for (double a : {0.05, 0.7, 3.0, 40.0}) {
    for (double z : {1e-3, 0.4, 2.5, 30.0}) {
      INFO("a = " << a << ", z = " << z);
      const LogGammaP p = log_gamma_p(a, z);
      // Relative accuracy where log P is not tiny; absolute 1e-14 where P ~ 1 (log P and d_z then
      // come from sums that cancel to ~1e-16 absolute, irrelevant in a likelihood).
      CHECK(p.value == Approx(std::log(boost::math::gamma_p(a, z))).epsilon(1e-13).margin(1e-14));
      // d/dz log P = P'(z) / P, P' = gamma_p_derivative.
      CHECK(p.d_z == Approx(boost::math::gamma_p_derivative(a, z) / boost::math::gamma_p(a, z)).epsilon(1e-12).margin(1e-14));
      // Derivatives in a by 4th-order central differences of Boost's gamma_p (error ~ h^4 + eps/h).
      const double h = 1e-3 * a;
      auto L = [&](double aa, double zz) { return std::log(boost::math::gamma_p(aa, zz)); };
      const double da = (-L(a + 2 * h, z) + 8 * L(a + h, z) - 8 * L(a - h, z) + L(a - 2 * h, z)) / (12 * h);
      CHECK(p.d_shape == Approx(da).epsilon(1e-7).margin(1e-9));
      LogGammaP up = log_gamma_p(a + h, z), dn = log_gamma_p(a - h, z);
      CHECK(p.d_shape_shape == Approx((up.d_shape - dn.d_shape) / (2 * h)).epsilon(1e-5).margin(1e-8));
      CHECK(p.d_shape_z == Approx((up.d_z - dn.d_z) / (2 * h)).epsilon(1e-5).margin(1e-8));
      const double hz = 1e-4 * z;
      LogGammaP zu = log_gamma_p(a, z + hz), zd = log_gamma_p(a, z - hz);
      CHECK(p.d_z_z == Approx((zu.d_z - zd.d_z) / (2 * hz)).epsilon(1e-5).margin(1e-8));
    }
  }
}

TEST_CASE("gamma MLE: recovers the parameters of simulated data within 4 standard errors", "[estimation][statistical]") {
  // 4 standard errors: two-sided false-alarm rate 6e-5 per comparison; seed fixed.
  std::mt19937_64 rng(42);
  std::gamma_distribution<double> g(0.8, 1 / 2.5);
  std::vector<double> v(2000);
  for (double& y : v) y = g(rng);
  const GammaFit f = fit_gamma(v);
  CHECK(std::abs(f.shape - 0.8) < 4 * f.shape_se);
  CHECK(std::abs(f.rate - 2.5) < 4 * f.rate_se);
}

TEST_CASE("gamma MLE: bad input throws std::invalid_argument naming the problem", "[estimation]") {
  CHECK_THROWS_AS(fit_gamma({1.0}), std::invalid_argument);
  CHECK_THROWS_WITH(fit_gamma({2.0, 2.0, 2.0}), Catch::Contains("all values equal"));
  CHECK_THROWS_WITH(fit_gamma({1.0, -0.5, 2.0}), Catch::Contains("values[1]"));
  CHECK_THROWS_WITH(fit_gamma({1.0, NAN, 2.0}), Catch::Contains("values[1] = nan"));
  CHECK_THROWS_WITH(fit_gamma({1.0, INFINITY}), Catch::Contains("values[1] = inf"));
  CHECK_THROWS_AS(fit_gamma({0.0, 0.0, 0.0}), std::invalid_argument);
  GammaMleOptions o;
  o.detection_limit = -1;
  CHECK_THROWS_WITH(fit_gamma({1.0, 2.0}, o), Catch::Contains("detection_limit"));
  o.detection_limit = 5;
  CHECK_THROWS_AS(fit_gamma({1.0, 2.0}, o), std::invalid_argument);
}

TEST_CASE("log_gamma_p: far in the upper tail log P and its derivatives vanish without a series", "[estimation]") {
  // A censored fit can try rate x detection limit ~ 1e12 (seen on a 40-particle filling).
  const LogGammaP far = log_gamma_p(2.0, 7.6e11);
  CHECK(far.value == 0.0);
  CHECK(far.d_shape == 0.0);
  CHECK(far.d_z_z == 0.0);
  // Just below the switch (Q(2, z) ~ 1e-40 at z ~ 97) the series gives 0 up to its cancellation
  // error: value = a log z - z - lgamma(a + 1) + log(sum) cancels terms of size ~ 400 (eps x 400
  // ~ 1e-13), the derivatives cancel terms of size ~ 1-5 (1e-14).
  const LogGammaP near = log_gamma_p(2.0, 95.0);
  CHECK(std::abs(near.value) < 1e-12);
  CHECK(std::abs(near.d_z) < 1e-14);
  CHECK(std::abs(near.d_shape) < 1e-14);
}
