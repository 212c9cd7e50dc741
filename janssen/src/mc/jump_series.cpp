#include "janssen/mc/jump_series.hpp"

#include <cmath>
#include <stdexcept>

#include <boost/math/special_functions/log1p.hpp>
#include <unsupported/Eigen/MatrixFunctions>

#include "janssen/check.hpp"
#include "janssen/mc/random.hpp"
#include "janssen/random_streams.hpp"

namespace janssen::mc {

namespace {
constexpr const char* kFn = "janssen::mc::JumpSeriesSolver";

// psi(c, x) = (1 - exp(-c x)) / c, x when c == 0.
double psi(double c, double x) { return c == 0 ? x : -std::expm1(-c * x) / c; }
}  // namespace

double subordinator_mean(double P1, double x) { return psi(P1, x); }

double subordinator_variance(double P1, double P2, double D, double x) {
  if (D <= 0) return 0;
  if (P1 * x >= 1) {
    const double P21 = P2 - P1;
    const double v = (D / (P1 * P1)) *
                     (psi(P2, x) - 2 * std::exp(-P1 * x) * psi(P21, x) + std::exp(-P2 * x) * psi(D, x));
    return v > 0 ? v : 0;
  }
  // (1, M1, M2)' = A (1, M1, M2): M1' = 1 - P1 M1, M2' = 2 M1 - P2 M2.
  Eigen::Matrix3d A;
  A << 0, 0, 0, 1, -P1, 0, 0, 2, -P2;
  const Eigen::Matrix3d E = (A * x).exp();
  const double m1 = E(1, 0), m2 = E(2, 0);
  const double v = m2 - m1 * m1;
  return v > 0 ? v : 0;
}

void JumpSeriesOptions::validate() const {
  if (!(bias_tolerance > 0 && bias_tolerance < 1))
    check::fail("janssen::mc::JumpSeriesOptions::validate", "bias_tolerance", bias_tolerance, "a value in (0, 1)");
  check::positive("janssen::mc::JumpSeriesOptions::validate", "max_jump_rate", max_jump_rate);
}

JumpSeriesSolver::JumpSeriesSolver(const NoiseParameters& params, std::vector<double> depths,
                                   const JumpSeriesOptions& options)
    : PathSolver(kFn, std::move(depths)), params_(params), options_(options) {
  options_.validate();
  if (params_.deterministic()) {  // G = kappa: S' = 1 - kappa S exactly
    drift_ = params_.kappa();
    p1_ = params_.kappa();
    p2_ = 2 * p1_;
    d_ = 0;
    return;
  }
  const double a = params_.shape_rate(), lambda = params_.lambda();
  const double P1 = params_.P1(), P2 = params_.P2(), D = params_.D();
  // Truncated, optionally compensated, exponents for ell = log(1/r), u = r / lambda:
  //   Phi_r(1) = P1 - a log1p(u) + c, Phi_r(2) = P2 - a log1p(2u) + 2c,
  //   D_r = D - a log1p(u^2 / (1 + 2u))  (2 log1p(u) - log1p(2u) = log1p(u^2/(1+2u))).
  auto exponents = [&](double ell, double& q1, double& q2, double& dd, double& c) {
    const double u = std::exp(-ell) / lambda;
    c = options_.drift_compensation ? a * u : 0.0;
    q1 = options_.drift_compensation ? P1 - a * boost::math::log1pmx(u) : P1 - a * std::log1p(u);
    q2 = options_.drift_compensation ? P2 - a * boost::math::log1pmx(2 * u) : P2 - a * std::log1p(2 * u);
    dd = D - a * std::log1p(u * u / (1 + 2 * u));
    if (dd < 0) dd = 0;
  };
  auto within = [&](double ell) {
    double q1, q2, dd, c;
    exponents(ell, q1, q2, dd, c);
    for (double x : this->depths()) {
      const double m = subordinator_mean(P1, x), v = subordinator_variance(P1, P2, D, x);
      if (std::abs(subordinator_mean(q1, x) / m - 1) > options_.bias_tolerance) return false;
      if (v > 0 && std::abs(subordinator_variance(q1, q2, dd, x) / v - 1) > options_.bias_tolerance) return false;
    }
    return true;
  };
  double lo = 0, hi = 700;
  if (!within(hi))
    check::fail(kFn, "options.bias_tolerance", options_.bias_tolerance,
                "a tolerance reachable by truncation (even r = exp(-700) misses it)");
  for (int it = 0; it < 60 && hi - lo > 1e-6 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (within(mid) ? hi : lo) = mid;
  }
  ell_ = hi;
  rho_ = a * ell_;
  if (rho_ > options_.max_jump_rate)
    throw std::domain_error(std::string(kFn) + ": jump rate rho = " + check::format_value(rho_) +
                            " per unit depth needed for bias_tolerance = " +
                            check::format_value(options_.bias_tolerance) +
                            " exceeds options.max_jump_rate = " + check::format_value(options_.max_jump_rate) +
                            " (use the grid solver or a looser tolerance)");
  exponents(ell_, p1_, p2_, d_, drift_);
}

double JumpSeriesSolver::simulated_mean(double x) const { return subordinator_mean(p1_, x); }
double JumpSeriesSolver::simulated_variance(double x) const { return subordinator_variance(p1_, p2_, d_, x); }

void JumpSeriesSolver::solve_path(PathWorkspace&, std::uint64_t seed, std::uint64_t path, double* out) const {
  const std::vector<double>& z = depths();
  const double c = drift_;
  // Drift segment of length dx: S <- S exp(-c dx) + psi(c, dx).
  auto advance = [c](double S, double dx) {
    const double cx = c * dx;
    // exp(-cx) - 1 by its Taylor series to (cx)^4 below 1e-3 (error < 1e-17), else expm1.
    const double em1 = cx < 1e-3 ? -cx * (1 - cx * (0.5 - cx * (1.0 / 6 - cx * (1.0 / 24)))) : std::expm1(-cx);
    if (cx < 1e-8) return S * (1 - cx) + dx * (1 - 0.5 * cx);
    return S * (1 + em1) - em1 / c;
  };
  if (rho_ == 0) {  // deterministic or no jumps kept
    double S = 0, x = 0;
    for (std::size_t j = 0; j < z.size(); ++j) {
      S = advance(S, z[j] - x);
      x = z[j];
      out[j] = S;
    }
    return;
  }
  RandomStream rng(seed, streams::kJumpSeries, path);
  const double inv_rho = 1 / rho_, inv_lambda = 1 / params_.lambda();
  // Jumps are made in batches: first the uniforms (spacing, W, V per jump), then the
  // independent logs and exps (pipelined), then S is advanced through them in depth order.
  constexpr int kBatch = 16;
  double u[3 * kBatch], pos[kBatch], keep[kBatch];  // keep = exp(-J)
  double last = 0;                                   // depth of the last jump made
  int i = kBatch;
  auto refill = [&]() {
    for (int k = 0; k < 3 * kBatch; ++k) u[k] = rng.uniform();
    for (int b = 0; b < kBatch; ++b) {
      last -= std::log(u[3 * b]) * inv_rho;  // exponential spacing
      pos[b] = last;
      keep[b] = std::exp(std::exp(-ell_ * u[3 * b + 1]) * std::log(u[3 * b + 2]) * inv_lambda);
    }
    i = 0;
  };
  refill();
  double S = 0, x = 0;
  for (std::size_t j = 0; j < z.size(); ++j) {
    while (pos[i] <= z[j]) {
      S = advance(S, pos[i] - x) * keep[i];
      x = pos[i];
      if (++i == kBatch) refill();
    }
    S = advance(S, z[j] - x);
    x = z[j];
    out[j] = S;
  }
}

}  // namespace janssen::mc
