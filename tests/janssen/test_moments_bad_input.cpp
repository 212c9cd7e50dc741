// Every public function of moments.hpp and every NoiseParameters factory is fed NaN, +-inf,
// zero and negative values (and n outside 1..8); each call must throw std::invalid_argument or
// std::domain_error whose message names the function, the argument and its value.
#include <catch2/catch.hpp>

#include <cmath>

#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "janssen/check.hpp"
#include "janssen/moments.hpp"

using janssen::NoiseParameters;

namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

struct BadCall {
  std::string function, argument, value;
  std::function<void()> call;
};

std::string value_text(double v) {
  if (v != v) return "nan";
  if (v == kInf) return "inf";
  if (v == -kInf) return "-inf";
  return janssen::check::format_value(v);
}

void expect_named_error(const BadCall& c) {
  INFO("call " << c.function << " with " << c.argument << " = " << c.value);
  bool thrown = false;
  try {
    c.call();
  } catch (const std::invalid_argument& e) {
    thrown = true;
    const std::string msg = e.what();
    INFO("message: " << msg);
    CHECK(msg.find(c.function + ":") != std::string::npos);
    CHECK(msg.find("argument " + c.argument + " = " + c.value) != std::string::npos);
    CHECK(msg.find("expected") != std::string::npos);
  } catch (const std::domain_error& e) {
    thrown = true;
    const std::string msg = e.what();
    INFO("message: " << msg);
    CHECK(msg.find(c.function + ":") != std::string::npos);
    CHECK(msg.find("argument " + c.argument + " = " + c.value) != std::string::npos);
    CHECK(msg.find("range") != std::string::npos);
  }
  CHECK(thrown);
}

}  // namespace

TEST_CASE("moments: every public function rejects NaN, infinities, zero and negative arguments by name", "[janssen]") {
  const auto p = NoiseParameters::from_kappa_lambda(0.297, 6.577162629757786);
  const auto det = NoiseParameters::from_kappa_lambda(0.297, kInf);
  const std::vector<double> bad_positive = {kNan, kInf, -kInf, 0.0, -1.0, -1e-300};
  std::vector<BadCall> calls;
  for (const NoiseParameters* q : {&p, &det}) {
    const NoiseParameters& r = *q;
    for (double b : bad_positive) {
      const std::string v = value_text(b);
      calls.push_back({"janssen::mean", "x", v, [&r, b] { janssen::mean(r, b); }});
      calls.push_back({"janssen::variance", "x", v, [&r, b] { janssen::variance(r, b); }});
      calls.push_back({"janssen::covariance", "x", v, [&r, b] { janssen::covariance(r, b, 1.0); }});
      calls.push_back({"janssen::covariance", "y", v, [&r, b] { janssen::covariance(r, 1.0, b); }});
      calls.push_back({"janssen::covariance_lag", "x", v, [&r, b] { janssen::covariance_lag(r, b, 0.5); }});
      calls.push_back({"janssen::correlation", "x", v, [&r, b] { janssen::correlation(r, b, 1.0); }});
      calls.push_back({"janssen::correlation", "y", v, [&r, b] { janssen::correlation(r, 1.0, b); }});
      calls.push_back({"janssen::window_mean", "x", v, [&r, b] { janssen::window_mean(r, b, 0.5); }});
      calls.push_back({"janssen::window_mean", "h", v, [&r, b] { janssen::window_mean(r, 1.0, b); }});
      calls.push_back({"janssen::window_variance", "x", v, [&r, b] { janssen::window_variance(r, b, 0.5); }});
      calls.push_back({"janssen::window_variance", "h", v, [&r, b] { janssen::window_variance(r, 1.0, b); }});
      calls.push_back({"janssen::mean_gs", "x", v, [&r, b] { janssen::mean_gs(r, b); }});
      calls.push_back({"janssen::raw_moment", "x", v, [&r, b] { janssen::raw_moment(r, b, 2); }});
      calls.push_back({"janssen::window_variance_inf", "h", v, [&r, b] { janssen::window_variance_inf(r, b); }});
    }
    // The lag may be negative (x + dx > 0) but must be finite.
    for (double b : {kNan, kInf, -kInf, -1.0, -2.0}) {
      calls.push_back({"janssen::covariance_lag", "dx", value_text(b), [&r, b] { janssen::covariance_lag(r, 1.0, b); }});
    }
    for (double b : {kNan, kInf, -kInf, -1.0}) {
      calls.push_back({"janssen::NoiseParameters::laplace_exponent", "q", value_text(b), [&r, b] { r.laplace_exponent(b); }});
    }
    for (int n : {0, -1, 9, 100}) {
      const std::string v = janssen::check::format_value(n);
      calls.push_back({"janssen::raw_moment", "n", v, [&r, n] { janssen::raw_moment(r, 1.0, n); }});
      calls.push_back({"janssen::raw_moment_inf", "n", v, [&r, n] { janssen::raw_moment_inf(r, n); }});
    }
  }
  for (double b : bad_positive) {
    calls.push_back({"janssen::janssen_classical", "kappa", value_text(b), [b] { janssen::janssen_classical(b, 1.0); }});
  }
  for (double b : {kNan, kInf, -kInf, -1.0}) {
    calls.push_back({"janssen::janssen_classical", "x", value_text(b), [b] { janssen::janssen_classical(0.3, b); }});
  }
  for (double b : bad_positive) {
    const std::string v = value_text(b);
    calls.push_back({"janssen::NoiseParameters::from_kappa_lambda", "kappa", v,
                     [b] { NoiseParameters::from_kappa_lambda(b, 1.0); }});
    if (b != kInf)  // lambda = inf is the deterministic limit
      calls.push_back({"janssen::NoiseParameters::from_kappa_lambda", "lambda", v,
                       [b] { NoiseParameters::from_kappa_lambda(1.0, b); }});
    calls.push_back({"janssen::NoiseParameters::from_kappa_intensity", "kappa", v,
                     [b] { NoiseParameters::from_kappa_intensity(b, 0.1); }});
    calls.push_back({"janssen::NoiseParameters::from_paper", "kappa_K", v,
                     [b] { NoiseParameters::from_paper(b, 0.25, 0.25, 0.425); }});
    calls.push_back({"janssen::NoiseParameters::from_paper", "mu_m", v,
                     [b] { NoiseParameters::from_paper(1.188, 0.25, b, 0.425); }});
    if (b != 0) {  // intensity 0 (and I_K, mu_I = 0) is the deterministic limit
      calls.push_back({"janssen::NoiseParameters::from_kappa_intensity", "intensity", v,
                       [b] { NoiseParameters::from_kappa_intensity(0.3, b); }});
      calls.push_back({"janssen::NoiseParameters::from_paper", "I_K", v,
                       [b] { NoiseParameters::from_paper(1.188, b, 0.25, 0.425); }});
      calls.push_back({"janssen::NoiseParameters::from_paper", "mu_I", v,
                       [b] { NoiseParameters::from_paper(1.188, 0.25, 0.25, b); }});
    }
  }
  for (const auto& c : calls) expect_named_error(c);
  WARN(calls.size() << " invalid calls checked");
}

TEST_CASE("moments: the deterministic limit lambda = inf is accepted by every function", "[janssen]") {
  const auto det = NoiseParameters::from_kappa_lambda(0.297, kInf);
  CHECK(janssen::variance(det, 2.0) == 0);
  CHECK(janssen::covariance(det, 2.0, 3.0) == 0);
  CHECK(janssen::covariance_lag(det, 2.0, 1.0) == 0);
  CHECK(janssen::correlation(det, 2.0, 3.0) == 0);
  CHECK(janssen::window_variance(det, 2.0, 0.5) == 0);
  CHECK(janssen::variance_inf(det) == 0);
  CHECK(janssen::cv2_inf(det) == 0);
  CHECK(janssen::window_variance_inf(det, 0.5) == 0);
  CHECK(janssen::raw_moment_inf(det, 3) == Approx(1 / (0.297 * 0.297 * 0.297)).epsilon(4e-16));
  CHECK(janssen::window_mean(det, 2.0, 0.5) == Approx(1 - std::exp(-0.297 * 2.0) * (1 - std::exp(-0.297 * 0.5)) / (0.297 * 0.5)).epsilon(1e-15));
}
