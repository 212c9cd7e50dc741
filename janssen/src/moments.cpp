// Closed-form moments of S(x) (paper eqs 10-16), evaluated stably; derivations in docs/theory.md.
//
// Every quantity that the printed formulas obtain by cancellation is computed here as a sum of
// nonnegative terms:
// - the variance for P1 x < kChainBelow and the window-variance increment V(x+h) - V(x) for
//   P1 h < kChainBelow come from the exponential of a lower-bidiagonal "chain" matrix whose
//   off-diagonal entries are >= 0; after shifting the diagonal by its most negative entry every
//   Taylor term is >= 0, so the series has no cancellation;
// - raw moments use the chain forward from S(0) = 0 while Phi(1) x is small, otherwise
//   E S^n = E S(inf)^n - R_n(x) with R >= 0 the solution of the same chain started from the
//   asymptotic moments (a sum of nonnegative terms; used only where R_n <= E S(inf)^n / 2).
#include "janssen/moments.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "janssen/check.hpp"
#include "janssen/psi.hpp"
#include "moment_chain.hpp"

namespace janssen {

namespace {

// P1 x (variance) or P1 h (window) below which the chain series is used; above it the D-form
// has at most a 2.5-fold cancellation (docs/theory.md).
constexpr double kChainBelow = 2.0;
// Phi(1) x below which raw moments use the forward chain; above it E S(inf)^n - R_n(x) unless
// R_n > E S(inf)^n / 2.
constexpr double kMomentForwardBelow = 3.0;
constexpr int kMaxOrder = 8;
constexpr int kMaxStates = detail::kMaxChainStates;
using detail::chain_taylor;

// exp(-(hi + lo) t) with the product (hi + lo) t formed to about 1e-19 relative, so that a
// rate error of half an ulp is not amplified by a large t.
inline double exp_neg(double hi, double lo, double t) {
  const double p = hi * t;
  if (p > 800) return 0.0;  // e^{-800} underflows; also keeps fma(hi, t, -inf) out
  const double e = std::fma(hi, t, -p) + lo * t;
  const double r = std::exp(-p);
  return r - r * e;
}

void check_x(const char* fn, const char* name, double x) { check::positive(fn, name, x); }

// Var S(x) by the chain (moment_chain.hpp). Requires P1 x small (Taylor length).
double variance_chain(const NoiseParameters& p, double x) { return detail::variance_chain(p.P1(), p.D(), x); }

// The pieces of the D-form at depth x, each from one exp/expm1:
// e1 = e^{-P1 x}, e21 = e^{-P21 x}, e^{-P2 x} = e1 e21, psi(P2, x), psi(P21, x), psi(D, x).
struct DFormPieces {
  double e1, e21, psi2, psi21, psid;
  DFormPieces(const NoiseParameters& p, double x) {
    e1 = std::exp(-p.P1() * x);
    const double m21 = std::expm1(-p.P21() * x);
    e21 = 1 + m21;
    psi21 = -m21 / p.P21();
    psi2 = psi(p.P2(), x);
    psid = psi(p.D(), x);
  }
  // V(x) = (D / P1^2) [psi(P2, x) - 2 e^{-P1 x} psi(P21, x) + e^{-P2 x} psi(D, x)] (eq 11).
  double variance(const NoiseParameters& p) const {
    const double bracket = psi2 - 2 * e1 * psi21 + e1 * e21 * psid;
    return p.D() / (p.P1() * p.P1()) * std::max(bracket, 0.0);
  }
  // V'(x) = (2 D / P1) e^{-P1 x} [psi(P21, x) - e^{-P21 x} psi(D, x)].
  double variance_derivative(const NoiseParameters& p) const {
    return 2 * p.D() / p.P1() * e1 * std::max(psi21 - e21 * psid, 0.0);
  }
};

double variance_dform(const NoiseParameters& p, double x) { return DFormPieces(p, x).variance(p); }

double variance_unchecked(const NoiseParameters& p, double x) {
  if (p.deterministic()) return 0.0;
  return p.P1() * x < kChainBelow ? variance_chain(p, x) : variance_dform(p, x);
}

// State of the window chain at depth x: (e^{-2 P1 x}, e^{-P1 x} E S(x), V'(x), V(x)). It solves
// s' = A s with A lower bidiagonal, diagonal -(2 P1, P1, P2, 0), couplings (1, 2 D, 1), s(0) = e0.
struct WindowState {
  double s[4];
};

// Shifted diagonal (by 2 P1) and couplings of the window chain.
void window_chain(const NoiseParameters& p, double* b, double* k) {
  b[0] = 0.0;
  b[1] = p.P1();
  b[2] = p.D();
  b[3] = 2 * p.P1();
  k[0] = 0.0;
  k[1] = 1.0;
  k[2] = 2 * p.D();
  k[3] = 1.0;
}

WindowState window_state(const NoiseParameters& p, double x) {
  WindowState w{};
  const double P1 = p.P1();
  if (P1 * x < kChainBelow) {
    double b[4], k[4];
    window_chain(p, b, k);
    const double v[4] = {1.0, 0.0, 0.0, 0.0};
    double y[4];
    chain_taylor(4, b, k, x, v, y);
    const double scale = std::exp(-2 * P1 * x);
    for (int j = 0; j < 4; ++j) w.s[j] = scale * y[j];
  } else {
    const DFormPieces d(p, x);
    w.s[0] = d.e1 * d.e1;
    w.s[1] = d.e1 * -std::expm1(-P1 * x) / P1;
    w.s[2] = d.variance_derivative(p);
    w.s[3] = d.variance(p);
  }
  return w;
}

// g(w) = 1 - (1 - e^{-w}) / w = sum_{k>=1} (-1)^{k+1} w^k / (k+1)!.
double one_minus_psi_ratio(double w) {
  if (w >= 1.0) return 1.0 + std::expm1(-w) / w;
  double term = w / 2, sum = term;
  for (int k = 2; k < 40 && std::fabs(term) > 1e-18 * sum; ++k) {
    term *= -w / (k + 1);
    sum += term;
  }
  return sum;
}

// Phi(i) - Phi(j) = kappa lambda log1p((i - j) / (lambda + j)), i >= j, in long double.
long double rate_difference(const NoiseParameters& p, int i, int j) {
  if (p.deterministic()) return static_cast<long double>(p.kappa()) * (i - j);
  const long double l = p.lambda();
  return static_cast<long double>(p.kappa()) * l * std::log1p(static_cast<long double>(i - j) / (l + j));
}

// E S(inf)^j = j! / prod_{i=1..j} Phi(i), j = 0..n, in long double.
void asymptotic_moments(const NoiseParameters& p, int n, long double* m) {
  m[0] = 1;
  for (int j = 1; j <= n; ++j) m[j] = m[j - 1] * j / rate_difference(p, j, 0);
}

// Forward chain on (M_0..M_n): M_j' = j M_{j-1} - Phi(j) M_j, M(0) = e0; diagonal shifted by Phi(n).
long double moment_forward(const NoiseParameters& p, long double x, int n) {
  long double b[kMaxStates] = {}, k[kMaxStates] = {}, v[kMaxStates] = {1}, y[kMaxStates] = {};
  for (int j = 0; j <= n; ++j) {
    b[j] = rate_difference(p, n, j);
    k[j] = j;
  }
  chain_taylor(n + 1, b, k, x, v, y);
  return std::exp(-rate_difference(p, n, 0) * x) * y[n];
}

// R_n(x) = E S(inf)^n - E S(x)^n >= 0. R_j, j = 1..n, obeys R_j' = j R_{j-1} - Phi(j) R_j with
// R_j(0) = E S(inf)^j: exp(x A) by scaling and squaring, each factor a nonnegative Taylor sum.
long double moment_complement(const NoiseParameters& p, long double x, int n, const long double* minf) {
  const long double phin = rate_difference(p, n, 0);
  int s = 0;
  long double hstep = x;
  while (phin * hstep > 1) {
    hstep /= 2;
    ++s;
  }
  long double b[kMaxStates] = {}, k[kMaxStates] = {};
  for (int j = 1; j <= n; ++j) {
    b[j - 1] = rate_difference(p, n, j);
    k[j - 1] = j;
  }
  long double F[kMaxOrder][kMaxOrder] = {};
  const long double scale = std::exp(-phin * hstep);
  for (int c = 0; c < n; ++c) {
    long double e[kMaxStates] = {}, col[kMaxStates];
    e[c] = 1;
    chain_taylor(n, b, k, hstep, e, col);
    for (int r = c; r < n; ++r) F[r][c] = scale * col[r];
  }
  for (int it = 0; it < s; ++it) {
    long double G[kMaxOrder][kMaxOrder] = {};
    for (int r = 0; r < n; ++r)
      for (int c = 0; c <= r; ++c) {
        long double acc = 0;
        for (int q = c; q <= r; ++q) acc += F[r][q] * F[q][c];
        G[r][c] = acc;
      }
    std::copy(&G[0][0], &G[0][0] + kMaxOrder * kMaxOrder, &F[0][0]);
  }
  long double rn = 0;
  for (int c = 0; c < n; ++c) rn += F[n - 1][c] * minf[c + 1];
  return rn;
}

double raw_moment_unchecked(const NoiseParameters& p, double x, int n) {
  if (p.deterministic()) return std::pow(psi(p.P1(), x), n);
  const long double xl = x;
  const long double phi1 = rate_difference(p, 1, 0);
  if (phi1 * xl < kMomentForwardBelow) return static_cast<double>(moment_forward(p, xl, n));
  long double minf[kMaxStates];
  asymptotic_moments(p, n, minf);
  if (phi1 * xl > 1000) return static_cast<double>(minf[n]);  // R_n < e^{-1000} E S(inf)^n
  const long double rn = moment_complement(p, xl, n, minf);
  // Where S(x)^n has not yet converged (R_n > E S(inf)^n / 2: heavy noise, Phi(1..n) clustered)
  // the subtraction would cancel; the forward chain is then still short (Phi(n) x < about 60).
  if (rn > minf[n] / 2) return static_cast<double>(moment_forward(p, xl, n));
  return static_cast<double>(minf[n] - rn);
}

}  // namespace

double mean(const NoiseParameters& p, double x) {
  check_x("janssen::mean", "x", x);
  return psi(p.P1(), x);
}

double variance(const NoiseParameters& p, double x) {
  check_x("janssen::variance", "x", x);
  return variance_unchecked(p, x);
}

double covariance(const NoiseParameters& p, double x, double y) {
  check_x("janssen::covariance", "x", x);
  check_x("janssen::covariance", "y", y);
  if (p.deterministic()) return 0.0;
  const double lo = std::min(x, y), lag = std::fabs(y - x);
  return exp_neg(p.P1(), p.P1_lo(), lag) * variance_unchecked(p, lo);
}

double covariance_lag(const NoiseParameters& p, double x, double dx) {
  check_x("janssen::covariance_lag", "x", x);
  check::finite("janssen::covariance_lag", "dx", dx);
  if (!(x + dx > 0))
    check::fail("janssen::covariance_lag", "dx", dx, "a finite value with x + dx > 0 (x = " + check::format_value(x) + ")");
  if (p.deterministic()) return 0.0;
  // Cov[S(x), S(x + dx)] = e^{-P1 |dx|} V(min(x, x + dx)).
  const double lo = dx >= 0 ? x : x + dx;
  return exp_neg(p.P1(), p.P1_lo(), std::fabs(dx)) * variance_unchecked(p, lo);
}

double correlation(const NoiseParameters& p, double x, double y) {
  check_x("janssen::correlation", "x", x);
  check_x("janssen::correlation", "y", y);
  if (p.deterministic()) return 0.0;
  if (x == y) return 1.0;
  const double lo = std::min(x, y), hi = std::max(x, y);
  const double vlo = variance_unchecked(p, lo), vhi = variance_unchecked(p, hi);
  // Both variances underflow only for x, y below about 1e-100, where V = D x^3 / 3 (1 + O(P1 x)).
  const double ratio = vhi > 0 ? vlo / vhi : (lo / hi) * (lo / hi) * (lo / hi);
  return exp_neg(p.P1(), p.P1_lo(), hi - lo) * std::sqrt(ratio);
}

double window_mean(const NoiseParameters& p, double x, double h) {
  check_x("janssen::window_mean", "x", x);
  check::positive("janssen::window_mean", "h", h);
  // 1 - e^{-P1 x} psi(P1, h) / h = (1 - e^{-P1 x}) + e^{-P1 x} g(P1 h).
  const double P1 = p.P1();
  return -std::expm1(-P1 * x) + std::exp(-P1 * x) * one_minus_psi_ratio(P1 * h);
}

double window_variance(const NoiseParameters& p, double x, double h) {
  check_x("janssen::window_variance", "x", x);
  check::positive("janssen::window_variance", "h", h);
  if (p.deterministic()) return 0.0;
  const double P1 = p.P1();
  const double one_minus_e = -std::expm1(-P1 * h);
  if (P1 * h >= kChainBelow) {
    // [V(x + h) + (1 - 2 e^{-P1 h}) V(x)] / h^2, both terms >= 0 here.
    const double vx = variance_unchecked(p, x);
    const double vxh = variance_unchecked(p, x + h);
    return (vxh + (1 - 2 * std::exp(-P1 * h)) * vx) / h / h;
  }
  // [V(x + h) - V(x) + 2 (1 - e^{-P1 h}) V(x)] / h^2 with the increment from the window chain:
  // V(x + h) - V(x) = [exp(h A) (s0, s1, s2, 0)]_3, a sum of nonnegative terms.
  const WindowState w = window_state(p, x);
  double b[4], k[4];
  window_chain(p, b, k);
  const double v[4] = {w.s[0], w.s[1], w.s[2], 0.0};
  double y[4];
  chain_taylor(4, b, k, h, v, y);
  const double dv = std::exp(-2 * P1 * h) * y[3];
  // Divided by h twice (not by h^2, which underflows for h < 1e-154): dv / h and
  // (1 - e^{-P1 h}) / h are O(1).
  return (dv / h + 2 * (one_minus_e / h) * w.s[3]) / h;
}

double mean_gs(const NoiseParameters& p, double x) {
  check_x("janssen::mean_gs", "x", x);
  return -std::expm1(-p.P1() * x);
}

double raw_moment(const NoiseParameters& p, double x, int n) {
  check_x("janssen::raw_moment", "x", x);
  check::in_range("janssen::raw_moment", "n", n, 1, kMaxOrder);
  return raw_moment_unchecked(p, x, n);
}

double mean_inf(const NoiseParameters& p) { return 1 / p.P1(); }

double variance_inf(const NoiseParameters& p) {
  if (p.deterministic()) return 0.0;
  return p.D() / (p.P1() * p.P1() * p.P2());
}

double cv2_inf(const NoiseParameters& p) {
  if (p.deterministic()) return 0.0;
  return p.D() / p.P2();
}

double window_variance_inf(const NoiseParameters& p, double h) {
  check::positive("janssen::window_variance_inf", "h", h);
  if (p.deterministic()) return 0.0;
  return 2 * (-std::expm1(-p.P1() * h) / h) * variance_inf(p) / h;
}

double raw_moment_inf(const NoiseParameters& p, int n) {
  check::in_range("janssen::raw_moment_inf", "n", n, 1, kMaxOrder);
  long double m[kMaxStates];
  asymptotic_moments(p, n, m);
  return static_cast<double>(m[n]);
}

double janssen_classical(double kappa, double x) {
  check::positive("janssen::janssen_classical", "kappa", kappa);
  check::nonnegative("janssen::janssen_classical", "x", x);
  return psi(kappa, x);
}

}  // namespace janssen
