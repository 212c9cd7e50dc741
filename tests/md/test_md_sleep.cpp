// Sleeping particles (System::set_sleeping): frozen sleepers, the wake rule, static balance of a
// half-sleeping pile, determinism across threads and restarts, and the fill driver's use of them.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <set>
#include <vector>

#include "janssen/md/system.hpp"
#include "janssen/md/walls.hpp"
#include "md_test_piles.hpp"
#include "md_test_util.hpp"

using namespace janssen::md;
namespace fs = std::filesystem;

namespace {

using md_test::identical;
using md_test::same_bits;
using md_test::settled_pile;

// Puts to sleep every particle whose centre is below the median height.
void sleep_lower_half(System& sys) {
  std::vector<double> y = sys.particles().y;
  std::nth_element(y.begin(), y.begin() + y.size() / 2, y.end());
  const double median = y[y.size() / 2];
  for (std::size_t i = 0; i < sys.size(); ++i)
    if (sys.particles().y[i] < median) sys.set_sleeping(i, true);
}

double top_of(const System& sys) {
  double t = 0;
  const Particles& p = sys.particles();
  for (std::size_t i = 0; i < sys.size(); ++i) t = std::max(t, p.y[i] + p.a[i]);
  return t;
}


}  // namespace

TEST_CASE("md sleep: sleepers do not move, and a particle falling on a sleeping pile wakes every particle it strikes",
          "[md]") {
  System sys = settled_pile(ShapeKind::disk, 0.01, 0.01, 40, 0.05, 7u);
  const std::size_t n = sys.size();
  for (std::size_t i = 0; i < n; ++i) sys.set_sleeping(i, true);
  REQUIRE(sys.sleeping_count() == n);
  const Particles before = sys.particles();
  sys.step(500);
  // Nothing awake: positions are bit-identical, no wake fired, the kinetic energy is zero.
  CHECK(same_bits(sys.particles().x, before.x));
  CHECK(same_bits(sys.particles().y, before.y));
  CHECK(sys.engine_wakes() == 0);
  CHECK(sys.kinetic_energy() == 0.0);

  ParticleSpec s;
  s.x = 0.003;
  s.y = top_of(sys) + 0.012;  // 2 mm above the pile's highest point
  s.vy = -0.3;                // impact at about 0.3 m/s: damping force nu v = 12 N >> m g
  s.a = s.b = 0.01;
  const std::size_t drop = sys.add_particle(s);
  std::set<std::uint32_t> struck;
  std::size_t missed = 0;
  for (int k = 0; k < 2000; ++k) {
    sys.step(1);
    // The strike that started in this step has woken its sleeping partner in the same step.
    for (const Contact& c : sys.contacts())
      if (c.kind == ContactKind::particle_particle && (c.i == drop || c.j == drop)) {
        const std::uint32_t other = c.i == drop ? c.j : c.i;
        struck.insert(other);
        if (sys.sleeping(other)) ++missed;
      }
  }
  INFO("struck " << struck.size() << " wakes " << sys.engine_wakes() << " asleep " << sys.sleeping_count());
  CHECK(!struck.empty());
  CHECK(missed == 0);
  CHECK(sys.engine_wakes() >= struck.size());
  CHECK(sys.sleeping_count() < n);
}

TEST_CASE("md sleep: a settled pile with its lower half asleep stays in static balance and the top does not drift",
          "[md]") {
  // Sleepers are frozen at zero velocity; the awake top rests on them. Over T = 0.02 s the mean
  // reaction of floor + walls equals the weight W to 1e-3 W (as for the awake pile in
  // test_md_dynamics), and the awake particles move by less than 1e-3 b from the positions the
  // same pile reaches without sleepers.
  const auto [a, b] = semi_axes_for_aspect(2.25);
  for (ShapeKind shape : {ShapeKind::disk, ShapeKind::ellipse}) {
    const double pa = shape == ShapeKind::disk ? 0.01 : a, pb = shape == ShapeKind::disk ? 0.01 : b;
    const std::size_t n = 40;
    System ref = settled_pile(shape, pa, pb, n, 0.05, 12u);
    System sys = settled_pile(shape, pa, pb, n, 0.05, 12u);
    sleep_lower_half(sys);
    REQUIRE(sys.sleeping_count() >= n / 2 - 1);
    const Material& m = sys.material();
    const double W = static_cast<double>(n) * m.mass * m.gravity;
    double wall_y = 0;
    const int samples = 2000;
    for (int s = 0; s < samples; ++s) {
      sys.step(1);
      ref.step(1);
      for (const Contact& ct : sys.contacts())
        if (ct.kind == ContactKind::particle_wall) wall_y += ct.fy / samples;
    }
    double drift = 0;
    for (std::size_t i = 0; i < n; ++i)
      if (!sys.sleeping(i))
        drift = std::max(drift, std::hypot(sys.particles().x[i] - ref.particles().x[i],
                                           sys.particles().y[i] - ref.particles().y[i]));
    INFO("shape " << int(shape) << " wakes " << sys.engine_wakes() << " drift " << drift << " wall_y/W " << wall_y / W);
    CHECK(wall_y == Approx(W).epsilon(1e-3));
    CHECK(drift < 1e-3 * pb);
    CHECK(sys.engine_wakes() == 0);  // a resting pile does not wake its sleepers
  }
}

namespace {

// 60 ellipses shaken in a narrow box, the lower half put to sleep at 3000 steps, then a fast
// particle dropped onto them: sleepers, wakes and frozen records all take part.
Particles run_sleeping_box(int threads, double skin, bool restart, std::vector<std::uint8_t>* flags = nullptr) {
  Options o;
  o.threads = threads;
  o.min_awake_per_thread = 0;  // a real team of `threads` for these 60 particles
  o.neighbour_skin = skin;
  System sys = md_test::shaken_box(o);
  sys.step(3000);
  sleep_lower_half(sys);
  ParticleSpec s;
  s.y = top_of(sys) + 0.02;
  s.vy = -0.5;
  s.a = sys.particles().a[0];  // the box's ellipses
  s.b = sys.particles().b[0];
  sys.add_particle(s);
  sys.step(1500);
  if (restart) {
    System again(sys.state(), Material{}, o, silo_walls(md_test::shaken_box_half_width));
    again.step(1500);
    if (flags) *flags = again.state().sleeping;
    return again.particles();
  }
  sys.step(1500);
  if (flags) *flags = sys.state().sleeping;
  return sys.particles();
}

}  // namespace

TEST_CASE("md sleep: runs with sleepers are bitwise reproducible across thread counts, skins and restarts", "[md]") {
  std::vector<std::uint8_t> f0, f1, f2, f3;
  const Particles ref = run_sleeping_box(1, 0.002, false, &f0);
  CHECK(identical(ref, run_sleeping_box(2, 0.002, false, &f1)));
  CHECK(identical(ref, run_sleeping_box(1, 0.0003, false, &f2)));
  CHECK(identical(ref, run_sleeping_box(2, 0.002, true, &f3)));
  CHECK(f0 == f1);
  CHECK(f0 == f2);
  CHECK(f0 == f3);
  CHECK(std::count(f0.begin(), f0.end(), 1) > 0);  // some particles are still asleep at the end
}

TEST_CASE("md sleep: rebuilds that search only the moved particles give the run of full rebuilds", "[md]") {
  // The same sleeping box, its lowest three quarters put to sleep, stepped one step at a time: once
  // as is (the Verlet rebuilds search only the particles moved since the last one, about a quarter
  // here), once with the skin changed by one
  // ulp before every step, which makes every step rebuild the list by a full search. Both runs
  // must end with the same bits, and some particles must still be asleep (so the searches skipped
  // pairs of sleepers).
  const auto run = [](bool full) {
    Options o;
    o.min_awake_per_thread = 0;
    System sys = md_test::shaken_box(o);
    const double skin = o.neighbour_skin, other = std::nextafter(skin, 1.0);
    const auto steps = [&](int n) {
      for (int s = 0; s < n; ++s) {
        if (full) {
          o.neighbour_skin = (s % 2 == 0) ? other : skin;
          sys.set_options(o);
        }
        sys.step(1);
      }
    };
    steps(3000);
    std::vector<double> y = sys.particles().y;
    std::nth_element(y.begin(), y.begin() + 3 * y.size() / 4, y.end());
    for (std::size_t i = 0; i < sys.size(); ++i)
      if (sys.particles().y[i] < y[3 * y.size() / 4]) sys.set_sleeping(i, true);
    ParticleSpec sp;
    sp.y = top_of(sys) + 0.02;
    sp.vy = -0.5;
    sp.a = sys.particles().a[0];
    sp.b = sys.particles().b[0];
    sys.add_particle(sp);
    steps(3000);
    return std::make_pair(sys.particles(), sys.state().sleeping);
  };
  const auto [p_moved, asleep_moved] = run(false);
  const auto [p_full, asleep_full] = run(true);
  CHECK(identical(p_moved, p_full));
  CHECK(asleep_moved == asleep_full);
  CHECK(std::count(asleep_moved.begin(), asleep_moved.end(), 1) > 0);
}

TEST_CASE("md sleep: sleeping_flags lists System::sleeping for every particle", "[md]") {
  Options o;
  System sys = md_test::shaken_box(o);
  sys.step(200);
  sleep_lower_half(sys);
  sys.step(200);
  const std::vector<std::uint8_t>& flags = sys.sleeping_flags();
  REQUIRE(flags.size() == sys.size());
  std::size_t asleep = 0;
  for (std::size_t i = 0; i < sys.size(); ++i) {
    CHECK(bool(flags[i]) == sys.sleeping(i));
    asleep += flags[i];
  }
  CHECK(asleep == sys.sleeping_count());
  CHECK(asleep > 0);
}

TEST_CASE("md sleep: invalid uses are rejected naming the argument", "[md]") {
  System sys(ShapeKind::disk, Material{}, Options{}, silo_walls(0.05));
  ParticleSpec s;
  s.y = 0.02;
  sys.add_particle(s);
  CHECK_THROWS_WITH(sys.set_sleeping(1, true), Catch::Contains("set_sleeping") && Catch::Contains("i = 1"));
  sys.set_sleeping(0, true);
  CHECK(sys.sleeping(0));
  CHECK_THROWS_WITH(sys.set_velocity(0, 1, 0, 0), Catch::Contains("asleep"));
  State st = sys.state();
  REQUIRE(st.sleeping.size() == 1);
  st.particles.vx[0] = 0.1;
  CHECK_THROWS_WITH(System(st, Material{}, Options{}, silo_walls(0.05)), Catch::Contains("non-zero velocity"));
  st.particles.vx[0] = 0.0;
  st.sleeping.push_back(0);
  CHECK_THROWS_WITH(System(st, Material{}, Options{}, silo_walls(0.05)), Catch::Contains("state.sleeping"));
  Options bad;
  bad.wake_force_ratio = -1;
  CHECK_THROWS_WITH(bad.validate(), Catch::Contains("wake_force_ratio"));
}
