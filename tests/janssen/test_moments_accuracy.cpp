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
  ErrorStats finite, inf;
  for (const auto& r : read_table(file)) {
    const auto p = params(r);
    const int n = static_cast<int>(r.at("n"));
    const double x = r.at("x");
    if (n > 6) continue;
    if (std::isinf(x))
      inf.add(janssen::raw_moment_inf(p, n), r.at("moment"), describe(r));
    else
      finite.add(janssen::raw_moment(p, x, n), r.at("moment"), describe(r));
  }
  WARN(finite.summary(file + " E S(x)^n"));
  WARN(inf.summary(file + " E S(inf)^n"));
  CHECK(finite.peak_relative() <= kBoundRaw);
  CHECK(inf.peak_relative() <= kBoundRaw);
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

TEST_CASE("moments: raw moments at 600 log-uniform random points meet the bound for n <= 6", "[janssen]") {
  check_raw_moments("ref_random_moments.csv");
}
