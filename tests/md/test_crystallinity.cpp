// psi6 and the 6-coordinated share on lattices whose values are known exactly.
#include <catch2/catch.hpp>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "janssen/md/crystallinity.hpp"

using namespace janssen::md;

namespace {

// An L x L patch of touching disks of radius r: triangular (rows shifted by r, pitch sqrt(3) r) or square.
void lattice(int L, double r, bool triangular, std::vector<Eigen::Vector2d>& c, std::vector<double>& rad) {
  for (int row = 0; row < L; ++row)
    for (int col = 0; col < L; ++col) {
      const double x = 2 * r * col + (triangular && row % 2 ? r : 0.0) + 0.3;
      const double y = (triangular ? std::sqrt(3.0) * r : 2 * r) * row - 0.7;
      c.push_back({x, y});
      rad.push_back(r);
    }
}

}  // namespace

TEST_CASE("crystallinity: a perfect triangular lattice has psi6 = 1 and its interior disks are 6-coordinated", "[md]") {
  const int L = 20;
  std::vector<Eigen::Vector2d> c;
  std::vector<double> r;
  lattice(L, 0.01, true, c, r);
  const Crystallinity k = crystallinity(c, r);
  // Every bond angle is a multiple of 60 degrees: each |psi6_j| = 1 up to round-off of atan2/polar.
  CHECK(k.psi6_local == Approx(1.0).margin(1e-12));
  CHECK(k.psi6_global == Approx(1.0).margin(1e-12));
  // Interior (L-2)^2 disks have 6 neighbours; the edges have 2 to 4.
  CHECK(k.six_coordinated == Approx(double((L - 2) * (L - 2)) / (L * L)).margin(1e-15));
  CHECK(k.particles == std::size_t(L * L));
}

TEST_CASE("crystallinity: a square lattice has psi6 = 0 inside, exactly 1/3 at its edges and no 6-coordinated disk", "[md]") {
  const int L = 30;
  std::vector<Eigen::Vector2d> c;
  std::vector<double> r;
  lattice(L, 0.01, false, c, r);
  const Crystallinity k = crystallinity(c, r);
  // Interior: bonds at 0, 90, 180, 270 degrees, sum of exp(6i theta) = 1 - 1 + 1 - 1 = 0. Edge disks
  // (3 bonds) have |psi6| = 1/3, corners (2 bonds at 90 degrees) 0: mean = 4 (L-2) / (3 L^2).
  CHECK(k.psi6_local == Approx(4.0 * (L - 2) / (3.0 * L * L)).margin(1e-12));
  CHECK(k.psi6_local < 0.05);
  // Edge contributions +1/3 (top, bottom) and -1/3 (left, right) cancel.
  CHECK(k.psi6_global == Approx(0.0).margin(1e-12));
  CHECK(k.six_coordinated == 0.0);
  CHECK(k.mean_neighbours == Approx((4.0 * L * L - 4.0 * L) / (L * L)).margin(1e-12));
}

TEST_CASE("crystallinity: a disk far from all others has no neighbours and psi6 = 0", "[md]") {
  std::vector<Eigen::Vector2d> c{{0, 0}, {0.02, 0}, {1.0, 1.0}};
  std::vector<double> r{0.01, 0.01, 0.01};
  const Crystallinity k = crystallinity(c, r);
  CHECK(k.psi6_local == Approx(2.0 / 3.0).margin(1e-14));  // the touching pair: one bond each, |psi6| = 1
  CHECK(k.mean_neighbours == Approx(2.0 / 3.0).margin(1e-15));
}

TEST_CASE("crystallinity: bad input names the argument and its value", "[md]") {
  std::vector<Eigen::Vector2d> c{{0, 0}};
  CHECK_THROWS_WITH(crystallinity(c, {0.0}), Catch::Contains("radius[0] = 0"));
  CHECK_THROWS_WITH(crystallinity({}, {}), Catch::Contains("centre.size()"));
  CHECK_THROWS_WITH(crystallinity(c, {0.01}, CrystallinityOptions{1.5}), Catch::Contains("cutoff_factor = 1.5"));
  CHECK_THROWS_WITH(crystallinity({{NAN, 0}}, {0.01}), Catch::Contains("centre[0]"));
}
