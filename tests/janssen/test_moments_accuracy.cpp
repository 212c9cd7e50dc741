// Closed forms against the high-precision tables of tests/data/ (generator: tests/data/gen_reference.py).
// Bounds (issue 2): relative error <= 4e-15 for mean, variance, window mean and window variance,
// <= 4e-14 for the covariance, <= 1e-13 for raw moments n <= 6. Peak and RMS errors are printed
// in units of machine epsilon.
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <limits>
#include <string>

#include "janssen/moments.hpp"
#include "reference_table.hpp"

using janssen::NoiseParameters;
using janssen_test::describe;
using janssen_test::ErrorStats;
using janssen_test::read_table;

namespace {

constexpr double kBoundMoments = 4e-15;   // mean, var, ma_mean, ma_var
constexpr double kBoundCovariance = 4e-14;
constexpr double kBoundRaw = 1e-13;       // E S^n, n <= 6

NoiseParameters params(const janssen_test::Row& r) {
  return NoiseParameters::from_kappa_lambda(r.at("kappa"), r.at("lambda"));
}

struct PointErrors {
  ErrorStats mean, var, cov, ma_mean, ma_var;
};

PointErrors score_points(const std::string& file) {
  PointErrors e;
  for (const auto& r : read_table(file)) {
    const auto p = params(r);
    const double x = r.at("x"), dx = r.at("dx"), h = r.at("h");
    const std::string where = describe(r);
    e.mean.add(janssen::mean(p, x), r.at("mean"), where);
    e.var.add(janssen::variance(p, x), r.at("var"), where);
    e.cov.add(janssen::covariance_lag(p, x, dx), r.at("cov"), where);
    e.ma_mean.add(janssen::window_mean(p, x, h), r.at("ma_mean"), where);
    e.ma_var.add(janssen::window_variance(p, x, h), r.at("ma_var"), where);
  }
  return e;
}

void check_points(const std::string& file) {
  const PointErrors e = score_points(file);
  WARN(e.mean.summary(file + " mean"));
  WARN(e.var.summary(file + " var"));
  WARN(e.cov.summary(file + " cov"));
  WARN(e.ma_mean.summary(file + " ma_mean"));
  WARN(e.ma_var.summary(file + " ma_var"));
  CHECK(e.mean.peak_relative() <= kBoundMoments);
  CHECK(e.var.peak_relative() <= kBoundMoments);
  CHECK(e.cov.peak_relative() <= kBoundCovariance);
  CHECK(e.ma_mean.peak_relative() <= kBoundMoments);
  CHECK(e.ma_var.peak_relative() <= kBoundMoments);
}

void check_raw_moments(const std::string& file) {
  ErrorStats finite, inf, high;  // n <= 6 at finite x, n <= 6 at x = inf, n = 7, 8 anywhere
  for (const auto& r : read_table(file)) {
    const auto p = params(r);
    const int n = static_cast<int>(r.at("n"));
    const double x = r.at("x");
    const double got = std::isinf(x) ? janssen::raw_moment_inf(p, n) : janssen::raw_moment(p, x, n);
    (n > 6 ? high : std::isinf(x) ? inf : finite).add(got, r.at("moment"), describe(r));
  }
  WARN(finite.summary(file + " E S(x)^n, n <= 6"));
  WARN(inf.summary(file + " E S(inf)^n, n <= 6"));
  CHECK(finite.peak_relative() <= kBoundRaw);
  CHECK(inf.peak_relative() <= kBoundRaw);
  if (high.count) {
    WARN(high.summary(file + " E S^n, n = 7, 8"));
    CHECK(high.peak_relative() <= kBoundRaw);  // the issue bounds n <= 6; n = 7, 8 meet it as well
  }
}

}  // namespace

TEST_CASE("moments: mean, variance, covariance and window moments match the 40-digit public table", "[janssen]") {
  check_points("ref_public.csv");
}

TEST_CASE("moments: the x -> infinity values match the 40-digit asymptotic table", "[janssen]") {
  ErrorStats mean, var, cv2, ma_var;
  for (const auto& r : read_table("ref_asymptotic.csv")) {
    const auto p = params(r);
    const std::string where = describe(r);
    mean.add(janssen::mean_inf(p), r.at("mean_inf"), where);
    var.add(janssen::variance_inf(p), r.at("var_inf"), where);
    cv2.add(janssen::cv2_inf(p), r.at("cv2_inf"), where);
    ma_var.add(janssen::window_variance_inf(p, r.at("h")), r.at("ma_var_inf"), where);
  }
  WARN(mean.summary("mean_inf"));
  WARN(var.summary("var_inf"));
  WARN(cv2.summary("cv2_inf"));
  WARN(ma_var.summary("ma_var_inf"));
  CHECK(mean.peak_relative() <= kBoundMoments);
  CHECK(var.peak_relative() <= kBoundMoments);
  CHECK(cv2.peak_relative() <= kBoundMoments);
  CHECK(ma_var.peak_relative() <= kBoundMoments);
}

TEST_CASE("moments: raw moments E S(x)^n, n <= 6, match the 40-digit moment table", "[janssen]") {
  check_raw_moments("ref_moments.csv");
}

TEST_CASE("moments: 2400 log-uniform random points over the whole domain, lambda = inf included, meet the bounds",
          "[janssen]") {
  check_points("ref_random.csv");
}

TEST_CASE("moments: 1200 points where the evaluation switches branch (P1 x or P1 h in [1, 3]) meet the bounds",
          "[janssen]") {
  check_points("ref_branches.csv");
}

TEST_CASE("moments: raw moments at 600 log-uniform random points meet the bound for n = 1..8", "[janssen]") {
  check_raw_moments("ref_random_moments.csv");
}

namespace {

// The closed forms exactly as printed (rates through log of the ratio lambda / (lambda + 1),
// powers p^{a x}) and the log1p/expm1 D-form used everywhere: the forms docs/theory.md
// explains are unusable in double precision.
struct Naive {
  double P1, P2, P21, D;
  explicit Naive(const janssen::NoiseParameters& p, bool printed) {
    const double l = p.lambda(), a = p.kappa() * l;
    if (printed) {
      P1 = -a * std::log(l / (l + 1));
      P2 = -a * std::log(l / (l + 2));
      P21 = P2 - P1;
      D = 2 * P1 - P2;
    } else {
      P1 = p.P1();
      P2 = p.P2();
      P21 = p.P21();
      D = p.D();
    }
  }
  double psi(double c, double x) const { return -std::expm1(-c * x) / c; }
  double var(double x) const {
    return D / (P1 * P1) * (psi(P2, x) - 2 * std::exp(-P1 * x) * psi(P21, x) + std::exp(-P2 * x) * psi(D, x));
  }
  double ma_var(double x, double h) const { return (var(x + h) + (1 - 2 * std::exp(-P1 * h)) * var(x)) / (h * h); }
};

}  // namespace

TEST_CASE("moments: the printed and the plain log1p forms lose many digits where the stable forms lose none",
          "[janssen]") {
  ErrorStats printed_var, dform_var, dform_ma_var, stable_var, stable_ma_var;
  for (const auto& r : read_table("ref_random.csv")) {
    if (std::isinf(r.at("lambda"))) continue;
    const auto p = params(r);
    const double x = r.at("x"), h = r.at("h");
    const std::string where = describe(r);
    printed_var.add(Naive(p, true).var(x), r.at("var"), where);
    dform_var.add(Naive(p, false).var(x), r.at("var"), where);
    dform_ma_var.add(Naive(p, false).ma_var(x, h), r.at("ma_var"), where);
    stable_var.add(janssen::variance(p, x), r.at("var"), where);
    stable_ma_var.add(janssen::window_variance(p, x, h), r.at("ma_var"), where);
  }
  WARN(printed_var.summary("var as printed (log of ratios)"));
  WARN(dform_var.summary("var, log1p D-form at every x"));
  WARN(dform_ma_var.summary("ma_var, log1p D-form [V(x+h) + (1 - 2e^{-P1 h}) V(x)] / h^2"));
  // The naive forms are off by more than a million eps somewhere; the stable ones are within 18 eps.
  CHECK(printed_var.peak > 1e6);
  CHECK(dform_var.peak > 1e6);
  CHECK(dform_ma_var.peak > 1e6);
  CHECK(stable_var.peak_relative() <= kBoundMoments);
  CHECK(stable_ma_var.peak_relative() <= kBoundMoments);
}
