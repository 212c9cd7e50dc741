// Properties of the closed forms that hold exactly, checked on grids over the whole domain
// (lambda in [1e-3, 1e7] and inf, kappa in [0.05, 5], x in [1e-6, 1e3]). Tolerances are stated
// in units of machine epsilon (eps = 2.2e-16) where rounding can matter.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <vector>

#include "janssen/moments.hpp"

using janssen::NoiseParameters;

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kInf = std::numeric_limits<double>::infinity();

std::vector<double> log_grid(double lo, double hi, int n) {
  std::vector<double> g;
  for (int i = 0; i < n; ++i) g.push_back(lo * std::pow(hi / lo, i / double(n - 1)));
  return g;
}

std::vector<NoiseParameters> parameter_grid(bool with_deterministic) {
  std::vector<NoiseParameters> ps;
  for (double lambda : log_grid(1e-3, 1e7, 11))
    for (double kappa : log_grid(0.05, 5, 4)) ps.push_back(NoiseParameters::from_kappa_lambda(kappa, lambda));
  if (with_deterministic)
    for (double kappa : log_grid(0.05, 5, 4)) ps.push_back(NoiseParameters::from_kappa_lambda(kappa, kInf));
  return ps;
}

}  // namespace

TEST_CASE("moments: the variance is positive and non-decreasing in x", "[janssen]") {
  const auto xs = log_grid(1e-6, 1e3, 400);
  for (const auto& p : parameter_grid(false)) {
    double previous = 0;
    for (double x : xs) {
      const double v = janssen::variance(p, x);
      INFO("lambda = " << p.lambda() << " kappa = " << p.kappa() << " x = " << x);
      REQUIRE(v > 0);
      // Non-decreasing up to rounding where V has saturated at V(inf): 4 eps.
      REQUIRE(v >= previous * (1 - 4 * kEps));
      previous = v;
    }
  }
}

TEST_CASE("moments: the mean satisfies 0 <= E S(x) <= x and tends to alpha = 1 / P1", "[janssen]") {
  for (const auto& p : parameter_grid(true)) {
    for (double x : log_grid(1e-6, 1e3, 200)) {
      const double m = janssen::mean(p, x);
      REQUIRE(m > 0);
      REQUIRE(m <= x);
    }
    const double far = 60 / p.P1();  // e^{-60} < eps
    CHECK(janssen::mean(p, far) == Approx(janssen::mean_inf(p)).epsilon(2 * kEps));
  }
}

TEST_CASE("moments: the covariance is symmetric, equals V on the diagonal and obeys Cauchy-Schwarz", "[janssen]") {
  const auto xs = log_grid(1e-6, 1e3, 25);
  for (const auto& p : parameter_grid(false)) {
    for (double x : xs)
      for (double y : xs) {
        const double c = janssen::covariance(p, x, y);
        const double bound = std::sqrt(janssen::variance(p, x) * janssen::variance(p, y));
        INFO("lambda = " << p.lambda() << " kappa = " << p.kappa() << " x = " << x << " y = " << y);
        REQUIRE(c >= 0);
        REQUIRE(c <= bound * (1 + 4 * kEps));
        REQUIRE(c == janssen::covariance(p, y, x));
        const double r = janssen::correlation(p, x, y);
        REQUIRE(r >= 0);
        REQUIRE(r <= 1 + 4 * kEps);
      }
    for (double x : xs) REQUIRE(janssen::covariance(p, x, x) == janssen::variance(p, x));
  }
}

TEST_CASE("moments: a negative lag gives Cov[S(x), S(x + dx)] = exp(-P1 |dx|) V(x + dx), not eq 12 as printed",
          "[janssen]") {
  // At x = 1, dx = -0.5 the correlation-like ratio Cov / V(x) is 0.128 (printed: 0.871).
  const auto p = NoiseParameters::from_kappa_lambda(0.297, 6.577162629757786);
  for (double x : {0.01, 1.0, 7.0, 300.0})
    for (double dx : {-0.5, -0.9 * x, 0.25, 3.0}) {
      if (x + dx <= 0) continue;
      const double lag = janssen::covariance_lag(p, x, dx);
      CHECK(lag == Approx(janssen::covariance(p, x, x + dx)).epsilon(8 * kEps));
      const double lo = std::min(x, x + dx);
      CHECK(lag == Approx(std::exp(-p.P1() * std::fabs(dx)) * janssen::variance(p, lo)).epsilon(1e-13));
    }
  CHECK_THROWS_AS(janssen::covariance_lag(p, 1.0, -1.0), std::invalid_argument);
}

TEST_CASE("moments: the window mean tends to 1 as x grows and to E[G S](x) as h -> 0", "[janssen]") {
  for (const auto& p : parameter_grid(true)) {
    const double far = 60 / p.P1();
    for (double h : {1e-6, 1e-2, 1.0, 100.0}) CHECK(std::fabs(janssen::window_mean(p, far, h) - 1) <= 2 * kEps);
    for (double x : log_grid(1e-6, 1e3, 30)) {
      const double m = janssen::window_mean(p, x, 1e-10);
      // E M_h - E[G S](x) = e^{-P1 x} [g(P1 h) - 0] with g(w) = w/2 + O(w^2) <= w/2.
      CHECK(std::fabs(m - janssen::mean_gs(p, x)) <= p.P1() * 1e-10 / 2 + 8 * kEps * janssen::mean_gs(p, x));
    }
  }
}

TEST_CASE("moments: the window variance tends to its x -> infinity limit (eq 16 with the sign corrected)", "[janssen]") {
  for (const auto& p : parameter_grid(true)) {
    const double far = 80 / p.P1();
    for (double h : {1e-6, 1e-3, 0.5, 5.0, 100.0}) {
      const double v = janssen::window_variance(p, far, h);
      CHECK(v == Approx(janssen::window_variance_inf(p, h)).epsilon(8 * kEps).margin(0));
    }
  }
  // The paper point e = 1.21, h = 0.5: the corrected factor 1 - (lambda/(lambda+1))^{lambda kappa h}
  // gives a limit 0.8943 (the printed "1 +" would give 12.96).
  const auto paper = NoiseParameters::from_kappa_lambda(0.297, 6.577162629757786);
  CHECK(janssen::window_variance_inf(paper, 0.5) == Approx(0.894252548927044865756).epsilon(4e-15));
}

TEST_CASE("moments: raw moments agree with mean and variance and tend to the asymptotic moments", "[janssen]") {
  for (const auto& p : parameter_grid(true)) {
    for (double x : log_grid(1e-6, 1e3, 30)) {
      const double m1 = janssen::mean(p, x), v = janssen::variance(p, x);
      CHECK(janssen::raw_moment(p, x, 1) == Approx(m1).epsilon(4 * kEps));
      // E S^2 = V + (E S)^2: both terms >= 0, so the sum is accurate to a few eps.
      CHECK(janssen::raw_moment(p, x, 2) == Approx(v + m1 * m1).epsilon(8 * kEps));
      for (int n = 2; n <= 8; ++n) CHECK(janssen::raw_moment(p, x, n) >= std::pow(m1, n) * (1 - 32 * kEps));  // Jensen
    }
    const double far = 120 / p.P1();
    for (int n = 1; n <= 8; ++n)
      CHECK(janssen::raw_moment(p, far, n) == Approx(janssen::raw_moment_inf(p, n)).epsilon(16 * kEps));
  }
}

TEST_CASE("moments: lambda -> infinity joins the deterministic branch continuously", "[janssen]") {
  for (double kappa : {0.05, 0.297, 5.0}) {
    const auto det = NoiseParameters::from_kappa_lambda(kappa, kInf);
    for (double lambda : {1e8, 1e10, 1e12, 1e15}) {
      const auto p = NoiseParameters::from_kappa_lambda(kappa, lambda);
      for (double x : log_grid(1e-6, 1e3, 40)) {
        INFO("kappa = " << kappa << " lambda = " << lambda << " x = " << x);
        // P1 = kappa (1 - 1/(2 lambda) + ...): the mean moves by at most 1/lambda relative.
        CHECK(std::fabs(janssen::mean(p, x) / janssen::mean(det, x) - 1) <= 1 / lambda + 4 * kEps);
        CHECK(std::fabs(janssen::window_mean(p, x, 0.5) / janssen::window_mean(det, x, 0.5) - 1) <= 2 / lambda + 4 * kEps);
        CHECK(std::fabs(janssen::raw_moment(p, x, 3) / janssen::raw_moment(det, x, 3) - 1) <= 3 / lambda + 16 * kEps);
        // V -> 0 = V_det like 1/lambda: CV^2(x) <= 1/lambda.
        const double m = janssen::mean(p, x);
        CHECK(janssen::variance(p, x) <= m * m / lambda);
        CHECK(janssen::variance(det, x) == 0);
        CHECK(janssen::window_variance(det, x, 0.5) == 0);
      }
      CHECK(janssen::cv2_inf(p) == Approx(0.5 / lambda).epsilon(2 / lambda));
    }
    CHECK(janssen::mean(det, 2.0) == janssen::janssen_classical(kappa, 2.0));
    CHECK(janssen::mean_inf(det) == 1 / kappa);
  }
}

TEST_CASE("moments: E[G S](x) = P1 E S(x) = 1 - exp(-P1 x) and classical Janssen is the lambda = inf mean", "[janssen]") {
  for (const auto& p : parameter_grid(true))
    for (double x : log_grid(1e-6, 1e3, 40)) {
      // Both sides are accurate to about 2 eps: a 6 eps tolerance.
      CHECK(janssen::mean_gs(p, x) == Approx(p.P1() * janssen::mean(p, x)).epsilon(6 * kEps));
      CHECK(janssen::mean_gs(p, x) <= 1);
    }
  for (double kappa : log_grid(0.05, 5, 5))
    for (double x : log_grid(1e-6, 1e3, 20))
      CHECK(janssen::janssen_classical(kappa, x) == janssen::mean(NoiseParameters::from_kappa_lambda(kappa, kInf), x));
  CHECK(janssen::janssen_classical(0.3, 0.0) == 0);
}

TEST_CASE("moments: finite arguments far outside the tested domain give finite, nonnegative values", "[janssen]") {
  for (const auto& p : parameter_grid(true))
    for (double x : {1e-300, 1e-30, 1e6, 1e300})
      for (double h : {1e-300, 1e-30, 1e6, 1e300}) {
        INFO("lambda = " << p.lambda() << " kappa = " << p.kappa() << " x = " << x << " h = " << h);
        const double values[] = {janssen::mean(p, x),
                                 janssen::variance(p, x),
                                 janssen::covariance(p, x, h),
                                 janssen::covariance_lag(p, x, h),
                                 janssen::correlation(p, x, h),
                                 janssen::correlation(p, x, 2 * x),
                                 janssen::window_mean(p, x, h),
                                 janssen::window_variance(p, x, h),
                                 janssen::mean_gs(p, x),
                                 janssen::raw_moment(p, x, 4),
                                 janssen::window_variance_inf(p, h)};
        for (double v : values) {
          CHECK(v >= 0);  // false for NaN
          // Var M_h ~ (V' + 2 P1 V) / h may exceed the double range only for h = 1e-300.
          if (h > 1e-100) CHECK(std::isfinite(v));
        }
      }
}
