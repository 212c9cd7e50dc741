#pragma once
// Moment chains without cancellation (internal to janssen::core; docs/theory.md): the Taylor
// series of exp(t B) v for a lower-bidiagonal B whose shifted entries are all >= 0, so every term
// is >= 0.
#include <algorithm>
#include <cmath>

namespace janssen::detail {

constexpr int kMaxChainStates = 9;  // raw moments up to order 8 and the constant

// y = sum_m (t B)^m v / m!, the Taylor series of exp(t B) v, for the n x n lower-bidiagonal B
// with diagonal b[j] >= 0 and sub-diagonal k[j] = B(j, j-1) >= 0 (k[0] unused), v >= 0, n <= 9.
// All terms are >= 0. Stops once m >= n + t max(b) and every component's term is below 2^-56 of
// its sum.
template <class Real>
void chain_taylor(int n, const Real* b, const Real* k, Real t, const Real* v, Real* y) {
  Real term[kMaxChainStates];
  Real bmax = 0;
  for (int j = 0; j < n; ++j) {
    term[j] = v[j];
    y[j] = v[j];
    bmax = std::max(bmax, b[j]);
  }
  const Real tol = Real(1.0 / 72057594037927936.0);  // 2^-56
  const int m_min = n + static_cast<int>(t * bmax);
  for (int m = 1; m < 100000; ++m) {
    const Real c = t / m;
    bool small = m >= m_min;
    for (int j = n - 1; j >= 0; --j) {
      term[j] = c * (j > 0 ? b[j] * term[j] + k[j] * term[j - 1] : b[j] * term[j]);
      y[j] += term[j];
      small = small && term[j] <= tol * y[j];
    }
    if (small) return;
  }
}

// Var S(x) of a subordinator with Phi(1) = P1 and D = 2 Phi(1) - Phi(2) >= 0 by the chain on
// (1, E S, (E S)^2, V): diagonal -(0, P1, 2 P1, Phi(2)), couplings (1, 2, D). Shifted by 2 P1 the
// diagonal is (2 P1, P1, 0, D) >= 0. For P1 x small (the series has about P1 x terms).
inline double variance_chain(double P1, double D, double x) {
  const double b[4] = {2 * P1, P1, 0.0, D};
  const double k[4] = {0.0, 1.0, 2.0, D};
  const double v[4] = {1.0, 0.0, 0.0, 0.0};
  double y[4];
  chain_taylor(4, b, k, x, v, y);
  return std::exp(-2 * P1 * x) * y[3];
}

}  // namespace janssen::detail
