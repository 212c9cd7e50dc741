// Dynamics: collisions against the linear spring-dashpot formulas, energy conservation to the
// integrator's order, Coulomb sliding, static force balance, determinism and exact restart.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "janssen/md/system.hpp"
#include "md_test_collide.hpp"
#include "md_test_piles.hpp"
#include "md_test_util.hpp"

using namespace janssen::md;
using md_test::Collision;
using md_test::collide;

namespace {

// Linear spring-dashpot: m_eff x'' + nu x' + k x = 0 -> t_c = pi / w, e = exp(-beta t_c),
// beta = nu / (2 m_eff), w = sqrt(k / m_eff - beta^2).
Collision spring_dashpot(double k, double nu, double meff) {
  const double beta = nu / (2 * meff), w = std::sqrt(k / meff - beta * beta);
  return {M_PI / w, std::exp(-beta * M_PI / w)};
}

}  // namespace

TEST_CASE("md dynamics: head-on collisions match the spring-dashpot contact time and restitution", "[md]") {
  // Tolerances at dt = 2e-7: contact time within 2 dt (contact detected at step resolution);
  // restitution within 0.5 %: the damping force jumps by nu v at the start and end of a contact,
  // which the integrator resolves to within a step, a relative error <= 2 nu dt / m_eff = 0.32 %.
  Options o;
  o.time_step = 2e-7;
  const auto [a, b] = semi_axes_for_aspect(2.25);
  for (double nu : {40.0, 4.0}) {
    Material m;
    m.normal_damping = nu;
    m.wall_tangential_damping = 0;
    struct Case {
      const char* name;
      ShapeKind shape;
      double a, b, angle, reach;
      bool wall;
    } cases[] = {
        {"disk-disk", ShapeKind::disk, 0.01, 0.01, 0.0, 0.01, false},
        {"ellipse-ellipse tip to tip", ShapeKind::ellipse, a, b, 0.0, a, false},
        {"ellipse-ellipse side to side", ShapeKind::ellipse, a, b, M_PI / 2, b, false},
        {"disk-wall", ShapeKind::disk, 0.01, 0.01, 0.0, 0.01, true},
        {"ellipse-wall", ShapeKind::ellipse, a, b, 0.0, a, true},
    };
    for (const Case& c : cases) {
      const Collision got = collide(c.shape, c.a, c.b, c.angle, c.reach, 0.1, m, o, c.wall);
      const Collision want = spring_dashpot(m.normal_stiffness, nu, c.wall ? m.mass : m.mass / 2);
      INFO(c.name << " nu = " << nu << ": t_c " << got.contact_time << " vs " << want.contact_time << ", e "
                  << got.restitution << " vs " << want.restitution);
      CHECK(std::fabs(got.contact_time - want.contact_time) <= 2 * o.time_step);
      CHECK(got.restitution == Approx(want.restitution).epsilon(0.005));
    }
  }
}

namespace {

// Undamped, frictionless stack of three disks bouncing on the floor for 0.3 s:
// max |E(t) - E(0)| / E(0) with E = kinetic + m g y + sum k eps^2 / 2.
double energy_error(Integrator integ, double dt) {
  Material m;
  m.normal_damping = 0;
  m.tangential_ratio = 0;
  m.wall_tangential_damping = 0;
  Options o;
  o.time_step = dt;
  o.integrator = integ;
  System sys(ShapeKind::disk, m, o, silo_walls(0.1));
  for (int k = 0; k < 3; ++k) sys.add_particle({0.0, 0.03 + 0.025 * k, 0, 0, 0.3 * k, 0, 0.01, 0.01});
  auto energy = [&] {
    const Particles& p = sys.particles();
    double e = sys.kinetic_energy();
    for (std::size_t i = 0; i < p.size(); ++i) e += p.mass[i] * m.gravity * p.y[i];
    for (const Contact& c : sys.contacts()) e += 0.5 * m.normal_stiffness * c.overlap * c.overlap;
    return e;
  };
  const double e0 = energy();
  double worst = 0;
  const int every = static_cast<int>(std::lround(1e-5 / dt));
  const int n = static_cast<int>(std::lround(0.3 / dt)) / every;
  for (int s = 0; s < n; ++s) {
    sys.step(every);
    worst = std::max(worst, std::fabs(energy() - e0));
  }
  return worst / e0;
}

}  // namespace

TEST_CASE("md dynamics: without damping energy is conserved to the integrator's order", "[md]") {
  // Observed order p = log2(err(8e-6) / err(1e-6)) / 3 within 0.3 of the expected order (a slope
  // over a factor 8: single pairs of step sizes scatter, as contacts start at random phases).
  struct Case {
    Integrator integ;
    double order;
    double bound;  // relative error allowed at dt = 1e-6
  } cases[] = {{Integrator::velocity_verlet, 2.0, 1e-5},
               {Integrator::symplectic_euler, 1.0, 5e-3},
               {Integrator::explicit_euler, 1.0, 5e-2}};
  for (const Case& c : cases) {
    const double e1 = energy_error(c.integ, 8e-6), e2 = energy_error(c.integ, 1e-6);
    const double p = std::log2(e1 / e2) / 3.0;
    INFO("integrator " << static_cast<int>(c.integ) << ": errors " << e1 << ", " << e2 << ", order " << p);
    CHECK(std::fabs(p - c.order) < 0.3);
    CHECK(e2 < c.bound);
  }
}

TEST_CASE("md dynamics: a particle sliding on a wall decelerates at mu g and ends rolling", "[md]") {
  // Sliding: v(t) = v0 - mu g t until v = v0 m r^2 / (m r^2 + I) = 2 v0 / 3 (angular momentum
  // about the contact point), then rolling, v = -omega r. Tolerance 0.5 %. (A flat ellipse rocks
  // under the friction torque, so its contact point moves: no closed form, not tested here.)
  struct Case {
    ShapeKind shape;
    double a, b;
  } cases[] = {{ShapeKind::disk, 0.01, 0.01}};
  for (const Case& c : cases) {
    Material m;
    System sys(c.shape, m, Options{}, {Wall{0.0, 1.0, 0.0}});
    const double v0 = 0.5;
    sys.add_particle({0.0, c.b - m.mass * m.gravity / m.normal_stiffness, 0.0, v0, 0.0, 0.0, c.a, c.b});
    const double I = m.mass * (c.a * c.a + c.b * c.b) / 4, r = c.b;
    const double v_roll = v0 * m.mass * r * r / (m.mass * r * r + I);
    const double t_slide = (v0 - v_roll) / (m.friction * m.gravity);
    const std::uint64_t half = static_cast<std::uint64_t>(0.5 * t_slide / 1e-5);
    sys.step(half);
    INFO("shape " << static_cast<int>(c.shape) << " t_slide " << t_slide);
    CHECK(sys.particles().vx[0] == Approx(v0 - m.friction * m.gravity * sys.time()).epsilon(5e-3));
    CHECK(sys.contacts().size() == 1);
    CHECK(std::fabs(sys.contacts()[0].tangential_force) ==
          Approx(m.friction * sys.contacts()[0].normal_force).epsilon(1e-12));
    sys.step(2 * half + 2000);
    CHECK(sys.particles().vx[0] == Approx(v_roll).epsilon(5e-3));
    CHECK(sys.particles().omega[0] * r == Approx(-sys.particles().vx[0]).epsilon(5e-3));
  }
}

TEST_CASE("md dynamics: a settled pile is in static force balance and the walls carry its weight", "[md]") {
  const auto [a, b] = semi_axes_for_aspect(2.25);
  struct Case {
    ShapeKind shape;
    double a, b;
    std::uint32_t seed;
  } cases[] = {{ShapeKind::disk, 0.01, 0.01, 7u}, {ShapeKind::ellipse, a, b, 12u}};
  // The settled bed still rings at the contact frequency, so forces are averaged over T = 0.02 s
  // (2000 steps, ~20 periods): the mean net force on a particle is Delta(m v) / T, below 1e-3 m g
  // when |v| < 1e-4 m/s; summed, floor + wall friction = weight within 1e-3 W.
  for (const Case& c : cases) {
    const std::size_t n = 40;
    System sys = md_test::settled_pile(c.shape, c.a, c.b, n, 0.05, c.seed);
    const Material& m = sys.material();
    const double W = static_cast<double>(n) * m.mass * m.gravity;
    const Particles& p = sys.particles();
    std::vector<double> mean_fx(n, 0.0), mean_fy(n, 0.0);
    double wall_x = 0, wall_y = 0, worst_consistency = 0;
    const int samples = 2000;
    for (int s = 0; s < samples; ++s) {
      sys.step(1);
      // Per-particle sum of the reported contact forces plus gravity equals the stored total force.
      std::vector<double> fx(n, 0.0), fy(n, -m.mass * m.gravity);
      for (const Contact& ct : sys.contacts()) {
        fx[ct.i] += ct.fx;
        fy[ct.i] += ct.fy;
        if (ct.kind == ContactKind::particle_particle) {
          fx[ct.j] -= ct.fx;
          fy[ct.j] -= ct.fy;
        } else {
          wall_x += ct.fx / samples;
          wall_y += ct.fy / samples;
        }
      }
      for (std::size_t i = 0; i < n; ++i) {
        worst_consistency = std::max(worst_consistency, std::hypot(fx[i] - p.fx[i], fy[i] - p.fy[i]));
        mean_fx[i] += p.fx[i] / samples;
        mean_fy[i] += p.fy[i] / samples;
      }
    }
    double worst = 0, vmax = 0;
    for (std::size_t i = 0; i < n; ++i) {
      worst = std::max(worst, std::hypot(mean_fx[i], mean_fy[i]));
      vmax = std::max(vmax, std::hypot(p.vx[i], p.vy[i]));
    }
    INFO("shape " << static_cast<int>(c.shape) << " KE " << sys.kinetic_energy() << " t " << sys.time()
                  << " vmax " << vmax);
    CHECK(vmax < 1e-4);
    CHECK(worst_consistency < 1e-12 * W);
    CHECK(worst < 1e-3 * m.mass * m.gravity);
    CHECK(wall_y == Approx(W).epsilon(1e-3));  // floor + wall friction = weight
    CHECK(std::fabs(wall_x) < 1e-3 * W);       // side walls push equally
  }
}

namespace {

Particles run_box(int threads, double skin, std::uint64_t steps_a, std::uint64_t steps_b, bool restart) {
  Options o;
  o.threads = threads;
  o.min_awake_per_thread = 0;  // a real team of `threads` for these 60 particles
  o.neighbour_skin = skin;
  System sys = md_test::shaken_box(o);
  sys.step(steps_a);
  if (restart) {
    const State st = sys.state();
    System again(st, Material{}, o, silo_walls(md_test::shaken_box_half_width));
    again.step(steps_b);
    return again.particles();
  }
  sys.step(steps_b);
  return sys.particles();
}

bool identical(const Particles& p, const Particles& q) {
  return p.x == q.x && p.y == q.y && p.angle == q.angle && p.vx == q.vx && p.vy == q.vy && p.omega == q.omega &&
         p.fx == q.fx && p.fy == q.fy && p.torque == q.torque;
}

}  // namespace

TEST_CASE("md determinism: runs are bitwise reproducible across repeats, thread counts, skins and restarts",
          "[md]") {
  const Particles ref = run_box(1, 0.002, 3000, 3000, false);
  CHECK(identical(ref, run_box(1, 0.002, 3000, 3000, false)));
  CHECK(identical(ref, run_box(2, 0.002, 3000, 3000, false)));   // thread count
  CHECK(identical(ref, run_box(1, 0.0003, 3000, 3000, false)));  // records survive frequent rebuilds
  CHECK(identical(ref, run_box(2, 0.002, 3000, 3000, true)));    // exact restart from State
  // and the run did something: particles moved and touched
  CHECK(ref.y[0] != run_box(1, 0.002, 0, 0, false).y[0]);
}

TEST_CASE("md dynamics: the literal line-of-centres ellipse force exerts no normal torque", "[md]") {
  Material m;
  m.gravity = 0;
  m.tangential_ratio = 0;
  Options o;
  o.ellipse_force = EllipseForce::line_of_centres;
  const auto [a, b] = semi_axes_for_aspect(3.0);
  System sys(ShapeKind::ellipse, m, o);
  sys.add_particle({0, 0, 0.4, 0.05, 0, 0, a, b});
  sys.add_particle({0.02, 0.003, 1.1, -0.05, 0, 0, a, b});
  bool touched = false;
  for (int s = 0; s < 3000; ++s) {
    sys.step(1);
    for (const Contact& c : sys.contacts()) {
      touched = true;
      const Particles& p = sys.particles();
      const double d = std::hypot(p.x[1] - p.x[0], p.y[1] - p.y[0]);
      CHECK(c.nx == Approx((p.x[1] - p.x[0]) / d).epsilon(1e-12));
      CHECK(std::fabs(p.torque[0]) < 1e-15);
    }
  }
  CHECK(touched);
  // default contact-normal variant: the same encounter spins the particles
  Options od;
  System sys2(ShapeKind::ellipse, m, od);
  sys2.add_particle({0, 0, 0.4, 0.05, 0, 0, a, b});
  sys2.add_particle({0.02, 0.003, 1.1, -0.05, 0, 0, a, b});
  sys2.step(3000);
  CHECK(std::fabs(sys2.particles().omega[0]) > 1e-3);
}
