// Measurement mathematics on synthetic snapshots in exact static equilibrium.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "janssen/silo/measure.hpp"

using namespace janssen::md;
using namespace janssen::silo;

namespace {

// A column of n disks of radius r stacked at x = 0 on the floor of a silo of half-width R = r
// (each disk touches both walls). Disk k (from the bottom) carries wall shear s_k on each wall
// (upward, positive) with wall normal force N_k; the force from the disk below balances the
// weights above minus the shear above, so the snapshot is in exact static equilibrium.
PileSnapshot stacked_column(int n, double r, double m, double g) {
  PileSnapshot s;
  s.x_left = -r;
  s.x_right = r;
  s.floor_y = 0;
  s.particle_mass = m;
  s.gravity = g;
  s.particle_area = M_PI * r * r;
  s.particle_extent = r;
  std::vector<double> shear(n);
  for (int k = 0; k < n; ++k) {
    s.centre.push_back({0.0, r + 2 * r * k});
    s.top.push_back(2 * r * (k + 1));
    shear[k] = 0.1 * m * g * (1 + (k % 3));  // each wall
    const double normal = 0.5 * m * g * (1 + k % 2);
    s.walls.push_back({std::size_t(k), Boundary::left_wall, {-r, r + 2 * r * k}, {normal, shear[k]}});
    s.walls.push_back({std::size_t(k), Boundary::right_wall, {r, r + 2 * r * k}, {-normal, shear[k]}});
  }
  // Upward force on disk k from below = sum_{j >= k} (m g - 2 s_j).
  for (int k = n - 1; k >= 0; --k) {
    double up = 0;
    for (int j = k; j < n; ++j) up += m * g - 2 * shear[j];
    if (k == 0) {
      s.walls.push_back({0, Boundary::floor, {0.0, 0.0}, {0.0, up}});
    } else {
      // Pair (k-1, k) touching at y = 2 r k: force on i = k-1 is -up (pushed down).
      s.pairs.push_back({std::size_t(k - 1), std::size_t(k), {0.0, 2 * r * k}, {0.0, -up}});
    }
  }
  return s;
}

}  // namespace

TEST_CASE("measure: a stacked column in equilibrium balances weight, wall shear and floor load exactly", "[md]") {
  const int n = 40;
  const double r = 0.01, m = 0.01, g = 9.82;
  const PileSnapshot s = stacked_column(n, r, m, g);
  const Measurement meas = measure(s);
  // Sums of n terms of size m g: the residual is round-off, bound 4 n eps.
  CHECK(std::abs(meas.balance_relative) < 4 * n * std::numeric_limits<double>::epsilon());
  CHECK(meas.top_height == Approx(2 * r * n).epsilon(1e-15));
  CHECK(meas.gamma == Approx(n * m * g / (2 * r * 2 * r * n)).epsilon(1e-14));
  CHECK(meas.packing_fraction == Approx(M_PI / 4).epsilon(1e-14));
  CHECK(meas.coordination_number == Approx(2.0 * (n - 1) / n).epsilon(1e-15));
  CHECK(meas.wall_contacts.size() == std::size_t(2 * n));
  for (const auto& w : meas.wall_contacts) CHECK(w.normal > 0);
}

TEST_CASE("measure: the cut stress equals weight above minus wall shear above, divided by the width", "[md]") {
  const int n = 30;
  const double r = 0.01, m = 0.01, g = 9.82;
  const PileSnapshot s = stacked_column(n, r, m, g);
  MeasureOptions opt;
  opt.section_spacing = 0.3713;  // in R: cuts at irregular heights (none exactly at a centre or contact)
  const Measurement meas = measure(s, opt);
  REQUIRE(!meas.sections.empty());
  for (const auto& sec : meas.sections) {
    double above = 0;
    for (std::size_t k = 0; k < s.centre.size(); ++k)
      if (s.centre[k].y() > sec.height) above += m * g;
    for (const auto& w : s.walls)
      if (w.wall != Boundary::floor && w.point.y() > sec.height) above -= w.force_on_particle.y();
    // Tolerance: round-off of ~n terms of size m g, relative to the width-normalised stress.
    CHECK(sec.sigma_v * 2 * r == Approx(above).margin(8 * n * m * g * std::numeric_limits<double>::epsilon()));
    CHECK(sec.sigma_v == Approx(cut_vertical_stress(s, sec.height)).margin(1e-12));
    CHECK(sec.depth == Approx((meas.top_height - sec.height) / r).epsilon(1e-12));
  }
}

TEST_CASE("measure: Love-Weber slab averages agree with the slab mean of the cut stress", "[md]") {
  // Slabs of 4R = 2 diameters; the particle-centred Love-Weber sum differs from the exact integral
  // of the cut profile only by the branch segments crossing the two slab faces. With slab faces
  // at contact points (offset 0) both are exact; at generic offsets the difference is bounded by
  // the crossing-segment terms: |diff| <= 2 * max|F| * r / (2R h).
  const int n = 48;
  const double r = 0.01, m = 0.01, g = 9.82;
  const PileSnapshot s = stacked_column(n, r, m, g);
  MeasureOptions opt;
  opt.love_weber_slab = 4.0;
  const Measurement meas = measure(s, opt);
  REQUIRE(meas.slabs.size() + 1 >= std::size_t(n / 2));  // n/2 slabs, the last may fall to round-off
  double fmax = 0;
  for (const auto& p : s.pairs) fmax = std::max(fmax, std::abs(p.force_on_i.y()));
  for (const auto& w : s.walls) fmax = std::max(fmax, std::abs(w.force_on_particle.y()));
  for (const auto& slab : meas.slabs) {
    const double h = slab.y_hi - slab.y_lo;
    CHECK(std::abs(slab.sigma_love_weber - slab.sigma_cut_mean) <= 2 * fmax * r / (2 * r * h) + 1e-9);
    // Faces at contact heights (multiples of 2r): here the two agree to round-off.
    CHECK(slab.sigma_love_weber == Approx(slab.sigma_cut_mean).epsilon(1e-12));
  }
}

TEST_CASE("measure: the dimensionless export divides forces by R^2 gamma and stresses by R gamma", "[md]") {
  const double r = 0.01, m = 0.01, g = 9.82;
  const PileSnapshot s = stacked_column(20, r, m, g);
  const Measurement meas = measure(s);
  const DimensionlessProfiles d = dimensionless(meas);
  REQUIRE(d.wall.size() == meas.wall_contacts.size());
  REQUIRE(d.sections.size() == meas.sections.size());
  for (std::size_t k = 0; k < d.wall.size(); ++k) {
    CHECK(d.wall[k].normal == Approx(meas.wall_contacts[k].normal / (r * r * meas.gamma)).epsilon(1e-15));
    CHECK(d.wall[k].shear == Approx(meas.wall_contacts[k].shear / (r * r * meas.gamma)).epsilon(1e-15));
    CHECK(d.wall[k].x == meas.wall_contacts[k].depth);
    CHECK(d.wall[k].right == (meas.wall_contacts[k].wall == Boundary::right_wall));
  }
  for (std::size_t k = 0; k < d.sections.size(); ++k)
    CHECK(d.sections[k].S == Approx(meas.sections[k].sigma_v / (r * meas.gamma)).epsilon(1e-15));
}

TEST_CASE("measure: inconsistent snapshots and options are rejected naming the argument", "[md]") {
  PileSnapshot s = stacked_column(5, 0.01, 0.01, 9.82);
  SECTION("no particles") {
    PileSnapshot e = s;
    e.centre.clear();
    e.top.clear();
    CHECK_THROWS_WITH(measure(e), Catch::Contains("snapshot.centre.size()"));
  }
  SECTION("pair index out of range") {
    s.pairs[0].j = 99;
    CHECK_THROWS_WITH(measure(s), Catch::Contains("snapshot.pairs[0].j = 99"));
  }
  SECTION("walls in the wrong order") {
    std::swap(s.x_left, s.x_right);
    CHECK_THROWS_AS(measure(s), std::invalid_argument);
  }
  SECTION("non-finite force") {
    s.walls[0].force_on_particle.y() = std::nan("");
    CHECK_THROWS_WITH(measure(s), Catch::Contains("walls[0]"));
  }
  SECTION("bad section spacing") {
    MeasureOptions o;
    o.section_spacing = 0;
    CHECK_THROWS_WITH(measure(s, o), Catch::Contains("section_spacing = 0"));
  }
}
