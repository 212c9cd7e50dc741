#pragma once
// The DEM engine: particles of one shape family, walls, contact records, integrator.
//
//   System sys(ShapeKind::ellipse, Material{}, Options{}, silo_walls(0.21));
//   auto [a, b] = semi_axes_for_aspect(2.25);
//   sys.add_particle({0.0, 0.5, 0.3, 0.0, 0.0, 0.0, a, b});
//   sys.step(1000);
//   for (const Contact& c : sys.contacts()) ...   // forces of the last evaluation
//
// Gravity acts along -y. Forces between particles and with walls follow contact_laws.hpp with the
// geometry of contact_geometry.hpp. Results are deterministic and independent of the thread count:
// per-pair forces are computed in parallel and each particle sums its contributions in a fixed
// order (pairs by partner index, then walls by id).
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "janssen/md/contact.hpp"
#include "janssen/md/material.hpp"
#include "janssen/md/options.hpp"
#include "janssen/md/particles.hpp"
#include "janssen/md/walls.hpp"

namespace janssen::md {

// Everything needed for an exact (bitwise) restart: particles with their last forces, contact
// records, time. contacts holds every pair record whose bounding circles (radius a) overlap
// (for disks: the touching pairs) and every touching particle-wall contact.
struct State {
  ShapeKind shape = ShapeKind::disk;
  Particles particles;
  std::vector<ContactHistory> contacts;
  double time = 0;          // [s]
  std::uint64_t steps = 0;  // steps taken
  // Sleeping flags (1 = asleep, see System::set_sleeping); empty = every particle awake. A sleeping
  // particle's velocities are zero and its fx, fy, torque are the reference force of the wake rule.
  std::vector<std::uint8_t> sleeping;
};

// Undamped contact time pi / omega of two congruent particles (semi-axes a >= b, mass m, inertia
// I = m (a^2 + b^2)/4) in their normal mode, omega^2 = k (2/m + 2 (a - b)^2 / I) [s]: the lever arm
// of the normal force about a centre is at most a - b, so ellipses rotate under it. Disks (a = b):
// pi sqrt(m / 2k) (values for the paper's shapes: docs/md.md, "Integration"). k is the stiffness of
// options.normal_law's bound (below); walton_braun: half a period at k1 plus half at k2.
double pair_contact_time(const Material& material, double a, double b, const Options& options = Options{});
// Velocity-Verlet stability limit of the stiffest contact mode of such particles [s]: the minimum of
// 2/w (sqrt(1 + z^2) - z), z = g / 2w, over the pair normal mode (w^2 = k/m_eff, g = nu/m_eff), the
// pair tangential mode (kt, pair tangential damper, lever <= a) and the same two against a wall
// (wall tangential damper). k, nu and kt by options.normal_law: linear k, nu, alpha k; hertz the
// tangent stiffness (3/2) k_h eps_max^(1/2), the Tsuji damping eta eps_max^(1/4) and alpha times
// that stiffness at eps_max = Material::hertz_max_overlap; walton_braun the unloading k2, no
// damping, alpha k1. The engine accepts dt up to Options::max_time_step_fraction times this
// (values for the paper's shapes: docs/md.md, "Integration").
double pair_stable_time_step(const Material& material, double a, double b, const Options& options = Options{});

// True when this CPU runs the AVX2 kernels that Options::wide_kernels selects (x86-64 with AVX2,
// checked at run time); otherwise every System uses the scalar kernels.
bool wide_kernels_supported();

class System {
 public:
  // Throws std::invalid_argument if material or options fail validate(), a wall normal is not a
  // unit vector, or options.time_step fails the stability check (see Options).
  System(ShapeKind shape, const Material& material, const Options& options, std::vector<Wall> walls = {});
  // Restart from a saved state (same checks; the state's shape is used).
  System(const State& state, const Material& material, const Options& options, std::vector<Wall> walls = {});
  ~System();
  System(System&&) noexcept;
  System& operator=(System&&) noexcept;
  System(const System&) = delete;
  System& operator=(const System&) = delete;

  ShapeKind shape() const;
  const Material& material() const;
  const Options& options() const;
  void set_options(const Options& options);  // validated and stability-checked like the constructor
  const std::vector<Wall>& walls() const;

  // Appends a particle; returns its index (indices never change). Its stored force is gravity
  // alone (-m g along y), so place it clear of others. Throws std::invalid_argument for
  // non-finite values, b <= 0, a < b, or a != b in a disk system.
  std::size_t add_particle(const ParticleSpec& spec);
  // Throws std::invalid_argument for i >= size(), non-finite values, or a sleeping particle.
  void set_velocity(std::size_t i, double vx, double vy, double omega);

  std::size_t size() const;
  const Particles& particles() const;

  // Advances n steps of options().time_step with options().integrator.
  void step(std::uint64_t n = 1);
  double time() const;
  std::uint64_t steps() const;

  double translational_kinetic_energy() const;  // sum m v^2 / 2 [J]
  double rotational_kinetic_energy() const;     // sum I omega^2 / 2 [J]
  double kinetic_energy() const;                // the sum of both [J]

  // Active contacts (overlap > 0) with the forces of the last force evaluation, particle pairs
  // (ordered by i, then j) followed by wall contacts (by particle, then wall id). After a restart
  // or add_particle, before the next step, they are evaluated from the current positions and
  // velocities without changing any contact record.
  std::vector<Contact> contacts() const;

  State state() const;

  // Shortest undamped pair contact time over the particles (pair_contact_time; the disk value
  // while empty) [s], and the largest dt accepted: max_time_step_fraction x the smallest
  // pair_stable_time_step over the particles.
  // add_particle and the State constructor refuse a particle whose contact time makes dt unstable.
  double contact_time() const;
  double max_stable_time_step() const;

  std::uint64_t neighbour_rebuilds() const;  // diagnostics: Verlet-list rebuilds so far

  // Sleeping particles (docs/md.md, "Sleeping particles"). A sleeping particle is not integrated:
  // x, y, angle stay put and vx = vy = omega = 0 (set_sleeping zeroes them). Pairs of two sleeping
  // particles are not evaluated: their records (spring, lambda) stay as they were and their force is
  // that of the frozen geometry at zero relative velocity (evaluated once, with dt = 0); the same
  // holds for a sleeping particle's wall contacts. A pair with one awake particle is evaluated every
  // step as usual, the sleeping partner entering with its frozen position and zero velocity, so the
  // awake particle feels the sleeping one as a fixed body. The per-step cost is that of the awake
  // particles and of the pairs touching them.
  // Wake rules (engine, every step, Options::wake_speed and wake_force_ratio, each off when 0): a
  // sleeping particle with an awake Verlet partner wakes when a touching awake partner moves at the
  // contact point faster than wake_speed, or when its net force F (pairs as above + gravity + frozen
  // walls) differs from its stored force F_ref (fx, fy, torque when it fell asleep) by
  // |F - F_ref| > wake_force_ratio m g or |tau - tau_ref| > wake_force_ratio m g a. A woken particle
  // restarts from rest with F as its stored force. set_sleeping(i, false) and wake_all() wake
  // without changing the stored force. set_sleeping throws std::invalid_argument for i >= size().
  void set_sleeping(std::size_t i, bool asleep);
  bool sleeping(std::size_t i) const;  // false for i >= size()
  const std::vector<std::uint8_t>& sleeping_flags() const;  // size() entries, 1 = asleep
  void wake_all();
  std::size_t sleeping_count() const;
  std::uint64_t engine_wakes() const;  // diagnostics: particles woken by the wake rule so far

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace janssen::md
