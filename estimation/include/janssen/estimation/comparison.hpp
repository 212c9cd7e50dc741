#pragma once
// Comparisons of a quantity between two settings measured on the same realization seeds (common
// random numbers; docs/studies.md), and the Holm correction of a family of such tests.
//
// Paired difference: over the n pairs (a_i, b_i) with both finite, d_i = a_i - b_i,
//   d = (1/n) sum d_i,  s_d = sqrt(sum (d_i - d)^2 / (n - 1)),  SE = s_d / sqrt(n),
//   t = d / SE ~ Student t(n - 1) under "no difference" (normal d_i), p = 2 P(T_{n-1} >= |t|).
// Holm (1979): with the m p-values sorted, p_(1) <= ... <= p_(m),
//   p_holm_(k) = min(1, max_{j <= k} (m - j + 1) p_(j)),
// which controls the family-wise error rate at any level alpha (p_holm < alpha) whatever the
// dependence between the tests.
#include <vector>

namespace janssen::estimation {

struct PairedDifference {
  int n = 0;             // pairs with both values finite
  double difference = 0; // mean of a_i - b_i
  double sd = 0;         // sd of the differences (nan for n < 2)
  double se = 0;         // sd / sqrt(n) (nan for n < 2)
  double t = 0;          // difference / se (nan for n < 2; +-inf when se = 0 and difference != 0)
  double p = 0;          // two-sided (nan for n < 2; 1 when every d_i = 0)
};

// a, b: one entry per seed (same length; std::invalid_argument otherwise). Non-finite entries
// drop their pair.
PairedDifference paired_difference(const std::vector<double>& a, const std::vector<double>& b);

// Holm-adjusted p-values in the order of `p`; non-finite entries are not part of the family and
// stay nan. Throws std::invalid_argument for a finite p outside [0, 1].
std::vector<double> holm_adjust(const std::vector<double>& p);

}  // namespace janssen::estimation
