#include "janssen/mc/jump_series.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <boost/math/special_functions/log1p.hpp>

#include "janssen/check.hpp"
#include "janssen/mc/random.hpp"
#include "janssen/psi.hpp"
#include "janssen/random_streams.hpp"
#include "../moment_chain.hpp"
#include "simd_kernels.hpp"

namespace janssen::mc {

namespace {
constexpr const char* kFn = "janssen::mc::JumpSeriesSolver";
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
  return janssen::detail::variance_chain(P1, D, x);
}

void JumpSeriesOptions::validate() const {
  if (!(bias_tolerance > 0 && bias_tolerance < 1))
    check::fail("janssen::mc::JumpSeriesOptions::validate", "bias_tolerance", bias_tolerance, "a value in (0, 1)");
  check::positive("janssen::mc::JumpSeriesOptions::validate", "max_jump_rate", max_jump_rate);
  if (!(control_fraction > 0 && control_fraction < 1))
    check::fail("janssen::mc::JumpSeriesOptions::validate", "control_fraction", control_fraction, "a value in (0, 1)");
  if (!(level_survival > 0.25 && level_survival < 1))
    check::fail("janssen::mc::JumpSeriesOptions::validate", "level_survival", level_survival,
                "a value in (0.25, 1) (finite variance of the randomized truncation)");
  if (max_level < 1 || max_level > 60)
    check::fail("janssen::mc::JumpSeriesOptions::validate", "max_level", max_level, "an integer in 1..60");
}

// Truncated, optionally compensated, exponents for ell = log(1/r), u = r / lambda:
//   Phi_r(1) = P1 - a log1p(u) + c, Phi_r(2) = P2 - a log1p(2u) + 2c,
//   D_r = D - a log1p(u^2 / (1 + 2u))  (2 log1p(u) - log1p(2u) = log1p(u^2/(1+2u))).
void JumpSeriesSolver::exponents(double ell, double& q1, double& q2, double& dd, double& c) const {
  const double a = params_.shape_rate(), lambda = params_.lambda();
  const double u = std::exp(-ell) / lambda;
  c = options_.drift_compensation ? a * u : 0.0;
  q1 = options_.drift_compensation ? params_.P1() - a * boost::math::log1pmx(u) : params_.P1() - a * std::log1p(u);
  q2 = options_.drift_compensation ? params_.P2() - a * boost::math::log1pmx(2 * u) : params_.P2() - a * std::log1p(2 * u);
  dd = params_.D() - a * std::log1p(u * u / (1 + 2 * u));
  if (dd < 0) dd = 0;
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
    drift_c_ = drift_;
    p1c_ = p1_;
    p2c_ = p2_;
    dc_ = 0;
    return;
  }
  const double a = params_.shape_rate();
  const double P1 = params_.P1(), P2 = params_.P2(), D = params_.D();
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
  ell_c_ = options_.control_fraction * ell_;
  exponents(ell_c_, p1c_, p2c_, dc_, drift_c_);
}

double JumpSeriesSolver::simulated_mean(double x) const { return subordinator_mean(p1_, x); }
double JumpSeriesSolver::simulated_variance(double x) const { return subordinator_variance(p1_, p2_, d_, x); }
double JumpSeriesSolver::control_mean(double x) const { return subordinator_mean(p1c_, x); }
double JumpSeriesSolver::control_covariance(double x, double y) const {
  // S(y) = S(x) exp(-(Gamma(y) - Gamma(x))) + (independent of S(x)) for x <= y.
  return subordinator_variance(p1c_, p2c_, dc_, std::min(x, y)) * std::exp(-std::abs(y - x) * p1c_);
}
double JumpSeriesSolver::level_probability(int k) const { return std::pow(options_.level_survival, k); }

namespace {

// Drift segment of length dx at drift c: S <- S exp(-c dx) + psi(c, dx).
inline double advance(double S, double dx, double c) {
  const double cx = c * dx;
  if (cx < 1e-8) return S * (1 - cx) + dx * (1 - 0.5 * cx);
  // exp(-cx) - 1 by its Taylor series to (cx)^4 below 1e-3 (error < 1e-17), else expm1.
  const double em1 = cx < 1e-3 ? -cx * (1 - cx * (0.5 - cx * (1.0 / 6 - cx * (1.0 / 24)))) : std::expm1(-cx);
  return S * (1 + em1) - em1 / c;
}

// Compound Poisson jumps in depth order: spacing -log(U0) / rate, mark W = U1,
// keep = exp(-J), J = exp(-ell W) (-log U2) / lambda, made in batches by the CPU's SIMD
// kernel (simd_kernels.hpp). Uniforms are (k + 1/2) 2^-32 from both 32-bit halves of each Philox
// word: -log U <= 22.9, so the Exp(1) spacings and sizes lose their tail beyond probability 2^-33
// per draw (a change in law of about 2e-8 per path of 100 jumps). With drift steps, step(S) is
// the drift over the whole spacing from the previous jump (from 0 for the first), then the jump.
class JumpStream {
 public:
  // depth: the last depth the path needs (sets the size of the first batch only).
  JumpStream(RandomStream& rng, double rate, double ell, double inv_lambda, double drift, bool drift_steps,
             double depth)
      : rng_(rng) {
    law_.inv_rate = 1 / rate;
    law_.ell = ell;
    law_.inv_lambda = inv_lambda;
    law_.drift = drift;
    law_.steps = drift_steps;
    refill(first_count(rate * depth));
  }
  double pos() const { return pos_[i_]; }
  double w() const { return batch_.w[i_]; }
  double keep() const { return batch_.keep[i_]; }
  double step(double S) const { return S * batch_.A[i_] + batch_.B[i_]; }
  void next() {
    if (++i_ == n_) refill(detail::kJumpStep);
  }

 private:
  // The first kernel call makes the whole multiples of kJumpStep below the mean count of jumps to the
  // last depth (at most kJumpBatch: long independent chains for the out-of-order core, rarely any
  // unused), the later ones kJumpStep (few unused at the end of the path).
  static int first_count(double mean_jumps) {
    constexpr double kMost = detail::kJumpBatch / detail::kJumpStep;
    const double steps = std::clamp(std::floor(mean_jumps / detail::kJumpStep), 1.0, kMost);
    return static_cast<int>(steps) * detail::kJumpStep;
  }
  void refill(int n) {
    std::uint64_t words[3 * detail::kJumpBatch / 2];
    rng_.fill_u64(words, 3 * n / 2);
    kernel_(words, n, law_, batch_);
    for (int b = 0; b < n; ++b) {
      last_ += batch_.spacing[b];
      pos_[b] = last_;
    }
    i_ = 0;
    n_ = n;
  }
  RandomStream& rng_;
  const detail::JumpKernel kernel_ = detail::simd_kernels().jumps;
  detail::JumpLaw law_;
  detail::JumpBatch batch_;
  double last_ = 0;  // depth of the last jump made
  double pos_[detail::kJumpBatch];
  int i_ = 0, n_ = 0;
};

// One path from S(0) = 0 through the depths z: drift c between jumps, S *= keep at a jump; out[j] =
// S(z[j]). after_jump(jumps, x) runs at each jump (depth x), at_depth(j, z[j]) at each depth.
// A jump whose spacing holds no depth takes the stream's step; after a depth, advance() from it.
template <class AfterJump, class AtDepth>
inline void walk_path(JumpStream& jumps, const std::vector<double>& z, double c, double* out, AfterJump after_jump,
                      AtDepth at_depth) {
  double S = 0, x = 0;
  bool whole = true;  // no depth since the last jump
  for (std::size_t j = 0; j < z.size(); ++j) {
    while (jumps.pos() <= z[j]) {
      S = whole ? jumps.step(S) : advance(S, jumps.pos() - x, c) * jumps.keep();
      whole = true;
      x = jumps.pos();
      after_jump(jumps, x);
      jumps.next();
    }
    S = advance(S, z[j] - x, c);
    x = z[j];
    whole = false;
    out[j] = S;
    at_depth(j, x);
  }
}

}  // namespace

void JumpSeriesSolver::solve_path(PathWorkspace&, std::uint64_t seed, std::uint64_t path, double* out) const {
  const std::vector<double>& z = depths();
  const double c = drift_;
  double S = 0, x = 0;
  if (rho_ == 0) {  // deterministic or no jumps kept
    for (std::size_t j = 0; j < z.size(); ++j) {
      S = advance(S, z[j] - x, c);
      x = z[j];
      out[j] = S;
    }
    return;
  }
  RandomStream rng(seed, streams::kJumpSeries, path);
  JumpStream jumps(rng, rho_, ell_, 1 / params_.lambda(), c, true, z.back());
  walk_path(jumps, z, c, out, [](const JumpStream&, double) {}, [](std::size_t, double) {});
}

void JumpSeriesSolver::solve_path_control(std::uint64_t seed, std::uint64_t path, double* out, double* control) const {
  const std::vector<double>& z = depths();
  const double c = drift_, cc = drift_c_, f = options_.control_fraction;
  double Sc = 0, xc = 0;
  if (rho_ == 0) {
    PathWorkspace ws;
    solve_path(ws, seed, path, out);
    for (std::size_t j = 0; j < z.size(); ++j) control[j] = out[j];
    return;
  }
  RandomStream rng(seed, streams::kJumpSeries, path);
  JumpStream jumps(rng, rho_, ell_, 1 / params_.lambda(), c, true, z.back());
  walk_path(
      jumps, z, c, out,
      [&](const JumpStream& jump, double x) {
        if (jump.w() < f) {  // a jump of the control process too
          Sc = advance(Sc, x - xc, cc) * jump.keep();
          xc = x;
        }
      },
      [&](std::size_t j, double x) {
        Sc = advance(Sc, x - xc, cc);
        xc = x;
        control[j] = Sc;
      });
}

int JumpSeriesSolver::solve_path_levels(std::uint64_t seed, std::uint64_t path, double* rows) const {
  const std::vector<double>& z = depths();
  const std::size_t nz = z.size();
  RandomStream rng(seed, streams::kJumpSeriesLevel, path);
  // N >= k  <=>  U <= q^k.
  const double levels = std::floor(std::log(rng.uniform()) / std::log(options_.level_survival));
  const int N = levels >= options_.max_level ? options_.max_level : static_cast<int>(levels);
  if (rho_ == 0) {
    PathWorkspace ws;
    solve_path(ws, seed, path, rows);
    for (int k = 1; k <= N; ++k)
      for (std::size_t j = 0; j < nz; ++j) rows[k * nz + j] = rows[j];
    return N;
  }
  constexpr double kLog2 = 0.69314718055994530942;
  const double a = params_.shape_rate(), lambda = params_.lambda();
  const double ell_top = ell_ + N * kLog2;
  double S[61], x[61], c[61];
  for (int k = 0; k <= N; ++k) {
    S[k] = x[k] = 0;
    c[k] = options_.drift_compensation ? a * std::exp(-(ell_ + k * kLog2)) / lambda : 0.0;
  }
  JumpStream jumps(rng, a * ell_top, ell_top, 1 / lambda, 0.0, false, z.back());
  for (std::size_t j = 0; j < nz; ++j) {
    while (jumps.pos() <= z[j]) {
      // The jump belongs to level k iff ell_top W < ell_k = ell + k log 2.
      const double t = (ell_top * jumps.w() - ell_) / kLog2;
      const int k0 = t < 0 ? 0 : static_cast<int>(t) + 1;
      const double p = jumps.pos();
      for (int k = k0; k <= N; ++k) {
        S[k] = advance(S[k], p - x[k], c[k]) * jumps.keep();
        x[k] = p;
      }
      jumps.next();
    }
    for (int k = 0; k <= N; ++k) {
      S[k] = advance(S[k], z[j] - x[k], c[k]);
      x[k] = z[j];
      rows[k * nz + j] = S[k];
    }
  }
  return N;
}

}  // namespace janssen::mc
