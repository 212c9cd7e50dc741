// md_benchmark: throughput of the janssen::md engine on a settled bed, in particle-steps per second.
//   md_benchmark --shape disk|ellipse --aspect E --particles N --steps S --threads T
// Builds a jittered lattice bed in a flat-bottomed silo (width from the paper's Table 1 for the
// aspect ratio, else 0.40 m), settles it (not timed: 1 s at dt = 4e-5, then dt = 1e-5 until the
// kinetic energy per particle is below 1e-9 J or 5e4 steps), then times S steps at dt = 1e-5.
// The last line is `particle_steps_per_second: <value>`.
// --bed FILE: load the settled bed from FILE if it exists (no settling), else settle and save it
// there, so two builds can be timed on the same bed (raw binary State in this program's own format).
// The line before the last is the same rate by process CPU time (cpu_particle_steps_per_second),
// before it `state_hash:`, a hash of the final state's bits. --scalar-kernels: the scalar kernels only.
#include <CLI/CLI.hpp>
#include <Random123/philox.h>
#include <Random123/uniform.hpp>

#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "janssen/md/random_streams.hpp"
#include "janssen/md/system.hpp"

namespace md = janssen::md;

namespace {

double philox_uniform(std::uint32_t seed, std::uint32_t stream, std::uint64_t index) {
  r123::Philox4x32 gen;
  r123::Philox4x32::ctr_type c = {{static_cast<std::uint32_t>(index), static_cast<std::uint32_t>(index >> 32), 0, 0}};
  r123::Philox4x32::key_type k = {{seed, stream}};
  const auto r = gen(c, k);
  return r123::u01<double>((static_cast<std::uint64_t>(r[1]) << 32) | r[0]);
}

// Paper Table 1: silo width 2R [m] by aspect ratio.
double table1_width(double e) {
  const double table[][2] = {{1.00, 0.40}, {1.04, 0.408}, {1.21, 0.396}, {2.25, 0.42}, {3.00, 0.4157}, {4.00, 0.40}};
  for (const auto& row : table)
    if (std::fabs(row[0] - e) < 1e-9) return row[1];
  return 0.40;
}

// Raw little-endian dump of a State: the same program on the same machine reads it back.
constexpr std::uint64_t bed_magic = 0x4A4D444245443031ull;  // "JMDBED01"

template <class T>
void put(std::ofstream& f, const T& v) { f.write(reinterpret_cast<const char*>(&v), sizeof v); }
template <class T>
void get(std::ifstream& f, T& v) { f.read(reinterpret_cast<char*>(&v), sizeof v); }

std::vector<std::vector<double>*> arrays(md::Particles& p) {
  return {&p.x, &p.y, &p.angle, &p.vx, &p.vy, &p.omega, &p.a, &p.b, &p.mass, &p.inertia, &p.fx, &p.fy, &p.torque};
}

void save_bed(const std::string& path, md::State s) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  put(f, bed_magic);
  put(f, s.shape);
  put(f, s.time);
  put(f, s.steps);
  const std::uint64_t n = s.particles.size(), nc = s.contacts.size();
  put(f, n);
  for (auto* v : arrays(s.particles)) f.write(reinterpret_cast<const char*>(v->data()), std::streamsize(8 * n));
  put(f, nc);
  for (const auto& c : s.contacts) put(f, c);
  if (!f) throw std::runtime_error("cannot write bed file " + path);
}

bool load_bed(const std::string& path, md::State& s) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return false;
  std::uint64_t magic = 0, n = 0, nc = 0;
  get(f, magic);
  if (magic != bed_magic) throw std::runtime_error("bed file " + path + ": not a md_benchmark bed");
  get(f, s.shape);
  get(f, s.time);
  get(f, s.steps);
  get(f, n);
  for (auto* v : arrays(s.particles)) {
    v->resize(n);
    f.read(reinterpret_cast<char*>(v->data()), std::streamsize(8 * n));
  }
  get(f, nc);
  s.contacts.resize(nc);
  for (auto& c : s.contacts) get(f, c);
  if (!f) throw std::runtime_error("bed file " + path + ": truncated");
  return true;
}

// FNV-1a (64 bit) over the bits of the final particle arrays and contacts: two runs on the same bed
// print the same hash if their results are bitwise the same (e.g. --scalar-kernels against the default).
std::uint64_t state_hash(const md::System& sys) {
  std::uint64_t h = 1469598103934665603ull;
  const auto add = [&h](const void* data, std::size_t bytes) {
    const auto* c = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < bytes; ++i) h = (h ^ c[i]) * 1099511628211ull;
  };
  md::State s = sys.state();
  for (auto* v : arrays(s.particles)) add(v->data(), 8 * v->size());
  for (const md::Contact& c : sys.contacts()) {
    const double f[] = {c.nx, c.ny, c.cx, c.cy, c.overlap, c.normal_force, c.tangential_force, c.fx, c.fy,
                        c.tangential_displacement, c.lambda, c.overlap_history};
    const std::uint32_t ij[] = {static_cast<std::uint32_t>(c.kind), c.i, c.j};
    add(ij, sizeof ij);
    add(f, sizeof f);
  }
  return h;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"janssen::md throughput on a settled bed (particle-steps per second)"};
  std::string shape = "disk";
  double aspect = 0;  // 0: 1 for disks, 2.25 for ellipses
  std::size_t particles = 2601;
  std::uint64_t steps = 20000;
  int threads = 1;
  std::uint32_t seed = 4928459u;
  app.add_option("--shape", shape, "disk or ellipse")->check(CLI::IsMember({"disk", "ellipse"}));
  app.add_option("--aspect", aspect, "aspect ratio a/b >= 1 (ab = 1 cm^2); default 1 (disk) or 2.25 (ellipse)");
  app.add_option("--particles", particles, "number of particles")->check(CLI::Range(std::size_t{1}, std::size_t{10000000}));
  app.add_option("--steps", steps, "timed steps at dt = 1e-5 s")->check(CLI::PositiveNumber);
  app.add_option("--threads", threads, "OpenMP threads")->check(CLI::Range(1, 1024));
  app.add_option("--seed", seed, "seed of the bed's Philox streams");
  std::string law = "linear";
  app.add_option("--normal-law", law, "normal contact law (settling and timed steps): linear, hertz or walton_braun")
      ->check(CLI::IsMember({"linear", "hertz", "walton_braun"}));
  bool scalar_kernels = false;
  app.add_flag("--scalar-kernels", scalar_kernels, "the scalar kernels only, no AVX2 path (Options::wide_kernels = false)");
  std::string bed;
  app.add_option("--bed", bed, "settled-bed file: loaded if it exists (no settling), else written after settling");
  CLI11_PARSE(app, argc, argv);
  try {
    const md::ShapeKind kind = shape == "disk" ? md::ShapeKind::disk : md::ShapeKind::ellipse;
    if (aspect == 0) aspect = kind == md::ShapeKind::disk ? 1.0 : 2.25;
    if (kind == md::ShapeKind::disk && aspect != 1.0) throw std::invalid_argument("--aspect must be 1 for --shape disk");
    const auto [a, b] = md::semi_axes_for_aspect(aspect);
    const double width = table1_width(aspect), R = width / 2;

    md::Options o;
    o.threads = threads;
    o.wide_kernels = !scalar_kernels;
    o.normal_law = law == "hertz" ? md::NormalLaw::hertz : law == "walton_braun" ? md::NormalLaw::walton_braun : md::NormalLaw::linear;
    std::printf("shape: %s\naspect: %.17g\nparticles: %zu\nsilo_width_m: %.17g\nthreads: %d\nnormal_law: %s\n", shape.c_str(),
                aspect, particles, width, threads, law.c_str());
    md::State bed_state;
    const bool loaded = !bed.empty() && load_bed(bed, bed_state);
    if (loaded && (bed_state.shape != kind || bed_state.particles.size() != particles))
      throw std::invalid_argument("--bed " + bed + " holds another shape or particle count");
    auto build_and_settle = [&]() {
      o.time_step = 4e-5;  // below the e = 2.25 ellipse limit 4.21e-5 s (docs/md.md)
      md::System sys(kind, md::Material{}, o, md::silo_walls(R));
      // Jittered lattice of pitch 2a + 0.2 b, random angles and velocities in [-0.05, 0.05] m/s.
      const double gap = 0.2 * b, pitch = 2 * a + gap;
      const std::size_t per_row = static_cast<std::size_t>(std::floor((width - 2 * a - gap) / pitch)) + 1;
      for (std::size_t k = 0; k < particles; ++k) {
        md::ParticleSpec s;
        const double u1 = philox_uniform(seed, md::streams::benchmark_bed_jitter, 3 * k);
        const double u2 = philox_uniform(seed, md::streams::benchmark_bed_jitter, 3 * k + 1);
        const double u3 = philox_uniform(seed, md::streams::benchmark_bed_jitter, 3 * k + 2);
        s.x = -R + a + gap + static_cast<double>(k % per_row) * pitch + 0.4 * gap * (u1 - 0.5);
        s.y = a + gap + static_cast<double>(k / per_row) * pitch + 0.4 * gap * (u2 - 0.5);
        s.angle = kind == md::ShapeKind::ellipse ? M_PI * u3 : 0.0;
        s.vx = 0.1 * (philox_uniform(seed, md::streams::benchmark_bed_velocity, 2 * k) - 0.5);
        s.vy = 0.1 * (philox_uniform(seed, md::streams::benchmark_bed_velocity, 2 * k + 1) - 0.5);
        s.a = a;
        s.b = b;
        sys.add_particle(s);
      }
      const auto t0 = std::chrono::steady_clock::now();
      sys.step(25000);  // 1 s at dt = 4e-5
      o.time_step = 1e-5;
      sys.set_options(o);
      std::uint64_t relax = 0;
      while (relax < 50000 && sys.kinetic_energy() > 1e-9 * static_cast<double>(particles)) {
        sys.step(1000);
        relax += 1000;
      }
      const auto t1 = std::chrono::steady_clock::now();
      std::printf("settle_wall_seconds: %.3f\nsettle_relax_steps: %llu\n",
                  std::chrono::duration<double>(t1 - t0).count(), static_cast<unsigned long long>(relax));
      if (!bed.empty()) save_bed(bed, sys.state());
      return sys;
    };
    o.time_step = 1e-5;
    md::System sys = loaded ? md::System(bed_state, md::Material{}, o, md::silo_walls(R)) : build_and_settle();
    std::printf("bed_loaded: %s\nsettled_ke_per_particle_J: %.3e\n", loaded ? "yes" : "no",
                sys.kinetic_energy() / static_cast<double>(particles));
    const std::uint64_t rebuilds0 = sys.neighbour_rebuilds();
    std::timespec c2, c3;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c2);
    const auto t2 = std::chrono::steady_clock::now();
    sys.step(steps);
    const auto t3 = std::chrono::steady_clock::now();
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c3);
    const double secs = std::chrono::duration<double>(t3 - t2).count();
    const double cpu = static_cast<double>(c3.tv_sec - c2.tv_sec) + 1e-9 * static_cast<double>(c3.tv_nsec - c2.tv_nsec);
    // CPU seconds of all threads; on a loaded machine wall time overstates the cost.
    std::printf("timed_cpu_seconds: %.6f\n", cpu);
    std::printf("timed_steps: %llu\ntimed_seconds: %.6f\nneighbour_rebuilds: %llu\ncontacts: %zu\n"
                "ke_per_particle_J: %.3e\n",
                static_cast<unsigned long long>(steps), secs,
                static_cast<unsigned long long>(sys.neighbour_rebuilds() - rebuilds0), sys.contacts().size(),
                sys.kinetic_energy() / static_cast<double>(particles));
    std::printf("state_hash: %016llx\n", static_cast<unsigned long long>(state_hash(sys)));
    std::printf("cpu_particle_steps_per_second: %.6e\n", static_cast<double>(particles) * static_cast<double>(steps) / cpu);
    std::printf("particle_steps_per_second: %.6e\n", static_cast<double>(particles) * static_cast<double>(steps) / secs);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "md_benchmark: %s\n", e.what());
    return 1;
  }
  return 0;
}
