// HDF5 state and profile files: exact round trips and atomic writes.
#include <catch2/catch.hpp>

#include <cstring>
#include <filesystem>
#include <random>

#include "janssen/silo/state_io.hpp"

using namespace janssen::md;
using namespace janssen::silo;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::path(JANSSEN_BINARY_DIR) / "tests" / "scratch_silo_io";
  fs::create_directories(dir);
  const fs::path p = dir / name;
  fs::remove(p);
  return p;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

FillingRecord synthetic_record(std::size_t n) {
  std::mt19937_64 gen(12345);
  std::uniform_real_distribution<double> u(-1, 1);
  FillingRecord r;
  r.state.shape = ShapeKind::ellipse;
  r.state.time = 1.0 / 3.0;
  r.state.steps = 123456789;
  for (auto col : {&Particles::x, &Particles::y, &Particles::angle, &Particles::vx, &Particles::vy, &Particles::omega,
                   &Particles::a, &Particles::b, &Particles::mass, &Particles::inertia, &Particles::fx, &Particles::fy,
                   &Particles::torque}) {
    auto& v = r.state.particles.*col;
    for (std::size_t i = 0; i < n; ++i) v.push_back(u(gen) * 1e-3);
  }
  for (std::size_t k = 0; k < 2 * n; ++k) {
    ContactHistory c;
    c.kind = k % 3 == 0 ? ContactKind::particle_wall : ContactKind::particle_particle;
    c.i = std::uint32_t(k % n);
    c.j = std::uint32_t((k * 7) % n);
    c.tangential_displacement = u(gen) * 1e-6;
    c.lambda = 0.5 + 0.4 * u(gen);
    r.state.contacts.push_back(c);
  }
  r.progress.phase = FillPhase::relaxing;
  r.progress.dropped = n;
  r.progress.timeouts = 3;
  r.progress.steps = r.state.steps;
  r.progress.time = r.state.time;
  r.progress.last_drop_time = 0.1 + 1e-17;
  r.progress.relax_start_time = 0.2;
  r.progress.kinetic_energy = 1e-9 / 7;
  r.progress.max_particle_kinetic_energy = 2e-10 / 3;
  r.fill.aspect = 2.25;
  r.fill.particles = n;
  r.fill.seed = 987654321;
  r.fill.trigger = DropTrigger::last_particle_at_rest;
  r.fill.keep_velocities_at_restart = false;
  r.material.wall_tangential_damping = 12.5;
  r.scene_text = "name = \"x\"\n# \xc3\xa9 UTF-8\n";
  r.provenance.program_version = "janssen test";
  r.provenance.seed = r.fill.seed;
  r.provenance.threads = 2;
  r.provenance.wall_time_seconds = 12.75;
  r.provenance.command_line = "janssen fill --scene x";
  return r;
}

}  // namespace

TEST_CASE("state_io: a filling record survives write and read bit for bit", "[md]") {
  const fs::path p = scratch("filling.h5");
  const FillingRecord w = synthetic_record(57);
  write_filling(p.string(), w);
  const FillingRecord r = read_filling(p.string());
  const Particles &a = w.state.particles, &b = r.state.particles;
  for (auto col : {&Particles::x, &Particles::y, &Particles::angle, &Particles::vx, &Particles::vy, &Particles::omega,
                   &Particles::a, &Particles::b, &Particles::mass, &Particles::inertia, &Particles::fx, &Particles::fy,
                   &Particles::torque})
    CHECK(same_bits(a.*col, b.*col));
  REQUIRE(r.state.contacts.size() == w.state.contacts.size());
  for (std::size_t k = 0; k < w.state.contacts.size(); ++k) {
    CHECK(r.state.contacts[k].kind == w.state.contacts[k].kind);
    CHECK(r.state.contacts[k].i == w.state.contacts[k].i);
    CHECK(r.state.contacts[k].j == w.state.contacts[k].j);
    CHECK(std::memcmp(&r.state.contacts[k].tangential_displacement, &w.state.contacts[k].tangential_displacement,
                      sizeof(double)) == 0);
    CHECK(std::memcmp(&r.state.contacts[k].lambda, &w.state.contacts[k].lambda, sizeof(double)) == 0);
  }
  CHECK(r.state.shape == w.state.shape);
  CHECK(r.state.time == w.state.time);
  CHECK(r.state.steps == w.state.steps);
  CHECK(r.progress.phase == w.progress.phase);
  CHECK(r.progress.dropped == w.progress.dropped);
  CHECK(r.progress.timeouts == w.progress.timeouts);
  CHECK(r.progress.last_drop_time == w.progress.last_drop_time);
  CHECK(r.progress.kinetic_energy == w.progress.kinetic_energy);
  CHECK(r.fill.aspect == w.fill.aspect);
  CHECK(r.fill.seed == w.fill.seed);
  CHECK(r.fill.trigger == w.fill.trigger);
  CHECK(r.fill.keep_velocities_at_restart == w.fill.keep_velocities_at_restart);
  CHECK(r.material.wall_tangential_damping == w.material.wall_tangential_damping);
  CHECK(r.scene_text == w.scene_text);
  CHECK(r.provenance.threads == 2);
  CHECK(r.provenance.wall_time_seconds == 12.75);
  CHECK(r.provenance.command_line == w.provenance.command_line);
  CHECK(!r.provenance.created_utc.empty());
}

TEST_CASE("state_io: a failed write leaves neither the target nor a temporary behind", "[md]") {
  const fs::path dir = fs::path(JANSSEN_BINARY_DIR) / "tests" / "scratch_silo_io" / "no_such_dir";
  fs::remove_all(dir);
  CHECK_THROWS_AS(write_filling((dir / "f.h5").string(), synthetic_record(3)), std::runtime_error);
  CHECK(!fs::exists(dir));
  // Replacing an existing file keeps the old content until the new one is complete.
  const fs::path p = scratch("replace.h5");
  write_filling(p.string(), synthetic_record(4));
  write_filling(p.string(), synthetic_record(9));
  CHECK(read_filling(p.string()).state.particles.size() == 9);
  for (const auto& e : fs::directory_iterator(p.parent_path()))
    CHECK(e.path().string().find(".tmp.") == std::string::npos);
}

TEST_CASE("state_io: reading a file that is not a filling names the file", "[md]") {
  const fs::path p = scratch("not_hdf5.h5");
  {
    std::FILE* f = std::fopen(p.string().c_str(), "w");
    std::fputs("plain text\n", f);
    std::fclose(f);
  }
  CHECK_THROWS_WITH(read_filling(p.string()), Catch::Contains(p.string()) && Catch::Contains("not an HDF5 file"));
  CHECK_THROWS_WITH(read_filling((p.parent_path() / "missing.h5").string()), Catch::Contains("missing.h5"));
}

TEST_CASE("state_io: profiles survive write and read exactly", "[md]") {
  ProfilesRecord w;
  Measurement& m = w.measurement;
  m.half_width = 0.1;
  m.top_height = 1.234;
  m.total_weight = 58.9;
  m.gamma = 1234.5;
  m.packing_fraction = 0.81;
  m.coordination_number = 3.9;
  m.balance_relative = -2e-5;
  m.particles = 600;
  m.wall_contacts = {{1.0, 2.34, Boundary::left_wall, 0.5, 0.1}, {0.5, 7.34, Boundary::right_wall, 0.7, -0.05}};
  m.sections = {{1.2, 0.05, 3.0}, {1.1, 0.1, 5.0}};
  m.slabs = {{1.0, 1.1, 1.5, 4.0, 4.1, 17}};
  w.dimensionless = dimensionless(m);
  w.scene_text = "seed = 1\n";
  w.source_filling = "filling.h5";
  const fs::path p = scratch("profiles.h5");
  write_profiles(p.string(), w);
  const ProfilesRecord r = read_profiles(p.string());
  CHECK(r.measurement.gamma == m.gamma);
  CHECK(r.measurement.balance_relative == m.balance_relative);
  CHECK(r.measurement.particles == 600);
  REQUIRE(r.measurement.wall_contacts.size() == 2);
  CHECK(r.measurement.wall_contacts[1].wall == Boundary::right_wall);
  CHECK(r.measurement.wall_contacts[1].shear == -0.05);
  REQUIRE(r.measurement.slabs.size() == 1);
  CHECK(r.measurement.slabs[0].particles == 17);
  REQUIRE(r.dimensionless.wall.size() == 2);
  CHECK(r.dimensionless.wall[0].normal == w.dimensionless.wall[0].normal);
  CHECK(r.dimensionless.sections[1].S == w.dimensionless.sections[1].S);
  CHECK(r.source_filling == "filling.h5");
  CHECK_THROWS_WITH(read_filling(p.string()), Catch::Contains("not a janssen-filling file"));
}
