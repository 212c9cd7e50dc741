#include "janssen/md/crystallinity.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace janssen::md {

namespace {

[[noreturn]] void bad(const std::string& what, double value, const char* constraint) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", value);
  throw std::invalid_argument("janssen::md::crystallinity: " + what + " = " + buf + " is invalid: expected " + constraint);
}

}  // namespace

void CrystallinityOptions::validate() const {
  if (!(cutoff_factor > 1.0 && cutoff_factor < std::sqrt(2.0)))
    bad("field cutoff_factor", cutoff_factor, "a value in (1, sqrt(2))");
}

Crystallinity crystallinity(const std::vector<Eigen::Vector2d>& centre, const std::vector<double>& radius,
                            const CrystallinityOptions& options) {
  options.validate();
  const std::size_t n = centre.size();
  if (n == 0) bad("argument centre.size()", 0, "at least one disk");
  if (radius.size() != n) bad("argument radius.size()", double(radius.size()), "the number of centres");
  double rmax = 0, xmin = centre[0].x(), ymin = centre[0].y(), xmax = xmin, ymax = ymin;
  for (std::size_t k = 0; k < n; ++k) {
    if (!centre[k].allFinite()) bad("argument centre[" + std::to_string(k) + "].x", centre[k].x(), "finite coordinates");
    if (!(std::isfinite(radius[k]) && radius[k] > 0))
      bad("argument radius[" + std::to_string(k) + "]", radius[k], "a finite value > 0");
    rmax = std::max(rmax, radius[k]);
    xmin = std::min(xmin, centre[k].x());
    ymin = std::min(ymin, centre[k].y());
    xmax = std::max(xmax, centre[k].x());
    ymax = std::max(ymax, centre[k].y());
  }
  // Cells of side h = the largest cutoff: neighbours lie in the 3x3 block around a disk's cell.
  const double h = 2.0 * rmax * options.cutoff_factor;
  const double span = std::max(xmax - xmin, ymax - ymin) / h;
  if (!(span < 1e9)) bad("packing extent / neighbour cutoff", span, "< 1e9 cells");
  auto cell = [&](const Eigen::Vector2d& c) {
    return std::pair<std::int64_t, std::int64_t>{std::int64_t(std::floor((c.x() - xmin) / h)),
                                                 std::int64_t(std::floor((c.y() - ymin) / h))};
  };
  // Cell indices lie in [-1, 1e9 + 1]: shifted by 1 they fit 32 bits each.
  auto key = [](std::int64_t cx, std::int64_t cy) {
    return (std::uint64_t(cx + 1) << 32) | std::uint64_t(std::uint32_t(cy + 1));
  };
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> cells;
  for (std::size_t k = 0; k < n; ++k) {
    const auto [cx, cy] = cell(centre[k]);
    cells[key(cx, cy)].push_back(k);
  }

  Crystallinity out;
  out.particles = n;
  std::complex<double> sum_psi = 0;
  double sum_abs = 0, neighbours = 0;
  std::size_t six = 0;
  for (std::size_t j = 0; j < n; ++j) {
    const auto [cx, cy] = cell(centre[j]);
    std::complex<double> psi = 0;
    std::size_t nj = 0;
    for (std::int64_t dx = -1; dx <= 1; ++dx)
      for (std::int64_t dy = -1; dy <= 1; ++dy) {
        const auto it = cells.find(key(cx + dx, cy + dy));
        if (it == cells.end()) continue;
        for (std::size_t k : it->second) {
          if (k == j) continue;
          const Eigen::Vector2d d = centre[k] - centre[j];
          const double cut = options.cutoff_factor * (radius[j] + radius[k]);
          if (d.squaredNorm() >= cut * cut) continue;
          const double theta = std::atan2(d.y(), d.x());
          psi += std::polar(1.0, 6.0 * theta);
          ++nj;
        }
      }
    if (nj > 0) psi /= double(nj);
    sum_psi += psi;
    sum_abs += std::abs(psi);
    neighbours += double(nj);
    if (nj == 6) ++six;
  }
  out.psi6_local = sum_abs / double(n);
  out.psi6_global = std::abs(sum_psi) / double(n);
  out.six_coordinated = double(six) / double(n);
  out.mean_neighbours = neighbours / double(n);
  return out;
}

}  // namespace janssen::md
