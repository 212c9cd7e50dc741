#pragma once
// Engine settings: integrator, time step, threads, neighbour search and the selectable readings of
// the paper's contact model. Every default is documented in docs/md.md.
#include <cstdint>

namespace janssen::md {

enum class Integrator : std::uint8_t {
  velocity_verlet,   // default: v += F dt/2m; x += v dt; F(x, v); v += F dt/2m
  symplectic_euler,  // F(x, v); v += F dt/m; x += v dt
  explicit_euler     // the paper's: F(x, v); x += v dt; v += F dt/m
};

// Cundall-Strack tangential spring when |Ft| would exceed mu |Fn|.
enum class TangentialSlip : std::uint8_t {
  reset_to_cap,  // default: spring rescaled so that the force equals the cap (sliding)
  no_reset       // literal eq 3: force capped, spring keeps integrating
};

// Direction and point of application of the ellipse-ellipse normal force.
enum class EllipseForce : std::uint8_t {
  contact_normal,    // default: along the Perram-Wertheim normal at the PW contact point (torques)
  line_of_centres    // literal: along the line joining the centres (no normal torque)
};

// Normal contact force law (contact_laws.hpp; docs/md.md, "Contact laws").
enum class NormalLaw : std::uint8_t {
  linear,       // default, the paper's: Fn = k eps + nu deps/dt
  hertz,        // Fn = k_h eps^(3/2) + Tsuji damping (constant restitution), kt ~ eps^(1/2)
  walton_braun  // hysteretic: loading k1 eps, unloading k2 (eps - eps0), restitution sqrt(k1/k2)
};

struct Options {
  double time_step = 1e-5;               // dt [s]
  Integrator integrator = Integrator::velocity_verlet;
  int threads = 1;                       // OpenMP threads for the force loop (>= 1)
  // Threads actually used by a step() call: min(threads, max(1, awake / min_awake_per_thread)),
  // awake = particles not asleep when the call starts; 0 = always `threads` (each step passes 4-5
  // barriers: docs/md.md, "Neighbours, threads, determinism"). Results do not depend on it.
  std::size_t min_awake_per_thread = 256;
  double neighbour_skin = 0.002;         // Verlet-list skin [m]; rebuild when a particle moved skin/2
  // Stability check: refuse dt > max_time_step_fraction * pair_stable_time_step (system.hpp), the
  // Verlet limit of the stiffest damped contact mode (the bounds per shape: docs/md.md, "Integration").
  double max_time_step_fraction = 0.49;
  bool allow_unstable_time_step = false; // true: skip the check (e.g. the paper's dt = 1e-4 phase)
  NormalLaw normal_law = NormalLaw::linear;
  TangentialSlip tangential_slip = TangentialSlip::reset_to_cap;
  EllipseForce ellipse_force = EllipseForce::contact_normal;
  // Normal force Fn = k eps + nu deps/dt may turn attractive while separating (the paper's law).
  bool clamp_attractive_normal_force = false;  // true: Fn = max(Fn, 0)
  int pw_max_iterations = 60;            // Perram-Wertheim maximiser (Newton + bisection)
  // Perram-Wertheim converged when the Newton step delta on lambda is below this; the result is
  // finished on the quadratic model, so lambda, the normal and the contact point are off by
  // O(delta^2) ~ 1e-12 and F by O(delta^3). A warm-started pair needs one evaluation per step.
  double pw_tolerance = 1e-6;
  // Wake rules of sleeping particles (System::set_sleeping), each off when 0; irrelevant while no
  // particle sleeps. A sleeper wakes when an awake particle touching it moves at the contact point
  // faster than wake_speed [m/s] (an impact), or when its net force has changed by more than
  // wake_force_ratio m g (torque: wake_force_ratio m g a) since it fell asleep (a changed load).
  // Why both, and the time steps they suit: docs/md.md, "Sleeping particles".
  double wake_speed = 0.05;
  double wake_force_ratio = 0.2;
  // AVX2 where the CPU has it (checked at run time, wide_kernels_supported()): the pair loops of disks
  // and of ellipses with the linear law, and for every shape and law the per-particle sums, velocity
  // Verlet's half-kicks and the drift, four at a time; false: always the scalar kernels. The same bits
  // either way (docs/md.md, "Disk kernel" and "Ellipse kernel").
  bool wide_kernels = true;

  // Throws std::invalid_argument naming the field, its value and the constraint.
  void validate() const;
};

}  // namespace janssen::md
