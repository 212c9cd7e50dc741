#include "janssen/silo/heap_measure.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "check.hpp"

namespace janssen::silo {

namespace {

constexpr double pi = 3.141592653589793238462643383279502884;

[[noreturn]] void bad(const std::string& what, double value, const char* constraint) {
  throw std::invalid_argument("janssen::silo::measure_heap: " + what + " = " + detail::format_number(value) +
                              " is invalid: expected " + constraint);
}

// Least-squares slope of (x, y).
double slope(const std::vector<double>& x, const std::vector<double>& y) {
  double mx = 0, my = 0;
  for (std::size_t k = 0; k < x.size(); ++k) mx += x[k], my += y[k];
  mx /= double(x.size()), my /= double(x.size());
  double sxy = 0, sxx = 0;
  for (std::size_t k = 0; k < x.size(); ++k) sxy += (x[k] - mx) * (y[k] - my), sxx += (x[k] - mx) * (x[k] - mx);
  return sxy / sxx;
}

}  // namespace

void HeapOptions::validate() const {
  detail::require_field("HeapOptions", std::isfinite(release_x), "release_x", release_x, "a finite value [m]");
  detail::require_field("HeapOptions", std::isfinite(bin_width) && bin_width > 0, "bin_width", bin_width,
                        "a finite value > 0 (units of L)");
}

HeapMeasurement measure_heap(const PileSnapshot& s, const HeapOptions& o) {
  o.validate();
  validate_snapshot(s, "janssen::silo::measure_heap");
  HeapMeasurement h;
  h.particles = s.centre.size();
  h.total_weight = double(h.particles) * s.particle_mass * s.gravity;
  const double cw = 2 * s.particle_extent;
  // Columns k = ..., -1, 0, 1, ...: [release_x + (k - 1/2) cw, release_x + (k + 1/2) cw), inside the walls.
  const long kmin = long(std::ceil((s.x_left - o.release_x) / cw - 0.5)), kmax = long(std::floor((s.x_right - o.release_x) / cw + 0.5)) - 1;
  if (!(kmax - kmin <= 1000000)) bad("floor length / particle size", double(kmax - kmin), "<= 1e6 columns");
  if (!(kmin <= 0 && kmax >= 0)) bad("argument options.release_x", o.release_x, "a release point between the walls");
  std::vector<double> top(std::size_t(kmax - kmin + 1), s.floor_y);
  std::vector<bool> used(top.size(), false);
  for (std::size_t i = 0; i < s.centre.size(); ++i) {
    const long k = std::clamp(long(std::floor((s.centre[i].x() - o.release_x) / cw + 0.5)), kmin, kmax);
    top[std::size_t(k - kmin)] = std::max(top[std::size_t(k - kmin)], s.top[i]);
    used[std::size_t(k - kmin)] = true;
  }
  for (long k = kmin; k <= kmax; ++k) {
    h.surface.push_back({double(k) * cw, top[std::size_t(k - kmin)] - s.floor_y});
    h.height = std::max(h.height, top[std::size_t(k - kmin)] - s.floor_y);
  }
  long kl = 0, kr = 0;
  if (!used[std::size_t(-kmin)]) bad("particles in the column under the release point", 0, "at least one");
  while (kl - 1 >= kmin && used[std::size_t(kl - 1 - kmin)]) --kl;
  while (kr + 1 <= kmax && used[std::size_t(kr + 1 - kmin)]) ++kr;
  h.base_left = (double(kl) - 0.5) * cw;
  h.base_right = (double(kr) + 0.5) * cw;
  h.half_base_width = 0.5 * (h.base_right - h.base_left);
  const double L = h.half_base_width;
  double area = 0;
  for (long k = kl; k <= kr; ++k) area += (top[std::size_t(k - kmin)] - s.floor_y) * cw;
  h.gamma = h.total_weight / area;
  for (const auto& c : s.centre) {
    const double X = c.x() - o.release_x;
    if (X < h.base_left || X > h.base_right) ++h.outside_particles;
  }

  // Angle of repose on each flank.
  for (int side : {-1, 1}) {
    std::vector<double> xs, ys;
    for (long k = kl; k <= kr; ++k) {
      const double X = double(k) * cw;
      if (X * side < 0.2 * L || X * side > 0.8 * L) continue;
      xs.push_back(X * side);
      ys.push_back(top[std::size_t(k - kmin)] - s.floor_y);
    }
    if (xs.size() < 3) bad(side < 0 ? "occupied columns on the left flank" : "occupied columns on the right flank",
                           double(xs.size()), "at least 3 in 0.2 L <= |X| <= 0.8 L");
    const double a = std::atan(std::abs(slope(xs, ys))) * 180 / pi;
    (side < 0 ? h.angle_left : h.angle_right) = a;
  }
  h.angle_of_repose = 0.5 * (h.angle_left + h.angle_right);

  // Floor forces and the binned base pressure.
  for (const auto& c : s.walls) {
    if (c.wall != Boundary::floor) {
      ++h.side_wall_contacts;
      continue;
    }
    h.floor.push_back({c.point.x() - o.release_x, c.force_on_particle.y(), c.force_on_particle.x()});
    h.floor_normal += c.force_on_particle.y();
  }
  h.balance_relative = (h.floor_normal - h.total_weight) / h.total_weight;
  h.mean_pressure = h.floor_normal / (2 * L);
  const double bw = o.bin_width * L;
  const long b0 = long(std::floor(h.base_left / bw + 0.5)), b1 = long(std::ceil(h.base_right / bw - 0.5));
  for (long b = b0; b <= b1; ++b) {
    PressureBin p;
    p.X = double(b) * bw / L;
    double f = 0;
    for (const auto& c : h.floor)
      if (c.X >= (double(b) - 0.5) * bw && c.X < (double(b) + 0.5) * bw) f += c.normal, ++p.contacts;
    p.pressure = f / bw / h.mean_pressure;
    h.pressure.push_back(p);
  }
  return h;
}

StressFieldProfile heap_stress_field(const PileSnapshot& s, const HeapMeasurement& h, double release_x,
                                     const CgOptions& o, double G) {
  if (!(std::isfinite(G) && G > 0))
    throw std::invalid_argument("janssen::silo::heap_stress_field: argument grid_spacing = " + detail::format_number(G) +
                                " is invalid: expected a finite value > 0 (units of L)");
  const double L = h.half_base_width, H = s.floor_y + h.height;
  const double cols = std::max(2.0, std::round((h.base_right - h.base_left) / (G * L)));
  const double rows = std::floor(h.height / (G * L) * (1 - 1e-12)) + 1;
  if (!(cols * rows <= 1e7)) bad("heap grid nodes", cols * rows, "<= 1e7");
  StressFieldProfile p;
  p.options = o;
  p.length_scale = L;
  p.stress_scale = L * h.gamma;
  p.origin_x = release_x;
  p.top_height = H;
  const std::size_t ny = std::size_t(rows);
  p.grid = coarse_grain_grid(s, o, release_x + h.base_left, (h.base_right - h.base_left) / cols, std::size_t(cols) + 1,
                             H - double(ny - 1) * G * L, G * L, ny);
  return p;
}

}  // namespace janssen::silo
