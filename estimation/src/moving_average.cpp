#include "janssen/estimation/moving_average.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "janssen/check.hpp"

namespace janssen::estimation {

void MovingAverageOptions::validate() const {
  const char* fn = "janssen::estimation::MovingAverageOptions::validate";
  if (!(step_fraction > 0 && step_fraction <= 1)) check::fail(fn, "step_fraction", step_fraction, "a value in (0, 1]");
  if (!std::isfinite(x_begin)) check::fail(fn, "x_begin", x_begin, "a finite depth (negative: first section)");
  if (!std::isfinite(x_end)) check::fail(fn, "x_end", x_end, "a finite depth (negative: last section)");
  if (x_begin >= 0 && x_end >= 0 && !(x_end > x_begin))
    check::fail(fn, "x_end", x_end, "a depth > x_begin = " + check::format_value(x_begin));
}

namespace {

// Integral of the piecewise-linear interpolant of the sections from x.front() to t.
class SectionIntegral {
 public:
  explicit SectionIntegral(const CrossSections& s) : s_(s), cum_(s.size(), 0.0) {
    for (std::size_t j = 1; j < s.size(); ++j)
      cum_[j] = cum_[j - 1] + 0.5 * (s.S[j] + s.S[j - 1]) * (s.x[j] - s.x[j - 1]);
  }
  double at(double t) const {
    const auto& x = s_.x;
    std::size_t j = static_cast<std::size_t>(std::upper_bound(x.begin(), x.end(), t) - x.begin());
    if (j == 0) return 0.0;
    if (j >= x.size()) return cum_.back();
    --j;  // x[j] <= t < x[j+1]
    const double w = (t - x[j]) / (x[j + 1] - x[j]);
    const double st = s_.S[j] + w * (s_.S[j + 1] - s_.S[j]);
    return cum_[j] + 0.5 * (s_.S[j] + st) * (t - x[j]);
  }

 private:
  const CrossSections& s_;
  std::vector<double> cum_;
};

}  // namespace

double nonnegative_stress_depth(const CrossSections& sections) {
  sections.validate();
  std::size_t j = sections.size();
  while (j > 0 && sections.S[j - 1] >= 0) --j;
  if (j == sections.size())
    throw std::domain_error("janssen::estimation::nonnegative_stress_depth: the deepest cross-section has S = " +
                            check::format_value(sections.S.back()) + " < 0; K = normal / S is undefined");
  return sections.x[j];
}

WindowSeries moving_averages(const WallContacts& wall, const CrossSections& sections, double h,
                             const MovingAverageOptions& options) {
  const char* fn = "janssen::estimation::moving_averages";
  check::positive(fn, "h", h);
  options.validate();
  wall.validate();
  sections.validate();
  const double a0 = options.x_begin < 0 ? nonnegative_stress_depth(sections) : options.x_begin;
  const double a1 = options.x_end < 0 ? sections.x.back() : options.x_end;
  if (a0 < sections.x.front() || a1 > sections.x.back())
    throw std::invalid_argument(std::string(fn) + ": depth range [" + check::format_value(a0) + ", " +
                                check::format_value(a1) + "] is outside the cross-sections [" +
                                check::format_value(sections.x.front()) + ", " +
                                check::format_value(sections.x.back()) + "]");
  if (!(a1 - a0 >= h))
    throw std::invalid_argument(std::string(fn) + ": argument h = " + check::format_value(h) +
                                " is invalid: expected a window no longer than the depth range " +
                                check::format_value(a1 - a0));

  // Contacts sorted by depth with prefix sums of the forces.
  std::vector<std::size_t> order(wall.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t i, std::size_t j) { return wall.x[i] < wall.x[j]; });
  std::vector<double> xs(order.size()), cum_n(order.size() + 1, 0.0), cum_t(order.size() + 1, 0.0);
  for (std::size_t r = 0; r < order.size(); ++r) {
    xs[r] = wall.x[order[r]];
    cum_n[r + 1] = cum_n[r] + wall.normal[order[r]];
    cum_t[r + 1] = cum_t[r] + wall.shear[order[r]];
  }
  const SectionIntegral integral(sections);

  WindowSeries out;
  out.h = h;
  const double step = options.step_fraction * h;
  // Number of windows [a0 + i step, a0 + i step + h) inside [a0, a1]; the tolerance keeps a window
  // that ends at a1 up to rounding.
  const double span = (a1 - a0 - h) / step;
  const auto count = static_cast<std::size_t>(std::floor(span * (1 + 1e-12) + 1e-9)) + 1;
  for (std::size_t i = 0; i < count; ++i) {
    const double a = a0 + static_cast<double>(i) * step;
    const double b = std::min(a + h, a1);
    const auto lo = static_cast<std::size_t>(std::lower_bound(xs.begin(), xs.end(), a) - xs.begin());
    const auto hi = static_cast<std::size_t>(std::lower_bound(xs.begin(), xs.end(), b) - xs.begin());
    const double normal = (cum_n[hi] - cum_n[lo]) / (2 * h);
    const double shear = (cum_t[hi] - cum_t[lo]) / (2 * h);
    const double S = (integral.at(b) - integral.at(a)) / h;
    if (!(S > 0))
      throw std::domain_error(std::string(fn) + ": the window average of S over [" + check::format_value(a) +
                              ", " + check::format_value(b) +
                              ") is 0, so K = normal / S is undefined; start the depth range below the top surface");
    out.x_begin.push_back(a);
    out.normal.push_back(normal);
    out.shear.push_back(shear);
    out.S.push_back(S);
    out.K.push_back(normal / S);
    out.G.push_back(shear / S);
    out.mu_defined.push_back(normal > 0 ? 1 : 0);
    out.mu.push_back(normal > 0 ? shear / normal : 0.0);
  }
  return out;
}

}  // namespace janssen::estimation
