#include "janssen/estimation/comparison.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

#include <boost/math/distributions/students_t.hpp>

namespace janssen::estimation {

namespace {
const double kNaN = std::numeric_limits<double>::quiet_NaN();
}

PairedDifference paired_difference(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size())
    throw std::invalid_argument("paired_difference: a.size() = " + std::to_string(a.size()) +
                                " and b.size() = " + std::to_string(b.size()) + ": expected equal lengths");
  std::vector<double> d;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::isfinite(a[i]) && std::isfinite(b[i])) d.push_back(a[i] - b[i]);
  PairedDifference r;
  r.n = int(d.size());
  r.difference = r.sd = r.se = r.t = r.p = kNaN;
  if (d.empty()) return r;
  r.difference = std::accumulate(d.begin(), d.end(), 0.0) / double(r.n);
  if (r.n < 2) return r;
  double ss = 0;
  for (double x : d) ss += (x - r.difference) * (x - r.difference);
  r.sd = std::sqrt(ss / double(r.n - 1));
  r.se = r.sd / std::sqrt(double(r.n));
  if (r.se == 0) {
    r.t = r.difference == 0 ? 0 : std::copysign(std::numeric_limits<double>::infinity(), r.difference);
    r.p = r.difference == 0 ? 1 : 0;
    return r;
  }
  r.t = r.difference / r.se;
  const boost::math::students_t dist(double(r.n - 1));
  r.p = std::min(1.0, 2 * boost::math::cdf(boost::math::complement(dist, std::abs(r.t))));
  return r;
}

std::vector<double> holm_adjust(const std::vector<double>& p) {
  std::vector<std::size_t> idx;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!std::isfinite(p[i])) continue;
    if (p[i] < 0 || p[i] > 1)
      throw std::invalid_argument("holm_adjust: p[" + std::to_string(i) + "] = " + std::to_string(p[i]) +
                                  ": expected a probability in [0, 1]");
    idx.push_back(i);
  }
  std::stable_sort(idx.begin(), idx.end(), [&](std::size_t x, std::size_t y) { return p[x] < p[y]; });
  std::vector<double> out(p.size(), kNaN);
  const double m = double(idx.size());
  double running = 0;
  for (std::size_t k = 0; k < idx.size(); ++k) {
    running = std::max(running, std::min(1.0, (m - double(k)) * p[idx[k]]));
    out[idx[k]] = running;
  }
  return out;
}

}  // namespace janssen::estimation
