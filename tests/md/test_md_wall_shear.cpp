// Wall shear sign and magnitude: a particle squeezed between two vertical walls (no floor) is
// held up by wall friction at rest, and pulled down by it (at the Coulomb cap) while it slides up.
// Guards the sign and frame of the wall tangential spring for disks and ellipses.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "janssen/md/system.hpp"

using namespace janssen::md;

TEST_CASE("md walls: a squeezed particle sliding up feels -mu Fn from each wall and at rest is held up by m g / 2",
          "[md]") {
  // Walls x = -W (normal +x) and x = +W (normal -x), W = h - delta: normal force Fn = k delta on
  // each side, no normal motion (symmetric, axis-aligned: no torque). Kicked up at v0, the wall
  // damper (40 kg/s * v0 = 8 N) exceeds the cap mu Fn, so the particle slides with
  // vy(t) = v0 - (2 mu Fn / m + g) t and each wall force has vertical component -mu Fn (exact, reset
  // to the cap); then it sticks and the walls carry its weight, m g / 2 each (static balance to 1e-9
  // relative after the tangential oscillation has decayed under the wall damper).
  struct Case {
    ShapeKind shape;
    double a, b, angle, h;  // h: half-width of the particle along x
  };
  const auto [ea, eb] = semi_axes_for_aspect(2.25);
  const Case cases[] = {{ShapeKind::disk, 0.01, 0.01, 0.0, 0.01},
                        {ShapeKind::ellipse, ea, eb, 0.0, ea},
                        {ShapeKind::ellipse, ea, eb, 0.5 * M_PI, eb}};
  for (const Case& c : cases) {
    INFO("shape " << int(c.shape) << " a " << c.a << " b " << c.b << " angle " << c.angle);
    Material m;
    const double delta = 1e-6, W = c.h - delta, v0 = 0.2;
    System sys(c.shape, m, Options{}, {Wall{1.0, 0.0, -W}, Wall{-1.0, 0.0, -W}});
    sys.add_particle({0.0, 0.0, c.angle, 0.0, v0, 0.0, c.a, c.b});
    const double fn = m.normal_stiffness * delta, cap = m.friction * fn;
    REQUIRE(2 * cap > m.mass * m.gravity);   // can stick
    REQUIRE(m.wall_tangential_damping * v0 > cap);  // slides at once
    sys.step(200);  // 2 ms, t_stop = v0 / (2 cap / m + g) = 4.7 ms
    const std::vector<Contact> sliding = sys.contacts();
    REQUIRE(sliding.size() == 2);
    for (const Contact& k : sliding) {
      CHECK(k.normal_force == Approx(fn).epsilon(1e-6));
      CHECK(k.fy == Approx(-cap).epsilon(1e-6));  // pulls down while the particle moves up
    }
    // Velocity Verlet's first half-kick uses the force stored by add_particle (gravity only), so
    // friction starts half a step late: + (2 cap / m) dt / 2.
    const double decel = 2 * cap / m.mass + m.gravity, dt = sys.options().time_step;
    CHECK(sys.particles().vy[0] == Approx(v0 - decel * sys.time() + cap / m.mass * dt).epsilon(1e-9));
    sys.step(50000);  // 0.5 s: stuck, tangential spring oscillation damped by the wall damper
    const std::vector<Contact> rest = sys.contacts();
    REQUIRE(rest.size() == 2);
    double shear = 0;
    for (const Contact& k : rest) {
      CHECK(k.fy > 0);  // holds the particle up
      CHECK(std::fabs(k.tangential_force) < cap);
      shear += k.fy;
    }
    CHECK(shear == Approx(m.mass * m.gravity).epsilon(1e-9));
    CHECK(rest[0].fy == Approx(rest[1].fy).epsilon(1e-9));
    CHECK(std::fabs(sys.particles().vy[0]) < 1e-9);
  }
}
