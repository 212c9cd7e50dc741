#pragma once
// Studentized (bootstrap-t) parametric bootstrap intervals for the procedure's eight quantities
// (procedure.hpp), on the log scale. For each quantity q with estimate v_q and joint-jackknife
// standard error se_q of log v_q, B silos are drawn from the fitted model (synthetic.hpp) with the
// data's depth and section spacing, the whole estimate (plateau, fit, joint jackknife) is repeated
// on each, and
//   t*_q = (log v*_q - log v_q) / se*_q;
// the 95% interval is [v_q exp(-t*_(hi) se_q), v_q exp(-t*_(lo) se_q)], t*_(lo), t*_(hi) the order
// statistics k and B + 1 - k of the t*_q, k = floor(0.025 (B + 1)) (Efron & Tibshirani 1993, ch. 12;
// Davison & Hinkley 1997, sec. 5.2). It carries the skew and bias of the estimators and the few
// degrees of freedom of a jackknife with few blocks into the interval, which a symmetric
// t_{B-1} interval does not. All eight quantities are positive and use the log scale (the
// measured alternatives are in docs/estimation.md). A replicate whose fit runs away (alpha beyond
// 10 x the fitted depth, procedure.hpp) enters with its own alpha* and joint-jackknife se like any
// other; only when those are not finite does it enter with log alpha* = +inf and log mu_m*,
// log kappa*, log lambda* = -inf (these fall with alpha). A replicate whose plateau fails, or a
// quantity whose se* is not finite and > 0, is left out of that quantity's t* (counted in `used`).
// The procedure draws the intensity's t* from a second model, mu_m = mean(G_h) / kappa_K
// (procedure.hpp, IntervalOptions::shear_world; docs/estimation.md, "Shear world (measured)").
#include <array>
#include <cstdint>
#include <functional>

#include "janssen/estimation/synthetic.hpp"

namespace janssen::estimation {

// The eight quantities: kappa_K, I_K, mu_m, mu_I, alpha, kappa, intensity, lambda.
constexpr int kQuantities = 8;

struct BootstrapReplicate {
  std::array<bool, kQuantities> ok{};              // false: left out for this quantity
  std::array<double, kQuantities> log_value{};     // may be +-inf (runaway fit)
  std::array<double, kQuantities> se_log{};
};

struct BootstrapTResult {
  std::array<double, kQuantities> t_lo{}, t_hi{};  // the t* order statistics (may be +-inf)
  std::array<int, kQuantities> used{};             // replicates that entered each quantity
  int samples = 0;                                 // B drawn
};

// The silo the bootstrap draws, given the data's sections: the data's depth (last section) and
// mean section spacing rounded to a multiple of `cell` (at least one cell; depth rounded up to a
// multiple of it), and the model (kappa_K, I_K, mu_m, mu_I). Throws std::invalid_argument when the
// depth holds fewer than 10 spacings.
SyntheticSiloOptions bootstrap_silo_options(const CrossSections& sections, double kappa_K, double I_K, double mu_m,
                                            double mu_I, double cell = 0.01);

// Seed of replicate b: splitmix64 of seed + (b + 1) x 0x9E3779B97F4A7C15 (well mixed, so replicate
// silos share no stream with silos seeded by small consecutive integers).
std::uint64_t bootstrap_seed(std::uint64_t seed, int b);

// The 95% interval of a positive quantity with estimate `value` and se `se_log` of log value from
// the t* order statistics, on the log scale: [value exp(-t_hi se_log), value exp(-t_lo se_log)]
// (t_hi = +inf: lower end 0; t_lo = -inf: upper end +inf). Both ends are > 0 for finite t*, and
// upper / value = exp(-t_lo se_log), value / lower = exp(t_hi se_log): symmetric t* give
// lower x upper = value^2, not value - lower = upper - value.
std::array<double, 2> bootstrap_t_interval(double value, double se_log, double t_lo, double t_hi);

// Draws `samples` silos (silo.seed = bootstrap_seed(seed, b)), runs `replicate` on each and returns
// the t* order statistics around `log_value` (the data's estimates). samples >= 19.
BootstrapTResult bootstrap_t(const SyntheticSiloOptions& silo, int samples, std::uint64_t seed,
                             const std::array<double, kQuantities>& log_value,
                             const std::function<BootstrapReplicate(const SyntheticSilo&)>& replicate);

}  // namespace janssen::estimation
