#include "janssen/silo/measure.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "janssen/silo/silo_fill.hpp"
#include "janssen/md/walls.hpp"

#include "check.hpp"

namespace janssen::silo {

namespace {

using detail::bad;

void check_snapshot(const PileSnapshot& s, const char* fn = "janssen::silo::measure") {
  const std::size_t n = s.centre.size();
  if (n == 0) bad(fn, "argument snapshot.centre.size()", 0, "at least one particle");
  if (s.top.size() != n) bad(fn, "argument snapshot.top.size()", double(s.top.size()), "the number of centres");
  if (!(std::isfinite(s.x_left) && std::isfinite(s.x_right) && s.x_right > s.x_left))
    bad(fn, "argument snapshot.x_right", s.x_right, "finite and > x_left");
  if (!std::isfinite(s.floor_y)) bad(fn, "argument snapshot.floor_y", s.floor_y, "a finite value");
  if (!(s.particle_mass > 0 && std::isfinite(s.particle_mass)))
    bad(fn, "argument snapshot.particle_mass", s.particle_mass, "a finite value > 0");
  if (!(s.particle_area > 0 && std::isfinite(s.particle_area)))
    bad(fn, "argument snapshot.particle_area", s.particle_area, "a finite value > 0");
  if (!(s.particle_extent > 0 && std::isfinite(s.particle_extent)))
    bad(fn, "argument snapshot.particle_extent", s.particle_extent, "a finite value > 0");
  if (!(s.gravity > 0 && std::isfinite(s.gravity))) bad(fn, "argument snapshot.gravity", s.gravity, "a finite value > 0");
  for (std::size_t k = 0; k < n; ++k)
    if (!s.centre[k].allFinite() || !std::isfinite(s.top[k]))
      bad(fn, "argument snapshot.centre[" + std::to_string(k) + "].y", s.centre[k].y(), "finite coordinates");
  for (std::size_t k = 0; k < s.pairs.size(); ++k) {
    const auto& c = s.pairs[k];
    if (c.i >= n || c.j >= n || c.i == c.j)
      bad(fn, "argument snapshot.pairs[" + std::to_string(k) + "].j", double(c.j), "distinct particle indices < N");
    if (!c.point.allFinite() || !c.force_on_i.allFinite())
      bad(fn, "argument snapshot.pairs[" + std::to_string(k) + "].force_on_i.y", c.force_on_i.y(), "finite values");
  }
  for (std::size_t k = 0; k < s.walls.size(); ++k) {
    const auto& c = s.walls[k];
    if (c.i >= n) bad(fn, "argument snapshot.walls[" + std::to_string(k) + "].i", double(c.i), "a particle index < N");
    if (!c.point.allFinite() || !c.force_on_particle.allFinite())
      bad(fn, "argument snapshot.walls[" + std::to_string(k) + "].force_on_particle.y", c.force_on_particle.y(),
          "finite values");
  }
}

// A branch segment from a particle centre (y = p) to a contact point (y = c) carrying the vertical
// force component fy on that particle.
struct Branch {
  double p, c, fy;
  // Vertical force the lower side exerts on the upper side across a cut strictly between p and c.
  double crossing() const { return p < c ? -fy : fy; }
};

template <class F>
void for_each_branch(const PileSnapshot& s, F&& f) {
  for (const auto& c : s.pairs) {
    f(Branch{s.centre[c.i].y(), c.point.y(), c.force_on_i.y()});
    f(Branch{s.centre[c.j].y(), c.point.y(), -c.force_on_i.y()});
  }
  for (const auto& c : s.walls) f(Branch{s.centre[c.i].y(), c.point.y(), c.force_on_particle.y()});
}

double top_surface(const PileSnapshot& s) {
  std::vector<double> x(s.centre.size());
  for (std::size_t k = 0; k < x.size(); ++k) x[k] = s.centre[k].x();
  return top_surface_height(x, s.top, s.x_left, s.x_right, s.particle_extent, s.floor_y);
}

// The wall contacts (by height, descending), the wall and floor loads and the static balance.
void wall_contacts_and_balance(const PileSnapshot& s, Measurement& m) {
  const double R = 0.5 * (s.x_right - s.x_left);
  for (const auto& c : s.walls) {
    const double fy = c.force_on_particle.y();
    if (c.wall == Boundary::floor) {
      m.floor_load += fy;
      continue;
    }
    WallContact w;
    w.wall = c.wall;
    w.height = c.point.y();
    w.depth = (m.top_height - w.height) / R;
    w.normal = c.wall == Boundary::left_wall ? c.force_on_particle.x() : -c.force_on_particle.x();
    w.shear = fy;
    (c.wall == Boundary::left_wall ? m.wall_shear_left : m.wall_shear_right) += fy;
    m.wall_contacts.push_back(w);
  }
  std::stable_sort(m.wall_contacts.begin(), m.wall_contacts.end(),
                   [](const WallContact& a, const WallContact& b) { return a.height > b.height; });
  m.balance_relative = (m.wall_shear_left + m.wall_shear_right + m.floor_load - m.total_weight) / m.total_weight;

}

// sigma_v on the depth grid y_k = H - k dx R above the floor.
void cross_sections(const PileSnapshot& s, double dx, Measurement& m) {
  const double width = s.x_right - s.x_left;
  const double R = 0.5 * width;
  std::vector<double> heights;
  for (std::size_t k = 1;; ++k) {
    const double y = m.top_height - double(k) * dx * R;
    if (!(y > s.floor_y)) break;
    heights.push_back(y);
  }
  std::vector<double> force(heights.size(), 0.0);
  for_each_branch(s, [&](const Branch& b) {
    const double lo = std::min(b.p, b.c), hi = std::max(b.p, b.c);
    if (!(hi > lo)) return;
    // heights are decreasing: y_k = H - k dx R; indices with lo < y_k < hi.
    const double kmin = (m.top_height - hi) / (dx * R), kmax = (m.top_height - lo) / (dx * R);
    const long first = std::max(1L, long(std::floor(kmin)) + 1);
    const long last = std::min(long(heights.size()), long(std::ceil(kmax)));
    for (long k = first; k <= last; ++k) {
      const double y = heights[std::size_t(k - 1)];
      if (lo < y && y < hi) force[std::size_t(k - 1)] += b.crossing();
    }
  });
  m.sections.reserve(heights.size());
  for (std::size_t k = 0; k < heights.size(); ++k)
    m.sections.push_back(Section{heights[k], double(k + 1) * dx, force[k] / width});

}

// Love-Weber slabs from the top down, each of height slab_height R, fully above the floor.
void love_weber_slabs(const PileSnapshot& s, double slab_height, Measurement& m) {
  const double width = s.x_right - s.x_left;
  const double R = 0.5 * width;
  const double h = slab_height * R;
  for (std::size_t k = 0;; ++k) {
    const double y_hi = m.top_height - double(k) * h, y_lo = y_hi - h;
    if (y_lo < s.floor_y) break;
    LoveWeberSlab slab;
    slab.y_lo = y_lo;
    slab.y_hi = y_hi;
    slab.depth_mid = (m.top_height - 0.5 * (y_lo + y_hi)) / R;
    double integral = 0, lw = 0;
    for_each_branch(s, [&](const Branch& b) {
      const double lo = std::max(std::min(b.p, b.c), y_lo), hi = std::min(std::max(b.p, b.c), y_hi);
      if (hi > lo) integral += b.crossing() * (hi - lo);
      if (y_lo <= b.p && b.p < y_hi) lw += (b.c - b.p) * b.fy;
    });
    for (const auto& c : s.centre)
      if (y_lo <= c.y() && c.y() < y_hi) ++slab.particles;
    slab.sigma_cut_mean = integral / (width * h);
    slab.sigma_love_weber = -lw / (width * h);
    m.slabs.push_back(slab);
  }
}

}  // namespace

void validate_snapshot(const PileSnapshot& s, const char* function) { check_snapshot(s, function); }

PileSnapshot make_snapshot(const md::System& sys) {
  const auto& w = sys.walls();
  const bool silo = w.size() == 3 && w[md::silo_floor].nx == 0 && w[md::silo_floor].ny == 1 && w[md::silo_left_wall].nx == 1 &&
                    w[md::silo_left_wall].ny == 0 && w[md::silo_right_wall].nx == -1 && w[md::silo_right_wall].ny == 0;
  if (!silo) bad("janssen::silo::make_snapshot", "argument system.walls().size()", double(w.size()), "the silo_walls() layout");
  PileSnapshot s;
  s.floor_y = w[md::silo_floor].offset;
  s.x_left = w[md::silo_left_wall].offset;
  s.x_right = -w[md::silo_right_wall].offset;
  s.gravity = sys.material().gravity;
  s.particle_mass = sys.material().mass;
  const md::Particles& p = sys.particles();
  const std::size_t n = p.size();
  if (n > 0) {
    s.particle_area = 3.141592653589793238462643383279502884 * p.a[0] * p.b[0];
    s.particle_extent = p.a[0];
  }
  s.centre.resize(n);
  s.top.resize(n);
  s.velocity.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    s.centre[i] = {p.x[i], p.y[i]};
    s.velocity[i] = {p.vx[i], p.vy[i]};
    s.top[i] = p.y[i] + ellipse_half_height(p.a[i], p.b[i], p.angle[i]);
  }
  for (const md::Contact& c : sys.contacts()) {
    if (c.kind == md::ContactKind::particle_particle) {
      s.pairs.push_back({c.i, c.j, {c.cx, c.cy}, {c.fx, c.fy}});
    } else {
      const Boundary b = c.j == md::silo_floor ? Boundary::floor
                         : c.j == md::silo_left_wall ? Boundary::left_wall
                                                 : Boundary::right_wall;
      s.walls.push_back({c.i, b, {c.cx, c.cy}, {c.fx, c.fy}});
    }
  }
  s.kinetic_energy = sys.kinetic_energy();
  return s;
}

void MeasureOptions::validate() const {
  if (!(std::isfinite(section_spacing) && section_spacing > 0))
    bad("janssen::silo::MeasureOptions", "field section_spacing", section_spacing, "a finite value > 0");
  if (!(std::isfinite(love_weber_slab) && love_weber_slab > 0))
    bad("janssen::silo::MeasureOptions", "field love_weber_slab", love_weber_slab, "a finite value > 0");
}

double cut_vertical_stress(const PileSnapshot& s, double y) {
  double f = 0;
  for_each_branch(s, [&](const Branch& b) {
    if ((b.p < y && y < b.c) || (b.c < y && y < b.p)) f += b.crossing();
  });
  return f / (s.x_right - s.x_left);
}

Measurement measure(const PileSnapshot& s, const MeasureOptions& options) {
  options.validate();
  check_snapshot(s);
  Measurement m;
  const std::size_t n = s.centre.size();
  const double width = s.x_right - s.x_left;
  const double R = 0.5 * width;
  m.half_width = R;
  m.particles = n;
  // Bounded work: at most 1e6 particle-wide columns of the top surface.
  const double columns = width / (2.0 * s.particle_extent);
  if (!(columns <= 1e6)) bad("janssen::silo::measure", "silo width / particle size", columns, "<= 1e6");
  m.top_height = top_surface(s);
  m.total_weight = double(n) * s.particle_mass * s.gravity;
  const double fill_height = m.top_height - s.floor_y;
  if (!(fill_height > 0)) bad("janssen::silo::measure", "top surface height above the floor", fill_height, "> 0");
  // Bounded work: at most 1e6 sections and slabs (a stray particle far above the pile, or a tiny spacing).
  const double grid_points = fill_height / (std::min(options.section_spacing, options.love_weber_slab) * R);
  if (!(grid_points <= 1e6))
    bad("janssen::silo::measure", "fill height / (min(section_spacing, love_weber_slab) R)", grid_points,
        "<= 1e6 sections (a particle far above the pile, or a spacing too small)");
  m.gamma = m.total_weight / (width * fill_height);
  m.packing_fraction = double(n) * s.particle_area / (width * fill_height);
  m.kinetic_energy = s.kinetic_energy;

  // Coordination.
  std::size_t pp = 0;
  for (const auto& c : s.pairs)
    if (c.force_on_i.squaredNorm() > 0) ++pp;
  std::size_t pw = 0;
  for (const auto& c : s.walls)
    if (c.force_on_particle.squaredNorm() > 0) ++pw;
  m.coordination_number = 2.0 * double(pp) / double(n);
  m.coordination_with_walls = (2.0 * double(pp) + double(pw)) / double(n);

  wall_contacts_and_balance(s, m);
  cross_sections(s, options.section_spacing, m);
  love_weber_slabs(s, options.love_weber_slab, m);
  return m;
}

DimensionlessProfiles dimensionless(const Measurement& m) {
  if (!(m.half_width > 0 && m.gamma > 0 && std::isfinite(m.gamma)))
    bad("janssen::silo::dimensionless", "argument m.gamma", m.gamma, "a measurement with R > 0 and gamma > 0");
  DimensionlessProfiles d;
  d.half_width = m.half_width;
  d.gamma = m.gamma;
  const double force_scale = m.half_width * m.half_width * m.gamma, stress_scale = m.half_width * m.gamma;
  d.wall.reserve(m.wall_contacts.size());
  for (const auto& w : m.wall_contacts)
    d.wall.push_back({w.depth, w.wall == Boundary::right_wall, w.normal / force_scale, w.shear / force_scale});
  d.sections.reserve(m.sections.size());
  for (const auto& s : m.sections) d.sections.push_back({s.depth, s.sigma_v / stress_scale});
  return d;
}

double top_surface_height(const std::vector<double>& x, const std::vector<double>& top, double x_left, double x_right,
                          double extent, double floor_y) {
  const double width = x_right - x_left;
  const std::size_t columns = std::max<std::size_t>(1, std::size_t(std::floor(width / (2.0 * extent))));
  const double cw = width / double(columns);
  std::vector<double> highest(columns, floor_y);
  for (std::size_t k = 0; k < x.size(); ++k) {
    const double u = (x[k] - x_left) / cw;
    const std::size_t col = std::size_t(std::clamp(u, 0.0, double(columns) - 0.5));
    highest[col] = std::max(highest[col], top[k]);
  }
  double sum = 0;
  for (double h : highest) sum += h;
  return sum / double(columns);
}

}  // namespace janssen::silo
