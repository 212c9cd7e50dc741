// Contact laws as evaluators, alone; input validation of Material, Options, walls, particles.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "janssen/md/contact_laws.hpp"
#include "janssen/md/system.hpp"

using namespace janssen::md;

TEST_CASE("md laws: normal force is k eps + nu deps/dt, clamped at zero only when asked", "[md]") {
  const LinearNormalLaw law{1.8e5, 40.0, false};
  CHECK(law.force(1e-4, 0.0) == Approx(18.0).epsilon(1e-15));
  CHECK(law.force(1e-4, 0.1) == Approx(22.0).epsilon(1e-15));
  CHECK(law.force(1e-5, -0.1) == Approx(1.8 - 4.0).epsilon(1e-15));  // attractive while separating
  const LinearNormalLaw clamped{1.8e5, 40.0, true};
  CHECK(clamped.force(1e-5, -0.1) == 0.0);
}

TEST_CASE("md laws: the Cundall-Strack spring integrates v_t dt below the Coulomb cap", "[md]") {
  const TangentialLaw law{2.0 / 7.0 * 1.8e5, 0.0, 0.9, TangentialSlip::reset_to_cap};
  double xi = 0;
  double ft = law.force(xi, 0.01, 1e-5, 10.0);  // xi = 1e-7
  CHECK(xi == Approx(1e-7).epsilon(1e-15));
  CHECK(ft == Approx(-law.stiffness * 1e-7).epsilon(1e-15));
  ft = law.force(xi, -0.02, 1e-5, 10.0);  // xi = -1e-7
  CHECK(xi == Approx(-1e-7).epsilon(1e-14));
  CHECK(ft == Approx(law.stiffness * 1e-7).epsilon(1e-14));
}

TEST_CASE("md laws: on slip the spring is reset to the cap by default and keeps growing when literal", "[md]") {
  const double kt = 2.0 / 7.0 * 1.8e5, mu = 0.9, fn = 1.0;
  TangentialLaw reset{kt, 40.0, mu, TangentialSlip::reset_to_cap};
  TangentialLaw literal{kt, 40.0, mu, TangentialSlip::no_reset};
  double xr = 0, xl = 0;
  const double vt = 0.5, dt = 1e-5;
  for (int s = 0; s < 100; ++s) {
    const double fr = reset.force(xr, vt, dt, fn), fl = literal.force(xl, vt, dt, fn);
    CHECK(std::fabs(fr) <= mu * fn * (1 + 1e-15));
    CHECK(std::fabs(fl) <= mu * fn * (1 + 1e-15));
  }
  // reset: spring + damper equal the cap exactly; literal: spring = v_t * 100 dt
  CHECK(-kt * xr - 40.0 * vt == Approx(-mu * fn).epsilon(1e-12));
  CHECK(xl == Approx(vt * 100 * dt).epsilon(1e-12));
  // reversing: the reset spring releases at once, the literal one stays stuck at the cap
  const double fr = reset.force(xr, -0.01, dt, fn), fl = literal.force(xl, -0.01, dt, fn);
  CHECK(fr > -mu * fn);
  CHECK(fl == Approx(-mu * fn).epsilon(1e-15));
}

TEST_CASE("md laws: make_contact_laws puts the wall damper only on walls", "[md]") {
  Material m;
  const ContactLaws L = make_contact_laws(m, Options{});
  CHECK(L.pair_tangential.damping == 0.0);
  CHECK(L.wall_tangential.damping == m.wall_tangential_damping);
  CHECK(L.pair_tangential.stiffness == Approx(2.0 / 7.0 * 1.8e5).epsilon(1e-15));
}

TEST_CASE("md validation: bad Material, Options, walls and particles throw std::invalid_argument naming the field",
          "[md]") {
  Material m;
  m.friction = -1;
  CHECK_THROWS_WITH(m.validate(), Catch::Contains("friction") && Catch::Contains("-1"));
  Options o;
  o.threads = 0;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("threads"));
  o = Options{};
  o.time_step = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_AS(o.validate(), std::invalid_argument);
  CHECK_THROWS_WITH(silo_walls(-1.0), Catch::Contains("half_width"));
  CHECK_THROWS_WITH(semi_axes_for_aspect(0.5), Catch::Contains("aspect"));
  CHECK_THROWS_AS(System(ShapeKind::disk, Material{}, Options{}, {Wall{1.0, 1.0, 0.0}}), std::invalid_argument);
  System disks(ShapeKind::disk, Material{}, Options{});
  CHECK_THROWS_WITH(disks.add_particle({0, 0, 0, 0, 0, 0, 0.02, 0.01}), Catch::Contains("disk system"));
  CHECK_THROWS_WITH(disks.add_particle({std::nan(""), 0, 0, 0, 0, 0, 0.01, 0.01}), Catch::Contains("spec.x"));
  System ell(ShapeKind::ellipse, Material{}, Options{});
  CHECK_THROWS_WITH(ell.add_particle({0, 0, 0, 0, 0, 0, 0.01, 0.02}), Catch::Contains("a >= b"));
  CHECK_THROWS_AS(ell.set_velocity(3, 0, 0, 0), std::invalid_argument);
}

TEST_CASE("md validation: an unstable time step is refused unless overridden", "[md]") {
  Options o;
  o.time_step = 1e-4;
  CHECK_THROWS_WITH(System(ShapeKind::disk, Material{}, o), Catch::Contains("time_step") &&
                                                                 Catch::Contains("allow_unstable_time_step"));
  o.time_step = 7e-5;
  CHECK_NOTHROW(System(ShapeKind::disk, Material{}, o));
  o.time_step = 1e-4;
  o.allow_unstable_time_step = true;
  CHECK_NOTHROW(System(ShapeKind::disk, Material{}, o));
  System s(ShapeKind::disk, Material{}, Options{});
  CHECK(s.contact_time() == Approx(M_PI * std::sqrt(0.005 / 1.8e5)).epsilon(1e-15));
  Options bad;
  bad.time_step = 2e-4;
  CHECK_THROWS_AS(s.set_options(bad), std::invalid_argument);
  CHECK(s.options().time_step == 1e-5);  // unchanged after the refused update
}

TEST_CASE("md validation: the time-step limit accounts for the rotation of ellipses under the normal force",
          "[md]") {
  // Pair normal mode omega^2 = k (2/m + 2 (a - b)^2 / I), I = m (a^2 + b^2)/4; disks: 2k/m.
  const Material mat;
  const double disk = M_PI * std::sqrt(0.005 / 1.8e5);
  CHECK(pair_contact_time(mat, 0.01, 0.01) == Approx(disk).epsilon(1e-15));
  const double a = 0.015, b = 0.01 / 1.5;  // e = 2.25, ab = 1 cm^2
  const double I = 0.01 * (a * a + b * b) / 4;
  const double expected = M_PI / std::sqrt(1.8e5 * (2 / 0.01 + 2 * (a - b) * (a - b) / I));
  CHECK(pair_contact_time(mat, a, b) == Approx(expected).epsilon(1e-14));
  CHECK(pair_contact_time(mat, a, b) / disk == Approx(0.7017).epsilon(1e-4));
  // The undamped tangential mode (alpha k, lever a) binds for a stiff enough tangential spring.
  Material stiff_t = mat;
  stiff_t.tangential_ratio = 4.0;
  stiff_t.wall_tangential_damping = 0;
  CHECK(pair_stable_time_step(stiff_t, 0.01, 0.01) == Approx(2 / std::sqrt(4.0 * 1.8e5 * 6 / 0.01)).epsilon(1e-14));
  // Disks of the paper's material: the damped wall tangential mode binds (alpha k, 1/m_eff = 3/m).
  CHECK(pair_stable_time_step(mat, 0.01, 0.01) == Approx(1.5184e-4).epsilon(1e-4));
  // 7e-5 s is accepted for disks but not for e = 2.25 ellipses (limit 4.92e-5 s): refused on add.
  Options o;
  o.time_step = 7e-5;
  System ell(ShapeKind::ellipse, mat, o);
  CHECK_THROWS_WITH(ell.add_particle({0, 0, 0, 0, 0, 0, a, b}), Catch::Contains("spec.(a, b)") &&
                                                                    Catch::Contains("time_step"));
  CHECK(ell.size() == 0);
  o.time_step = 4e-5;
  System ok(ShapeKind::ellipse, mat, o);
  CHECK_NOTHROW(ok.add_particle({0, 0, 0, 0, 0, 0, a, b}));
  // Damped pair normal mode binds: 2/w (sqrt(1 + z^2) - z), w^2 = k / m_eff, z = nu / (2 m_eff w).
  const double inv = 2 / 0.01 + 2 * (a - b) * (a - b) / I, w = std::sqrt(1.8e5 * inv), z = 40 * inv / (2 * w);
  CHECK(pair_stable_time_step(mat, a, b) == Approx(2 / w * (std::sqrt(1 + z * z) - z)).epsilon(1e-14));
  CHECK(ok.max_stable_time_step() == Approx(0.49 * pair_stable_time_step(mat, a, b)).epsilon(1e-14));
  CHECK(ok.max_stable_time_step() == Approx(4.92e-5).epsilon(2e-3));
}
