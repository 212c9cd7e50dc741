#pragma once
// psi(c, x) = (1 - exp(-c x)) / c = int_0^x exp(-c u) du, = x for c = 0: E S(x) = psi(Phi(1), x)
// (paper eq 10, docs/theory.md), the solution of S' = 1 - c S from S(0) = 0.
#include <cmath>

namespace janssen {

inline double psi(double c, double x) { return c == 0 ? x : -std::expm1(-c * x) / c; }

}  // namespace janssen
