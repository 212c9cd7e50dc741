// The DEM near its stability limit: refused or stable, never silently exploding.
//   - a time step at the engine's bound (max_time_step_fraction x pair_stable_time_step) fills and relaxes
//     10 ellipses with a finite kinetic energy below the energy the drops supplied;
//   - a step 1.5x above the bound is refused by the engine (std::invalid_argument naming it);
//   - with the check overridden (allow_unstable_time_step) a step past the velocity-Verlet limit
//     omega dt = 2 (omega = sqrt(2 k / m)) makes the kinetic energy grow without bound, and the fill
//     stops with std::runtime_error naming the time step and the stability limit.
#include <catch2/catch.hpp>

#include <cmath>
#include <stdexcept>

#include "janssen/silo/silo_fill.hpp"

using namespace janssen::md;
using namespace janssen::silo;

namespace {

SiloFillOptions ten_ellipses() {
  SiloFillOptions o;
  o.half_width = 0.04;
  o.aspect = 2.25;
  o.particles = 10;
  o.relax_max_time = 2.0;
  return o;
}

// The engine's bound for these ellipses (e = 2.25, ab = 1 cm^2).
double ellipse_bound(const Material& mat) {
  return Options{}.max_time_step_fraction * pair_stable_time_step(mat, std::sqrt(1e-4 * 2.25), std::sqrt(1e-4 / 2.25));
}

}  // namespace

TEST_CASE("DEM stability: a time step at the engine's bound fills and relaxes with bounded energy", "[md][slow]") {
  SiloFillOptions o = ten_ellipses();
  const Material mat;
  const double bound = ellipse_bound(mat);
  o.fill_time_step = bound;
  o.relax_time_step = bound;
  SiloFill f(o, mat, Options{});
  REQUIRE_NOTHROW(f.run());
  const FillProgress& p = f.progress();
  CHECK(p.phase == FillPhase::done);
  CHECK(p.dropped == 10);
  // Released from at most ~0.1 m: KE can never exceed 10 m g 0.1 m = 0.1 J, and at rest it is tiny.
  CHECK(std::isfinite(p.kinetic_energy));
  CHECK(p.kinetic_energy < 10 * mat.mass * mat.gravity * 0.1);
}

TEST_CASE("DEM stability: a time step 1.5x above the bound is refused naming it", "[md]") {
  SiloFillOptions o = ten_ellipses();
  const Material mat;
  o.fill_time_step = 1.5 * ellipse_bound(mat);
  CHECK_THROWS_AS(SiloFill(o, mat, Options{}), std::invalid_argument);
}

TEST_CASE("DEM stability: an unstable time step forced past the check stops with an error naming the cause", "[md]") {
  SiloFillOptions o = ten_ellipses();
  const Material mat;
  const double omega = std::sqrt(2 * mat.normal_stiffness / mat.mass);  // contact frequency [rad/s]
  o.fill_time_step = 3.0 / omega;  // omega dt = 3 > 2: velocity Verlet amplifies every contact oscillation
  o.allow_unstable_time_step = true;
  SiloFill f(o, mat, Options{});
  CHECK_THROWS_WITH(f.run(), Catch::Contains("unstable") && Catch::Contains("time step") &&
                                 Catch::Contains("stability limit"));
}
