// The AVX2 kernels (Options::wide_kernels, docs/md.md "Disk kernel" and "Ellipse kernel") against the
// scalar ones: the same bits in every record, on busy beds that rebuild, slip, touch walls and sleep,
// with each integrator, and on jumbles of ellipses whose Perram-Wertheim maximiser iterates.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "janssen/md/contact_laws.hpp"
#include "janssen/md/system.hpp"
#include "md_test_piles.hpp"
#include "md_test_util.hpp"

using namespace janssen::md;

namespace {

constexpr double half_width = 0.06;

struct Run {
  Particles particles;
  std::vector<Contact> contacts;
  std::vector<ContactHistory> histories;
  std::uint64_t rebuilds = 0, wakes = 0;
  std::size_t sleepers = 0;  // put to sleep
};

// 60 disks of 1 cm thrown at up to 0.5 m/s into a 12 cm box, falling into a pile: collisions,
// slips, walls, rebuilds.
// sleep: the lower half asleep after 20000 steps and a disk dropped on it (scattered awake and
// active lists, wakes).
// ellipses: md_test::shaken_box's 60 ellipses of e = 3 in the same box instead.
Run run_disks(bool wide, int threads, double skin, bool sleep, const Material& m, Options o, bool ellipses = false) {
  o.wide_kernels = wide;
  o.threads = threads;
  o.min_awake_per_thread = 0;  // a real team of `threads`
  o.neighbour_skin = skin;
  static_assert(half_width == md_test::shaken_box_half_width, "one box");
  System sys = ellipses ? md_test::shaken_box(o) : System(ShapeKind::disk, m, o, silo_walls(half_width));
  if (!ellipses) md_test::add_lattice(sys, 60, half_width, 0.01, 0.01, 11u, 0.5);
  sys.step(20000);
  if (sleep) {
    std::vector<double> y = sys.particles().y;
    std::nth_element(y.begin(), y.begin() + y.size() / 2, y.end());
    for (std::size_t i = 0; i < sys.size(); ++i)
      if (sys.particles().y[i] < y[y.size() / 2]) sys.set_sleeping(i, true);
    ParticleSpec s;
    s.y = 0.2;
    s.vy = -0.5;
    s.a = sys.particles().a[0];
    s.b = sys.particles().b[0];
    sys.add_particle(s);
  }
  const std::size_t sleepers = sys.sleeping_count();
  for (int k = 0; k < 30; ++k) sys.step(100);  // contacts() between calls reads the views
  Run r;
  r.particles = sys.particles();
  r.contacts = sys.contacts();
  r.histories = sys.state().contacts;
  r.rebuilds = sys.neighbour_rebuilds();
  r.wakes = sys.engine_wakes();
  r.sleepers = sleepers;
  return r;
}

bool same(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

bool identical(const Run& a, const Run& b) {
  if (!md_test::identical(a.particles, b.particles) || a.contacts.size() != b.contacts.size() ||
      a.histories.size() != b.histories.size() || a.rebuilds != b.rebuilds || a.wakes != b.wakes)
    return false;
  for (std::size_t c = 0; c < a.contacts.size(); ++c) {
    const Contact &x = a.contacts[c], &y = b.contacts[c];
    if (x.kind != y.kind || x.i != y.i || x.j != y.j || !same(x.nx, y.nx) || !same(x.ny, y.ny) || !same(x.cx, y.cx) ||
        !same(x.cy, y.cy) || !same(x.overlap, y.overlap) || !same(x.normal_force, y.normal_force) ||
        !same(x.tangential_force, y.tangential_force) || !same(x.fx, y.fx) || !same(x.fy, y.fy) ||
        !same(x.tangential_displacement, y.tangential_displacement) || !same(x.lambda, y.lambda) ||
        !same(x.overlap_history, y.overlap_history))
      return false;
  }
  for (std::size_t c = 0; c < a.histories.size(); ++c) {
    const ContactHistory &x = a.histories[c], &y = b.histories[c];
    if (x.kind != y.kind || x.i != y.i || x.j != y.j || !same(x.tangential_displacement, y.tangential_displacement) ||
        !same(x.lambda, y.lambda) || !same(x.overlap_history, y.overlap_history))
      return false;
  }
  return true;
}

// The bed did what the comparison needs: contacts, pair slips (|Ft| = mu |Fn|), wall contacts, rebuilds.
void check_busy(const Run& r, double mu) {
  std::size_t pairs = 0, walls = 0, slipping = 0;
  for (const Contact& c : r.contacts) {
    if (c.kind == ContactKind::particle_wall) {
      ++walls;
      continue;
    }
    ++pairs;
    if (std::fabs(c.tangential_force) >= mu * std::fabs(c.normal_force) * (1 - 1e-12) && c.normal_force != 0)
      ++slipping;
  }
  INFO("pair contacts " << pairs << ", slipping " << slipping << ", wall contacts " << walls << ", rebuilds "
                        << r.rebuilds);
  CHECK(pairs > 30);
  CHECK(walls > 5);
  CHECK(r.rebuilds > 5);
}

bool identical(const std::vector<Contact>& a, const std::vector<Contact>& b) {
  Run x, y;
  x.contacts = a;
  y.contacts = b;
  return identical(x, y);
}

// 40 ellipses of random sizes (b 3 to 8 mm), aspects (1 to 5) and angles, at random overlapping places
// in a 6 cm box: every pair starts cold (lambda 0.5), deep overlaps between very different shapes make
// the maximiser take several Newton steps and bisect, and a small pw_max_iterations stops lanes at the
// cap. Steps the scalar and the wide system side by side; true when positions, velocities, forces and
// every contact field (lambda included) agree bit for bit after each of the first 8 steps and after 300
// more. contacts: the scalar system's contacts after the first step.
bool jumble_same_bits(const Options& options, std::vector<Contact>* contacts = nullptr) {
  const auto make = [&](bool wide) {
    Options o = options;
    o.wide_kernels = wide;
    o.min_awake_per_thread = 0;
    System sys(ShapeKind::ellipse, Material{}, o, silo_walls(0.03));
    md_test::Uniform u(7u, 0x4D440003u);
    for (int k = 0; k < 40; ++k) {
      ParticleSpec s;
      s.b = u.in(0.003, 0.008);
      s.a = s.b * u.in(1.0, 5.0);
      s.x = u.in(-0.025, 0.025);
      s.y = u.in(0.006, 0.06);
      s.angle = u.in(0.0, 2.0 * M_PI);
      s.vx = u.in(-0.3, 0.3);
      s.vy = u.in(-0.3, 0.3);
      s.omega = u.in(-5.0, 5.0);
      sys.add_particle(s);
    }
    return sys;
  };
  System scalar = make(false), wide = make(true);
  bool same = true;
  for (int s = 0; s < 8; ++s) {
    scalar.step(1);
    wide.step(1);
    const std::vector<Contact> c = scalar.contacts();
    if (s == 0 && contacts) *contacts = c;
    same = same && md_test::identical(scalar.particles(), wide.particles()) && identical(c, wide.contacts());
  }
  scalar.step(300);
  wide.step(300);
  return same && md_test::identical(scalar.particles(), wide.particles()) &&
         identical(scalar.contacts(), wide.contacts());
}

}  // namespace

TEST_CASE("md wide kernels: the AVX2 disk kernels give the scalar kernels' bits", "[md]") {
  if (!wide_kernels_supported()) WARN("this CPU has no AVX2: both runs use the scalar kernels");
  const Material m;
  const Options o;
  const struct {
    int threads;
    double skin;
  } cases[] = {{1, 0.002}, {1, 0.0003}, {2, 0.002}};  // 0.3 mm: a rebuild every few steps
  for (const auto& c : cases) {
    INFO("threads " << c.threads << ", skin " << c.skin);
    const Run scalar = run_disks(false, c.threads, c.skin, false, m, o);
    check_busy(scalar, m.friction);
    CHECK(identical(scalar, run_disks(true, c.threads, c.skin, false, m, o)));
  }
}

TEST_CASE("md wide kernels: the same bits with sleepers, wakes and scattered active lists", "[md]") {
  const Material m;
  const Options o;
  for (const int threads : {1, 2}) {
    INFO("threads " << threads);
    const Run scalar = run_disks(false, threads, 0.002, true, m, o);
    CHECK(scalar.sleepers > 0);
    CHECK(scalar.wakes > 0);
    CHECK(identical(scalar, run_disks(true, threads, 0.002, true, m, o)));
  }
}

TEST_CASE("md wide kernels: the same bits with the Euler integrators", "[md]") {
  const Material m;
  for (const Integrator integ : {Integrator::symplectic_euler, Integrator::explicit_euler}) {
    INFO("integrator " << static_cast<int>(integ));
    Options o;
    o.integrator = integ;
    const Run scalar = run_disks(false, 1, 0.002, false, m, o);
    check_busy(scalar, m.friction);
    CHECK(identical(scalar, run_disks(true, 1, 0.002, false, m, o)));
  }
}

TEST_CASE("md wide kernels: the wide sums, kicks and drift give the scalar bits for ellipses and other laws", "[md]") {
  const Material m;
  Options o;
  for (const bool sleep : {false, true}) {
    INFO("ellipses, sleep " << sleep);
    const Run scalar = run_disks(false, 1, 0.002, sleep, m, o, true);
    check_busy(scalar, m.friction);
    CHECK(identical(scalar, run_disks(true, 1, 0.002, sleep, m, o, true)));
  }
  for (const NormalLaw law : {NormalLaw::hertz, NormalLaw::walton_braun}) {
    INFO("disks, law " << normal_law_name(law));
    o.normal_law = law;
    const Run scalar = run_disks(false, 1, 0.002, false, m, o);
    check_busy(scalar, m.friction);
    CHECK(identical(scalar, run_disks(true, 1, 0.002, false, m, o)));
  }
}

TEST_CASE("md wide kernels: the same bits with a clamped normal force, no slip reset and a pair damper", "[md]") {
  Material m;
  m.pair_tangential_damping = 5.0;
  Options o;
  o.clamp_attractive_normal_force = true;
  o.tangential_slip = TangentialSlip::no_reset;
  const Run scalar = run_disks(false, 1, 0.002, false, m, o);
  check_busy(scalar, m.friction);
  CHECK(identical(scalar, run_disks(true, 1, 0.002, false, m, o)));
  o.tangential_slip = TangentialSlip::reset_to_cap;
  CHECK(identical(run_disks(false, 1, 0.002, false, m, o), run_disks(true, 1, 0.002, false, m, o)));
}

TEST_CASE("md wide kernels: the AVX2 ellipse kernel gives the scalar bits on cold, deep, iterating contacts", "[md]") {
  if (!wide_kernels_supported()) WARN("this CPU has no AVX2: both runs use the scalar kernels");
  // The jumble needs the maximiser's iterations: stopping it after one evaluation changes the contacts.
  Options one, many;
  one.pw_max_iterations = 1;
  many.pw_tolerance = 1e-13;
  std::vector<Contact> after_one, after_many;
  CHECK(jumble_same_bits(one, &after_one));
  CHECK(jumble_same_bits(many, &after_many));
  REQUIRE(after_one.size() > 40);
  std::size_t pairs = 0, differ = 0;  // pair contacts of `one` whose lambda is another or that `many` lacks
  for (const Contact& c : after_one) {
    if (c.kind != ContactKind::particle_particle) continue;
    ++pairs;
    const auto same_pair = [&](const Contact& d) { return d.kind == c.kind && d.i == c.i && d.j == c.j; };
    const auto it = std::find_if(after_many.begin(), after_many.end(), same_pair);
    differ += it == after_many.end() || it->lambda != c.lambda;
  }
  INFO("pair contacts " << pairs << ", changed by further iterations " << differ);
  CHECK(differ > pairs / 2);
  const struct {
    int max_iterations;
    double tolerance;
    EllipseForce force;
  } cases[] = {{60, 1e-6, EllipseForce::contact_normal},
               {3, 1e-13, EllipseForce::contact_normal},
               {60, 1e-6, EllipseForce::line_of_centres},
               {2, 1e-9, EllipseForce::line_of_centres},
               {60, 0.3, EllipseForce::contact_normal}};  // 0.3: lanes stop on the bracket width
  for (const auto& c : cases) {
    INFO("pw_max_iterations " << c.max_iterations << ", pw_tolerance " << c.tolerance << ", force "
                              << static_cast<int>(c.force));
    Options o;
    o.pw_max_iterations = c.max_iterations;
    o.pw_tolerance = c.tolerance;
    o.ellipse_force = c.force;
    CHECK(jumble_same_bits(o));
  }
  Options o;  // the force laws' options
  o.clamp_attractive_normal_force = true;
  o.tangential_slip = TangentialSlip::no_reset;
  CHECK(jumble_same_bits(o));
  o.threads = 2;
  CHECK(jumble_same_bits(o));
}

TEST_CASE("md wide kernels: the ellipse kernel's bits in a shaken box with 2 threads, rebuilds and other options",
          "[md]") {
  const Material m;
  Options o;
  o.ellipse_force = EllipseForce::line_of_centres;
  const Run scalar = run_disks(false, 2, 0.0003, false, m, o, true);
  CHECK(scalar.rebuilds > 100);  // the literal force heats the box (docs/md.md): few contacts, many rebuilds
  CHECK(scalar.contacts.size() > 10);
  CHECK(identical(scalar, run_disks(true, 2, 0.0003, false, m, o, true)));
  o = Options{};
  o.clamp_attractive_normal_force = true;
  o.tangential_slip = TangentialSlip::no_reset;
  Material damped;
  damped.pair_tangential_damping = 5.0;
  CHECK(identical(run_disks(false, 1, 0.002, true, damped, o, true), run_disks(true, 1, 0.002, true, damped, o, true)));
}
