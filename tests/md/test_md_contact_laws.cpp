// The selectable normal laws (linear, hertz, walton_braun), the separate wall friction and the
// per-law time-step bound: restitution against impact speed, energy lost in a loading cycle,
// Coulomb sliding at the cap, the stability bound, and the Walton-Braun history across restarts.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "janssen/md/contact_laws.hpp"
#include "janssen/md/system.hpp"
#include "md_test_collide.hpp"
#include "md_test_piles.hpp"

using namespace janssen::md;

namespace {

Options with_law(NormalLaw law, double dt) {
  Options o;
  o.normal_law = law;
  o.time_step = dt;
  return o;
}

// Restitution of a disk-disk (m_eff = m/2) and a disk-wall (m_eff = m) head-on impact at each speed.
struct Impacts {
  std::vector<double> pair, wall;
};
const double speeds[] = {0.02, 0.05, 0.1, 0.2, 0.5, 1.0};  // m/s: a factor 50

Impacts impacts(const Material& m, const Options& o) {
  Impacts r;
  for (double v : speeds) {
    r.pair.push_back(md_test::collide(ShapeKind::disk, 0.01, 0.01, 0.0, 0.01, v / 2, m, o, false).restitution);
    r.wall.push_back(md_test::collide(ShapeKind::disk, 0.01, 0.01, 0.0, 0.01, v, m, o, true).restitution);
  }
  return r;
}

// Work done on the contact along a prescribed overlap path eps_0 .. eps_n (trapezoid rule, the rate
// of each segment): positive = energy taken out of the bodies.
template <class Law>
double cycle_work(const Law& law, const std::vector<double>& eps, double dt) {
  double w = 0, hist = 0;
  for (std::size_t k = 1; k < eps.size(); ++k) {
    const double rate = (eps[k] - eps[k - 1]) / dt;
    double h0 = hist;  // the start point at this segment's rate, without advancing the history
    const double f0 = law.evaluate(eps[k - 1], rate, h0).fn;
    const double f1 = law.evaluate(eps[k], rate, hist).fn;
    w += 0.5 * (f0 + f1) * (eps[k] - eps[k - 1]);
  }
  return w;
}

std::vector<double> ramp(double from, double to, int n) {
  std::vector<double> v;
  for (int k = 0; k <= n; ++k) v.push_back(from + (to - from) * k / n);
  return v;
}
std::vector<double> concat(std::vector<double> a, const std::vector<double>& b) {
  a.insert(a.end(), b.begin() + 1, b.end());
  return a;
}

}  // namespace

TEST_CASE("contact laws: the linear law's restitution is the spring-dashpot value at every impact speed",
          "[md]") {
  // e = exp(-pi zeta / sqrt(1 - zeta^2)), zeta = nu / (2 sqrt(m_eff k)). At dt = 2e-7 the damping
  // jump at contact start and end is resolved to 2 nu dt / m_eff = 0.32 % of v (pairs): tolerance
  // 0.005 absolute on e ~ 0.06 and 0.19.
  const Material m;
  const Impacts got = impacts(m, with_law(NormalLaw::linear, 2e-7));
  auto analytic = [&](double meff) {
    const double z = m.normal_damping / (2 * std::sqrt(meff * m.normal_stiffness));
    return std::exp(-M_PI * z / std::sqrt(1 - z * z));
  };
  for (std::size_t k = 0; k < got.pair.size(); ++k) {
    INFO("v = " << speeds[k] << " m/s: pair e " << got.pair[k] << ", wall e " << got.wall[k]);
    CHECK(std::fabs(got.pair[k] - analytic(m.mass / 2)) < 0.005);
    CHECK(std::fabs(got.wall[k] - analytic(m.mass)) < 0.005);
  }
}

TEST_CASE("contact laws: the Walton-Braun restitution is sqrt(k1/k2) at every impact speed", "[md]") {
  // No rate dependence: the only error is the step at which the force reaches zero on unloading,
  // O(dt / t_c) with t_c ~ 3e-4 s at dt = 2e-7: tolerance 0.5 % relative.
  for (double e : {0.5, 0.8}) {
    Material m;
    m.restitution = e;
    m.wall_tangential_damping = 0;
    const Impacts got = impacts(m, with_law(NormalLaw::walton_braun, 2e-7));
    for (std::size_t k = 0; k < got.pair.size(); ++k) {
      INFO("e = " << e << ", v = " << speeds[k] << " m/s: pair e " << got.pair[k] << ", wall e " << got.wall[k]);
      CHECK(got.pair[k] == Approx(e).epsilon(0.005));
      CHECK(got.wall[k] == Approx(e).epsilon(0.005));
    }
  }
}

TEST_CASE("contact laws: the Tsuji-damped Hertz law rebounds with the chosen restitution at every impact speed",
          "[md]") {
  // eta = a(e) sqrt(m_eff k_h) with m_eff = m/2 between particles and m at walls; the scaled impact
  // makes e independent of the speed. dt = 2e-7 against contact times 1.4e-4 .. 3.3e-4 s over the
  // speeds: tolerance 1 % relative.
  for (double e : {0.3, 0.5, 0.9}) {
    Material m;
    m.restitution = e;
    m.wall_tangential_damping = 0;
    const Impacts got = impacts(m, with_law(NormalLaw::hertz, 2e-7));
    for (std::size_t k = 0; k < got.pair.size(); ++k) {
      INFO("e = " << e << ", v = " << speeds[k] << " m/s: pair e " << got.pair[k] << ", wall e " << got.wall[k]);
      CHECK(got.pair[k] == Approx(e).epsilon(0.01));
      CHECK(got.wall[k] == Approx(e).epsilon(0.01));
    }
  }
}

TEST_CASE("contact laws: the Tsuji damping ratio inverts the scaled impact's restitution", "[md]") {
  // Round trip to the root finder's tolerance; e = 1 needs no damping; a decreases with e.
  double previous = 0;
  for (double e : {0.95, 0.8, 0.5, 0.3, 0.1}) {
    const double a = tsuji_damping_ratio(e);
    INFO("e = " << e << ": a = " << a);
    CHECK(tsuji_restitution(a) == Approx(e).epsilon(1e-6));
    CHECK(a > previous);
    previous = a;
  }
  CHECK(tsuji_damping_ratio(1.0) == 0.0);
  CHECK(tsuji_restitution(0.0) == Approx(1.0).epsilon(1e-6));  // undamped Hertz: elastic
  CHECK_THROWS_WITH(tsuji_damping_ratio(0.0), Catch::Contains("restitution") && Catch::Contains("(0, 1]"));
}

TEST_CASE("contact laws: a Walton-Braun loading cycle loses the area between the branches, an inner cycle none",
          "[md]") {
  // Load to eps_m along k1, unload along k2: lost W = k1 eps_m^2 / 2 (1 - k1/k2) = (1 - e^2) x the
  // loading work. An unload-reload cycle below eps_m runs along k2 both ways: no loss. The segments
  // are linear, so the trapezoid rule is exact but for the kink at eps0: tolerance 1e-6 relative.
  const WaltonBraunNormalLaw law{1.8e5, 7.2e5, 0.0};
  const double em = 1e-4, dt = 1e-6;
  const double loading = 0.5 * law.loading * em * em;
  const double lost = cycle_work(law, concat(ramp(0, em, 4000), ramp(em, 0, 4000)), dt);
  CHECK(lost == Approx(loading * (1 - law.loading / law.unloading)).epsilon(1e-6));
  const double inner =
      cycle_work(law, concat(concat(ramp(0, em, 4000), ramp(em, 0.9 * em, 400)), ramp(0.9 * em, em, 400)), dt) -
      cycle_work(law, ramp(0, em, 4000), dt);
  CHECK(std::fabs(inner) < 1e-9 * loading);
  double h = 0;
  CHECK(law.evaluate(em, 0.0, h).fn == Approx(law.loading * em).epsilon(1e-15));
  CHECK(h == em);
  CHECK(law.evaluate(0.5 * em, 0.0, h).fn == 0.0);  // below eps0 = (1 - k1/k2) eps_m = 0.75 eps_m
  CHECK(law.evaluate(0.875 * em, 0.0, h).fn == Approx(law.unloading * 0.125 * em).epsilon(1e-12));
}

TEST_CASE("contact laws: the viscous loss of a loading cycle at constant rate v is 2 nu v eps_m (linear) and "
          "(8/5) eta v eps_m^(5/4) (hertz)",
          "[md]") {
  // Loading and unloading at |deps/dt| = v: the elastic parts cancel, the damper takes its integral
  // twice. Trapezoid rule over 4000 steps per branch: tolerance 1e-5 relative (linear), 1e-4 for
  // hertz (eps^(1/4) is not smooth at 0: the rule converges as h^(5/4)).
  const double em = 1e-4, v = 0.1, dt = em / v / 4000;
  const std::vector<double> path = concat(ramp(0, em, 4000), ramp(em, 0, 4000));
  const LinearNormalLaw lin{1.8e5, 40.0, false, 0.0};
  CHECK(cycle_work(lin, path, dt) == Approx(2 * lin.damping * v * em).epsilon(1e-5));
  const HertzNormalLaw hz{7.7e7, 3.0, false, 2.0 / 7.0};
  CHECK(cycle_work(hz, path, dt) == Approx(1.6 * hz.damping * v * std::pow(em, 1.25)).epsilon(1e-4));
  // Mindlin-style tangential stiffness: alpha (3/2) k_h eps^(1/2).
  double h = 0;
  CHECK(hz.evaluate(em, 0.0, h).kt == Approx(2.0 / 7.0 * 1.5 * 7.7e7 * 1e-2).epsilon(1e-14));
}

TEST_CASE("contact laws: with wall_friction 0.3 and friction 0.9 a disk slides at the wall cap 0.3 Fn and a pair "
          "at 0.9 Fn",
          "[md]") {
  // A disk sliding on the floor: |Ft| = mu_w Fn exactly (the cap) and v(t) = v0 - mu_w g t
  // (tolerance 0.5 %); a disk on top of another one pushed sideways: |Ft| = mu Fn at the pair.
  for (NormalLaw law : {NormalLaw::linear, NormalLaw::hertz, NormalLaw::walton_braun}) {
    INFO("law " << normal_law_name(law));
    Material m;
    m.wall_friction = 0.3;
    CHECK(m.wall_friction_coefficient() == 0.3);
    const double r = 0.01, v0 = 0.5;
    {
      System sys(ShapeKind::disk, m, with_law(law, 1e-5), {Wall{0.0, 1.0, 0.0}});
      sys.add_particle({0.0, r, 0.0, 0.0, 0.0, 0.0, r, r});
      sys.step(20000);  // settle onto the floor
      sys.set_velocity(0, v0, 0.0, 0.0);
      const double t0 = sys.time();
      sys.step(500);
      REQUIRE(sys.contacts().size() == 1);
      const Contact c = sys.contacts()[0];
      CHECK(std::fabs(c.tangential_force) == Approx(0.3 * c.normal_force).epsilon(1e-12));
      CHECK(sys.particles().vx[0] == Approx(v0 - 0.3 * m.gravity * (sys.time() - t0)).epsilon(5e-3));
    }
    {
      System sys(ShapeKind::disk, m, with_law(law, 1e-5), {Wall{0.0, 1.0, 0.0}});
      sys.add_particle({0.0, r, 0.0, 0.0, 0.0, 0.0, r, r});
      sys.add_particle({0.0, 3 * r, 0.0, 0.0, 0.0, 0.0, r, r});
      sys.step(20000);  // a settled stack of two
      sys.set_velocity(1, 0.2, 0.0, 0.0);
      sys.step(5);
      bool pair_seen = false;
      for (const Contact& c : sys.contacts())
        if (c.kind == ContactKind::particle_particle) {
          pair_seen = true;
          CHECK(c.normal_force > 0);
          CHECK(std::fabs(c.tangential_force) == Approx(0.9 * c.normal_force).epsilon(1e-12));
        }
      CHECK(pair_seen);
    }
  }
}

TEST_CASE("contact laws: a time step at each law's bound relaxes a small pile, one above it is refused naming the "
          "law and the bound",
          "[md]") {
  const auto [a, b] = semi_axes_for_aspect(2.25);
  for (NormalLaw law : {NormalLaw::linear, NormalLaw::hertz, NormalLaw::walton_braun}) {
    const std::string name = normal_law_name(law);
    INFO("law " << name);
    Options o = with_law(law, 1e-5);
    const double limit = o.max_time_step_fraction * pair_stable_time_step(Material{}, a, b, o);
    o.time_step = limit;
    // 30 ellipses dropped from a lattice onto the floor of a 12 cm silo, 3 s: the largest kinetic
    // energy of the last 0.05 s falls below 1 % of the peak of the drop (at the bound the linear
    // pile still rings slowly, docs/md.md "Known behaviour"; the others settle further) and every
    // particle stays in the silo.
    System pile(ShapeKind::ellipse, Material{}, o, silo_walls(0.06));
    md_test::add_lattice(pile, 30, 0.06, a, b, 7u);
    CHECK(pile.max_stable_time_step() == Approx(limit).epsilon(1e-15));
    double peak = 0, last = 0;
    const auto per_window = static_cast<std::uint64_t>(0.05 / limit / 50);
    for (int window = 0; window < 60; ++window) {
      last = 0;
      for (int k = 0; k < 50; ++k) {
        pile.step(per_window);
        last = std::max(last, pile.kinetic_energy());
      }
      peak = std::max(peak, last);
    }
    INFO("dt " << limit << " s: peak KE " << peak << " J, last " << last << " J");
    CHECK(last < 0.01 * peak);
    for (std::size_t i = 0; i < pile.size(); ++i) {
      CHECK(std::fabs(pile.particles().x[i]) < 0.06);
      CHECK(pile.particles().y[i] > 0.0);
      CHECK(pile.particles().y[i] < 0.2);
    }
    o.time_step = 1.02 * limit;
    System empty(ShapeKind::ellipse, Material{}, o, silo_walls(0.06));
    CHECK_THROWS_WITH(empty.add_particle({0, 0.05, 0, 0, 0, 0, a, b}),
                      Catch::Contains("normal law " + name) && Catch::Contains("time_step"));
  }
  // The bounds' stiffnesses: walton_braun k2 = k1 / e^2 (4 k1 at e = 0.5) binds below the linear
  // law's; hertz at eps_max: (3/2) k_h eps_max^(1/2).
  const Material m;
  const double lin = pair_stable_time_step(m, 0.01, 0.01, with_law(NormalLaw::linear, 1e-5));
  const double wb = pair_stable_time_step(m, 0.01, 0.01, with_law(NormalLaw::walton_braun, 1e-5));
  // WB undamped pair normal mode 2 / sqrt(k2 2/m) for disks.
  CHECK(wb == Approx(std::min(2 / std::sqrt(4 * m.normal_stiffness * 2 / m.mass), lin)).epsilon(1e-12));
}

TEST_CASE("contact laws: the Walton-Braun history survives neighbour rebuilds and restarts bit for bit", "[md]") {
  Options o = with_law(NormalLaw::walton_braun, 1e-5);
  o.min_awake_per_thread = 0;
  auto run = [&](double skin, int threads, bool restart) {
    Options q = o;
    q.neighbour_skin = skin;
    q.threads = threads;
    System sys = md_test::shaken_box(q);
    sys.step(3000);
    if (restart) {
      const State st = sys.state();
      bool any_history = false;
      for (const ContactHistory& c : st.contacts) any_history = any_history || c.overlap_history > 0;
      CHECK(any_history);
      System again(st, Material{}, q, silo_walls(md_test::shaken_box_half_width));
      again.step(3000);
      return again.particles();
    }
    sys.step(3000);
    return sys.particles();
  };
  const Particles ref = run(0.002, 1, false);
  const Particles restarted = run(0.002, 1, true), rebuilt = run(0.0003, 1, false), two = run(0.002, 2, false);
  for (const Particles* p : {&restarted, &rebuilt, &two}) {
    CHECK(p->x == ref.x);
    CHECK(p->vy == ref.vy);
    CHECK(p->omega == ref.omega);
  }
  // ... and the law is not the linear one: the same box under it ends elsewhere.
  Options lin = o;
  lin.normal_law = NormalLaw::linear;
  System other = md_test::shaken_box(lin);
  other.step(6000);
  CHECK(other.particles().x != ref.x);
}
