// Step 1: moving averages over windows of length h.
#include <catch2/catch.hpp>

#include <cmath>
#include <stdexcept>

#include "janssen/estimation/moving_average.hpp"

using namespace janssen::estimation;

namespace {

// S(x) = x on sections every 0.25 up to x = 2 (piecewise-linear interpolation is then exact).
CrossSections linear_sections() {
  CrossSections s;
  for (int j = 0; j <= 8; ++j) s.add(0.25 * j, 0.25 * j);
  return s;
}

}  // namespace

TEST_CASE("moving averages: stresses average both walls over the window and K = normal / S", "[estimation]") {
  WallContacts w;
  w.add(0.1, Side::left, 0.2, 0.05);
  w.add(0.3, Side::right, 0.4, 0.10);
  w.add(0.6, Side::left, 1.0, 0.30);   // second window [0.5, 1.0)
  w.add(1.2, Side::right, 0.0, 0.0);   // third window [1.0, 1.5): no normal force
  const WindowSeries ws = moving_averages(w, linear_sections(), 0.5);
  REQUIRE(ws.size() == 4);  // [0, 0.5), [0.5, 1), [1, 1.5), [1.5, 2)
  // normal_h = (sum of both walls) / (2 h); S_h = mean of S = x over the window = a + h/2 (exact).
  CHECK(ws.normal[0] == Approx((0.2 + 0.4) / 1.0).epsilon(1e-15));
  CHECK(ws.shear[0] == Approx(0.15).epsilon(1e-15));
  CHECK(ws.S[0] == Approx(0.25).epsilon(1e-15));
  CHECK(ws.K[0] == Approx(0.6 / 0.25).epsilon(1e-15));
  CHECK(ws.G[0] == Approx(0.15 / 0.25).epsilon(1e-15));
  CHECK(ws.mu[0] == Approx(0.25).epsilon(1e-15));
  CHECK(ws.S[1] == Approx(0.75).epsilon(1e-15));
  CHECK(ws.K[1] == Approx(1.0 / 0.75).epsilon(1e-15));
  CHECK(ws.K[2] == 0.0);
  CHECK(ws.mu_defined[2] == 0);
  CHECK(ws.mu_defined[1] == 1);
  CHECK(ws.x_center(3) == Approx(1.75));
}

TEST_CASE("moving averages: the window average of S integrates the piecewise-linear interpolant exactly",
          "[estimation]") {
  CrossSections s;
  s.add(0.0, 0.0);
  s.add(1.0, 2.0);
  s.add(2.0, 2.0);
  WallContacts w;
  w.add(0.5, Side::left, 1.0, 0.0);
  w.add(1.5, Side::right, 1.0, 0.0);
  MovingAverageOptions o;
  o.x_begin = 0.5;
  o.x_end = 2.0;
  const WindowSeries ws = moving_averages(w, s, 1.0, o);
  REQUIRE(ws.size() == 1);
  // int_0.5^1.5 S = int_0.5^1 2x dx + 0.5 * 2 = 0.75 + 1.0.
  CHECK(ws.S[0] == Approx(1.75).epsilon(1e-15));
}

TEST_CASE("moving averages: overlapping windows advance by step_fraction * h", "[estimation]") {
  WallContacts w;
  w.add(0.1, Side::left, 1.0, 0.0);
  w.add(0.1, Side::right, 1.0, 0.0);
  MovingAverageOptions o;
  o.step_fraction = 0.25;
  const WindowSeries ws = moving_averages(w, linear_sections(), 1.0, o);
  CHECK(ws.size() == 5);  // starts 0, 0.25, ..., 1.0
  CHECK(ws.x_begin[4] == Approx(1.0));
}

TEST_CASE("moving averages: invalid data and options throw naming the culprit", "[estimation]") {
  WallContacts w;
  w.add(0.1, Side::left, 1.0, 0.0);
  w.add(0.2, Side::right, 1.0, 0.0);
  CHECK_THROWS_AS(moving_averages(w, linear_sections(), 0.0), std::invalid_argument);
  CHECK_THROWS_AS(moving_averages(w, linear_sections(), 3.0), std::invalid_argument);  // longer than the range
  MovingAverageOptions o;
  o.x_end = 5.0;
  CHECK_THROWS_WITH(moving_averages(w, linear_sections(), 0.5, o), Catch::Contains("outside the cross-sections"));
  o = {};
  o.step_fraction = 0;
  CHECK_THROWS_WITH(moving_averages(w, linear_sections(), 0.5, o), Catch::Contains("step_fraction"));
  WallContacts one_wall;
  one_wall.add(0.1, Side::left, 1.0, 0.0);
  CHECK_THROWS_WITH(moving_averages(one_wall, linear_sections(), 0.5), Catch::Contains("right wall has no contact"));
  WallContacts negative = w;
  negative.normal[1] = -1;
  CHECK_THROWS_WITH(moving_averages(negative, linear_sections(), 0.5), Catch::Contains("normal[1] = -1"));
  CrossSections zero;
  zero.add(0.0, 0.0);
  zero.add(1.0, 0.0);
  CHECK_THROWS_AS(moving_averages(w, zero, 0.5), std::domain_error);
  CrossSections unsorted;
  unsorted.add(1.0, 1.0);
  unsorted.add(0.5, 1.0);
  CHECK_THROWS_WITH(moving_averages(w, unsorted, 0.5), Catch::Contains("strictly increasing"));
}

TEST_CASE("moving averages: by default the windows start below the last section with S < 0", "[estimation]") {
  // A measured S can dip below 0 at the top surface; K = normal / S needs S > 0.
  CrossSections s = linear_sections();
  s.S[1] = -0.016;
  CHECK_NOTHROW(s.validate());
  CHECK(nonnegative_stress_depth(s) == 0.5);
  CHECK(nonnegative_stress_depth(linear_sections()) == 0.0);  // S(0) = 0 at the surface is kept
  WallContacts w;
  w.add(0.6, Side::left, 1.0, 0.3);
  w.add(1.2, Side::right, 0.5, 0.1);
  const WindowSeries ws = moving_averages(w, s, 0.5);
  REQUIRE(ws.size() == 3);  // [0.5, 1), [1, 1.5), [1.5, 2)
  CHECK(ws.x_begin[0] == 0.5);
  CHECK(ws.S[0] == Approx(0.75).epsilon(1e-15));
  CrossSections deep_negative = linear_sections();
  deep_negative.S.back() = -1e-3;
  CHECK_THROWS_AS(nonnegative_stress_depth(deep_negative), std::domain_error);
  deep_negative.S.back() = std::nan("");
  CHECK_THROWS_WITH(deep_negative.validate(), Catch::Contains("S[8]"));
}
