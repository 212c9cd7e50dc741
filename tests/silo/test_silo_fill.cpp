// The drip filling on small silos: static balance of the relaxed filling, Love-Weber cross-check,
// determinism and bit-identical resume from a checkpoint file.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "janssen/md/contact_laws.hpp"
#include "janssen/silo/measure.hpp"
#include "janssen/silo/silo_fill.hpp"
#include "janssen/silo/state_io.hpp"

using namespace janssen::md;
using namespace janssen::silo;
namespace fs = std::filesystem;

namespace {

// 48 ellipses e = 2.25 in a silo of 2R = 8 cm (about 3 layers of ellipses deep in R units).
SiloFillOptions small_fill(int threads = 1) {
  SiloFillOptions o;
  o.half_width = 0.04;
  o.aspect = 2.25;
  o.particles = 48;
  o.seed = 7;
  o.threads = threads;
  o.relax_max_time = 5.0;
  return o;
}

const SiloFill& relaxed_small_filling() {
  static const SiloFill fill = [] {
    SiloFill f(small_fill(), Material{}, Options{});
    f.run();
    return f;
  }();
  return fill;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

bool same_state(const State& a, const State& b) {
  const auto cols = {&Particles::x, &Particles::y, &Particles::angle, &Particles::vx, &Particles::vy, &Particles::omega,
                     &Particles::fx, &Particles::fy, &Particles::torque};
  for (auto c : cols)
    if (!same_bits(a.particles.*c, b.particles.*c)) return false;
  if (a.contacts.size() != b.contacts.size() || a.steps != b.steps || a.time != b.time) return false;
  for (std::size_t k = 0; k < a.contacts.size(); ++k) {
    const auto &p = a.contacts[k], &q = b.contacts[k];
    if (p.kind != q.kind || p.i != q.i || p.j != q.j ||
        std::memcmp(&p.tangential_displacement, &q.tangential_displacement, sizeof(double)) != 0 ||
        std::memcmp(&p.lambda, &q.lambda, sizeof(double)) != 0 ||
        std::memcmp(&p.overlap_history, &q.overlap_history, sizeof(double)) != 0)
      return false;
  }
  return true;
}

}  // namespace

TEST_CASE("silo fill: a relaxed small filling (48 ellipses) is in static equilibrium", "[md][slow]") {
  SECTION("every particle stays inside the silo and the KE thresholds are met") {
    const SiloFill& f = relaxed_small_filling();
    const FillProgress& p = f.progress();
    CHECK(p.phase == FillPhase::done);
    CHECK(p.relaxed);
    CHECK(p.dropped == 48);
    CHECK(p.timeouts == 0);
    CHECK(p.kinetic_energy / 48 < small_fill().relax_ke_per_particle);
    const Particles& q = f.system().particles();
    REQUIRE(q.size() == 48);
    for (std::size_t i = 0; i < q.size(); ++i) {
      CHECK(std::abs(q.x[i]) < 0.04);
      CHECK(q.y[i] > 0);
    }
    }
  SECTION("wall shear on both walls plus floor load equals the weight to 1e-3") {
    const Measurement m = measure(make_snapshot(relaxed_small_filling().system()));
    INFO("walls " << (m.wall_shear_left + m.wall_shear_right) / m.total_weight << " W, floor " << m.floor_load / m.total_weight
                  << " W, residual " << m.balance_relative);
    CHECK(std::abs(m.balance_relative) < 1e-3);
    CHECK(m.packing_fraction > 0.5);
    CHECK(m.packing_fraction < 0.95);
    CHECK(m.coordination_number > 2.0);
    }
  SECTION("the cut stress equals weight above minus wall shear above within the net-force bound") {
    const System& sys = relaxed_small_filling().system();
    const PileSnapshot snap = make_snapshot(sys);
    const Measurement m = measure(snap);
    // The part above a cut is in equilibrium up to the net forces F_i of its particles:
    // |2R sigma_v(y) - (W_above - G_above)| <= sum_i |F_i| (all particles: a bound for every cut).
    const Particles& p = sys.particles();
    double residual_bound = 0;
    for (std::size_t i = 0; i < p.size(); ++i) residual_bound += std::hypot(p.fx[i], p.fy[i]);
    residual_bound += 1e-12 * m.total_weight;  // round-off of the sums
    REQUIRE(!m.sections.empty());
    for (const auto& sec : m.sections) {
      double above = 0;
      for (std::size_t i = 0; i < p.size(); ++i)
        if (p.y[i] > sec.height) above += p.mass[i] * sys.material().gravity;
      for (const auto& w : snap.walls)
        if (w.wall != Boundary::floor && w.point.y() > sec.height) above -= w.force_on_particle.y();
      INFO("y = " << sec.height << ": 2R sigma_v = " << 2 * m.half_width * sec.sigma_v << ", W - G above = " << above);
      CHECK(std::abs(2 * m.half_width * sec.sigma_v - above) <= residual_bound);
    }
    CHECK(residual_bound < 1e-3 * m.total_weight);
    }
  SECTION("Love-Weber slab averages agree with the cut stress up to the face-crossing branches") {
    MeasureOptions opt;
    opt.love_weber_slab = 1.0;
    const PileSnapshot snap = make_snapshot(relaxed_small_filling().system());
    const Measurement m = measure(snap, opt);
    REQUIRE(m.slabs.size() >= 2);
    // The two averages differ only by the parts of the branch segments (centre -> contact point) that
    // cross a slab face: |LW - cut| <= (1/(2R h)) sum over crossing segments |f_y| |c_y - p_y|.
    for (const auto& s : m.slabs) {
      double bound = 0;
      auto add = [&](double py, double cy, double fy) {
        for (double face : {s.y_lo, s.y_hi})
          if ((py - face) * (cy - face) < 0) bound += std::abs(fy) * std::abs(cy - py);
      };
      for (const auto& c : snap.pairs) {
        add(snap.centre[c.i].y(), c.point.y(), c.force_on_i.y());
        add(snap.centre[c.j].y(), c.point.y(), -c.force_on_i.y());
      }
      for (const auto& c : snap.walls) add(snap.centre[c.i].y(), c.point.y(), c.force_on_particle.y());
      bound /= 2 * m.half_width * (s.y_hi - s.y_lo);
      INFO("slab x = " << s.depth_mid << ": cut " << s.sigma_cut_mean << ", Love-Weber " << s.sigma_love_weber
                       << ", face bound " << bound);
      CHECK(std::abs(s.sigma_love_weber - s.sigma_cut_mean) <= bound * (1 + 1e-12) + 1e-12);
      CHECK(s.sigma_cut_mean > 0);
    }
    }
}

TEST_CASE("silo fill: an interrupted and resumed filling ends bit-identical to an uninterrupted one, for each "
          "normal law",
          "[md][slow]") {
  const fs::path dir = fs::path(JANSSEN_BINARY_DIR) / "tests" / "scratch_silo_fill";
  fs::create_directories(dir);
  SiloFillOptions o = small_fill();
  o.particles = 20;
  for (const NormalLaw law : {NormalLaw::linear, NormalLaw::hertz, NormalLaw::walton_braun}) {
  INFO("law " << normal_law_name(law));
  Options engine;
  engine.normal_law = law;
  const State reference = [&] {
    SiloFill f(o, Material{}, engine);
    f.run();
    return f.state();
  }();
  if (law != NormalLaw::linear) {  // the records the resume must carry
    bool any = false;
    for (const ContactHistory& c : reference.contacts) any = any || c.overlap_history > 0;
    CHECK(any);
  }
  // Interrupt twice: once while dropping, once while relaxing; each time through a file.
  for (const std::uint64_t stop_at : {std::uint64_t(150), std::uint64_t(0)}) {
    SiloFill first(o, Material{}, engine);
    std::uint64_t checks = 0;
    const bool done = first.run([&](const FillProgress& p) {
      ++checks;
      return stop_at > 0 ? checks < stop_at : p.phase != FillPhase::relaxing;
    });
    REQUIRE(!done);
    FillingRecord rec;
    rec.state = first.state();
    rec.progress = first.progress();
    rec.fill = o;
    const fs::path path = dir / "checkpoint.h5";
    write_filling(path.string(), rec);
    const FillingRecord back = read_filling(path.string());
    SiloFill resumed(back.fill, back.material, engine, back.state, back.progress);
    REQUIRE(resumed.run());
    CHECK(same_state(resumed.state(), reference));
  }
  }
}

TEST_CASE("silo fill: with target_height the drip stops when the top surface reaches it", "[md][slow]") {
  SiloFillOptions o = small_fill();
  o.target_height = 2.0;  // 8 cm in this 8 cm silo; 48 particles would reach about 11 cm
  SiloFill f(o, Material{}, Options{});
  REQUIRE(f.run());
  const FillProgress& p = f.progress();
  CHECK(p.drip_stop == DripStop::target_height);
  CHECK(p.dropped < o.particles);
  CHECK(p.stop_surface_height >= 2.0 * o.half_width);
  // Without a target the drip stops at the count.
  SiloFillOptions n = small_fill();
  n.particles = 5;
  SiloFill g(n, Material{}, Options{});
  REQUIRE(g.run());
  CHECK(g.progress().drip_stop == DripStop::count);
  CHECK(g.progress().dropped == 5);
  n.target_height = -1;
  CHECK_THROWS_WITH(n.validate(), Catch::Contains("target_height") && Catch::Contains("-1"));
}

TEST_CASE("silo fill: the release sequence depends only on the seed", "[md]") {
  SiloFillOptions o = small_fill();
  SiloFill a(o, Material{}, Options{}), b(o, Material{}, Options{});
  o.seed = 8;
  SiloFill c(o, Material{}, Options{});
  const Particles &pa = a.system().particles(), &pb = b.system().particles(), &pc = c.system().particles();
  REQUIRE(pa.size() == 1);
  CHECK(pa.vx[0] == pb.vx[0]);
  CHECK(pa.omega[0] == pb.omega[0]);
  CHECK(pa.angle[0] == pb.angle[0]);
  CHECK(pa.vx[0] != pc.vx[0]);
  CHECK(std::abs(pa.vx[0]) <= o.release_speed);
  CHECK(std::abs(pa.omega[0]) <= o.release_spin);
  CHECK(pa.y[0] == Approx(o.release_gap * a.a()).epsilon(1e-15));
}

TEST_CASE("silo fill: invalid options are rejected naming the field and value", "[md]") {
  SiloFillOptions o = small_fill();
  o.release_gap = 0.5;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("release_gap = 0.5"));
  o = small_fill();
  o.fill_time_step = 2e-3;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("fill_time_step"));
  o = small_fill();
  o.half_width = 0.01;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("half_width = 0.01"));
  o = small_fill();
  o.fill_time_step = 1e-4;  // above the engine's stability bound (contact time / 7)
  CHECK_THROWS_AS(SiloFill(o, Material{}, Options{}), std::invalid_argument);
}

TEST_CASE("silo fill: K release sources put K particles per release at the lane centres, each above its own column",
          "[md][slow]") {
  SiloFillOptions o = small_fill();
  o.half_width = 0.09;  // 2R = 18 cm: three lanes of 6 cm, each wider than 2a = 3 cm
  o.release_sources = 3;
  o.particles = 40;     // 13 full releases and a last one of a single particle
  SiloFill f(o, Material{}, Options{});
  const Particles& p0 = f.system().particles();
  REQUIRE(p0.size() == 3);
  const double lane = 2 * o.half_width / 3;
  for (std::size_t k = 0; k < 3; ++k) {
    CHECK(p0.x[k] == Approx(-o.half_width + (double(k) + 0.5) * lane).epsilon(1e-15));
    CHECK(p0.y[k] == Approx(o.release_gap * f.a()).epsilon(1e-15));  // an empty floor under each source
  }
  // Each particle has its own release draw (counter = particle index): the three differ.
  CHECK(p0.vx[0] != p0.vx[1]);
  CHECK(p0.vx[1] != p0.vx[2]);
  REQUIRE(f.run());
  const FillProgress& pr = f.progress();
  CHECK(pr.dropped == 40);
  CHECK(f.system().size() == 40);
  CHECK(pr.relaxed);
  // Static balance of the relaxed filling: wall shear plus floor load equal the weight to 1e-3, as for
  // the single source; every particle inside the silo.
  const Measurement m = measure(make_snapshot(f.system()));
  CHECK(std::abs(m.balance_relative) < 1e-3);
  const Particles& q = f.system().particles();
  for (std::size_t i = 0; i < q.size(); ++i) CHECK(std::abs(q.x[i]) < o.half_width);
  // Lanes too narrow for the particle are refused, naming the field and value.
  o.release_sources = 7;  // lanes of 2.57 cm < 2a = 3 cm
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("release_sources = 7"));
  o.release_sources = 0;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("release_sources = 0"));
}
