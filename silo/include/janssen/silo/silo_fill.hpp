#pragma once
// The paper's drip filling of a flat-bottomed silo (section 2.1): particles are released one at a
// time from the centre of the silo a little above the current top particle, with a small random
// velocity and spin; the next is released when a trigger on the kinetic energy fires. The fill runs
// at a larger time step; after the last drop the state is restarted at a smaller time step and
// relaxed until the kinetic energy falls below a final threshold.
//
// Random numbers: Philox4x64 keyed by (seed, streams::silo_drop), counter = drop index, so a drop's
// release state does not depend on the thread count or on a checkpoint/resume.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "janssen/md/material.hpp"
#include "janssen/md/options.hpp"
#include "janssen/md/random_streams.hpp"
#include "janssen/md/system.hpp"

namespace janssen::silo {

// When the next particle is released (all energies translational + rotational).
enum class DropTrigger : std::uint8_t {
  mean_kinetic_energy,  // default, the paper's: KE / N < ke_per_particle (fires ever earlier as N grows)
  max_kinetic_energy,   // max over particles of KE_i < ke_max (does not weaken with N; a rocking
                        // top particle can hold it above ke_max, then max_drop_interval releases)
  last_particle_at_rest // KE of the particle released last < ke_max
};

// Where a particle is released.
enum class ReleaseMode : std::uint8_t {
  point = 0,  // the paper's drip: x = 0 (plus the jitter)
  rain = 1    // x uniform in [-release_span/2, release_span/2] (plus the jitter)
};

struct SiloFillOptions {
  // Silo and particles.
  double half_width = 0.2;         // R [m] (paper Table 1: 2R = 40 cm for e = 1)
  double aspect = 1.0;             // e = a/b >= 1
  double ab_product = 1e-4;        // a b [m^2] (paper: 1 cm^2)
  std::uint64_t particles = 2601;  // N to drop (>= 1); with target_height an upper bound
  // Fill to a height: when > 0, the drip stops once the top surface H (measure.hpp: the mean over
  // columns of width 2a of the highest particle point) reaches target_height R, checked whenever the
  // trigger would release the next particle.
  double target_height = 0.0;      // H/R, >= 0 (0: off)
  std::uint64_t seed = 1;          // Philox key

  // Release: centre at x = 0 (plus a uniform jitter in [-release_jitter, release_jitter] a), height
  // y = (highest particle point, or the floor y = 0 when empty) + release_gap * a.
  double release_gap = 2.0;        // in units of a (> 1: clear of the pile)
  double release_jitter = 0.0;     // in units of a, >= 0
  double release_speed = 0.05;     // velocity components uniform in [-v, v] [m/s], >= 0
  double release_spin = 5.0;       // spin uniform in [-w, w] [rad/s], >= 0
  bool random_orientation = true;  // ellipses: angle uniform in [0, pi) (else 0)
  ReleaseMode release_mode = ReleaseMode::point;
  double release_span = 0.0;       // [m] rain: width of the release interval, >= 0, <= 2R / K - 2a
  // Sources K: each release puts K particles at once, one per lane of width 2R / K, at the lane
  // centres x_k = -R + (k + 1/2) 2R / K (plus the jitter and, in rain mode, the span); particle k at
  // y = (highest point of the particles within 2a of its x, or the floor) + release_gap a. With K = 1
  // the paper's drip (the height from the highest particle point of the silo). For wide silos: the
  // number of releases, so the simulated time, falls by K.
  std::uint64_t release_sources = 1;  // >= 1

  // Trigger for the next drop, checked every check_interval seconds of simulated time.
  DropTrigger trigger = DropTrigger::mean_kinetic_energy;
  double ke_per_particle = 1e-7;   // [J] for mean_kinetic_energy
  double ke_max = 1e-6;            // [J] for max_kinetic_energy and last_particle_at_rest
  double check_interval = 1e-3;    // [s] of simulated time between trigger checks (> 0)
  double min_drop_interval = 0.0;  // [s] no drop earlier than this after the previous one (>= 0)
  double max_drop_interval = 1.0;  // [s] drop anyway after this (counted in FillProgress::timeouts)

  // Time steps: fill_time_step while dropping, relax_time_step for the final relaxation (paper 1e-4
  // then 1e-5 s; the engine refuses dt above its stability bound unless allow_unstable_time_step).
  double fill_time_step = 4e-5;    // [s]; stable up to e = 2.25 (limit 4.92e-5 s; disks 7.44e-5 s)
  double relax_time_step = 1e-5;   // [s]
  bool allow_unstable_time_step = false;
  bool keep_velocities_at_restart = true;  // false: the paper's restart, velocities set to zero

  // Relaxation: run at relax_time_step until, at relax_quiet_checks consecutive checks (every
  // check_interval), KE / N < relax_ke_per_particle, max KE_i < relax_ke_max and the mean net
  // force (contacts + gravity) (1/N) sum |F_i| < relax_force_ratio m g; at least relax_min_time, at
  // most relax_max_time. A KE test alone can fire at the turning point of a rocking particle (no
  // tangential damping between particles); the force test is static equilibrium itself, and it
  // bounds the balance residual |walls + floor - W| / W by relax_force_ratio.
  double relax_ke_per_particle = 1e-9;  // [J]
  double relax_ke_max = 1e-8;           // [J]
  double relax_force_ratio = 5e-4;      // mean |F_i| / (m g), > 0
  // Quench: at every relaxation check, zero the velocity and spin of each particle whose power
  // F_i . v_i + tau_i omega_i is negative (moving against its net force, i.e. past a turning point):
  // it removes the undamped rocking mode of an ellipse pile (docs/md.md, "Known behaviour").
  bool relax_quench = true;
  std::uint64_t relax_quiet_checks = 10;  // consecutive checks, >= 1
  double relax_min_time = 0.01;         // [s]
  double relax_max_time = 10.0;         // [s]; exceeded: FillProgress::relaxed = false (not an error)

  // Sleeping (System::set_sleeping; docs/md.md "Sleeping particles"). While dropping, at every
  // check, an awake particle falls asleep when its centre lies more than sleep_depth a below the top
  // (the highest particle point), its kinetic energy is below sleep_ke and (unless 0) its net force
  // below sleep_force_ratio m g. The engine wakes sleepers that are struck (Options::wake_speed,
  // wake_force_ratio). Every particle is woken when the relaxation starts, so the final state is
  // relaxed as a whole. The rule uses the current state only, so a resumed filling sleeps the same
  // particles.
  bool sleep = false;
  double sleep_depth = 10.0;         // in units of a, > 0
  double sleep_ke = 1e-7;            // [J], > 0 (a speed of 4.5e-3 m/s for m = 10 g)
  double sleep_force_ratio = 0.2;    // |F_i| / (m g), >= 0; 0: no force test

  // Engine.
  int threads = 1;

  // Throws std::invalid_argument naming the field, its value and the constraint.
  void validate() const;
};

enum class FillPhase : std::uint8_t { dropping = 0, relaxing = 1, done = 2 };

// Why the drip stopped.
enum class DripStop : std::uint8_t {
  not_yet = 0,       // still dropping
  count = 1,         // SiloFillOptions::particles released
  target_height = 2  // the top surface reached SiloFillOptions::target_height R
};

// What the fill loop reports (to the progress callback) and keeps in checkpoints.
struct FillProgress {
  FillPhase phase = FillPhase::dropping;
  std::uint64_t dropped = 0;        // particles released so far
  std::uint64_t timeouts = 0;       // drops forced by max_drop_interval
  std::uint64_t steps = 0;          // engine steps so far (both phases)
  double time = 0;                  // simulated time [s]
  double last_drop_time = 0;        // simulated time of the last release [s]
  double relax_start_time = 0;      // simulated time the relaxation began [s]
  double kinetic_energy = 0;        // total at the last check [J]
  double max_particle_kinetic_energy = 0;  // [J]
  double max_force_ratio = 0;       // max_i |F_i| / (m g) at the last check
  double mean_force_ratio = 0;      // (1/N) sum_i |F_i| / (m g) at the last check
  std::uint64_t quiet_checks = 0;   // consecutive relaxation checks meeting every threshold
  std::uint64_t quenches = 0;       // particle velocities zeroed by the relaxation quench
  std::uint64_t sleeping = 0;       // particles asleep after the last check (0 once relaxing)
  std::uint64_t slept = 0;          // particles put to sleep so far (a particle may sleep many times)
  bool relaxed = false;             // relaxation reached its thresholds
  DripStop drip_stop = DripStop::not_yet;
  double stop_surface_height = 0;   // top surface H when the drip stopped [m]
};

// The fill loop. It steps the engine in chunks of check_interval, evaluates the trigger after each
// chunk, releases the next particle or switches phase, then calls the progress callback; a
// checkpoint taken in the callback (state() + progress()) resumes bit-identically for the same
// thread count.
class SiloFill {
 public:
  // Empty silo (walls silo_walls(half_width)). `engine` supplies the integrator and the readings of
  // the model; its time_step and threads are replaced by the fill's. Throws std::invalid_argument
  // from the validate() of each argument or the engine's time-step check.
  SiloFill(const SiloFillOptions& options, const md::Material& material, const md::Options& engine);
  // Resumes from a checkpoint (state and progress as returned by state() and progress()).
  SiloFill(const SiloFillOptions& options, const md::Material& material, const md::Options& engine, const md::State& state,
           const FillProgress& progress);
  ~SiloFill();
  SiloFill(SiloFill&&) noexcept;
  SiloFill& operator=(SiloFill&&) noexcept;

  // Runs until the filling is done, or until on_check returns false (the loop then returns at a
  // check boundary and can be continued by calling run again). Returns true when done.
  bool run(const std::function<bool(const FillProgress&)>& on_check = {});

  const FillProgress& progress() const;
  const md::System& system() const;
  md::State state() const;
  const SiloFillOptions& options() const;
  // Semi-axes (a, b) of the particles [m].
  double a() const;
  double b() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Highest point of an ellipse (a, b) at angle theta above its centre: sqrt(a^2 sin^2 + b^2 cos^2).
double ellipse_half_height(double a, double b, double angle);

}  // namespace janssen::silo
