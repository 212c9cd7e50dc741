#pragma once
// Contact and body parameters of the paper's DEM model (section 2), SI units, and of the other
// normal laws (Options::normal_law; docs/md.md, "Contact laws").
#include <optional>
#include <string>

namespace janssen::md {

struct Material {
  double normal_stiffness = 1.8e5;       // k [N/m], Fn = k eps + nu d(eps)/dt (walton_braun: loading k1)
  double normal_damping = 40.0;          // nu [kg/s] (linear law)
  double tangential_ratio = 2.0 / 7.0;   // alpha: tangential spring stiffness = alpha x normal stiffness
  double friction = 0.9;                 // mu, Coulomb cap |Ft| <= mu |Fn| between particles
  std::optional<double> wall_friction;   // mu_w at walls and floor; empty: equal to friction
  double wall_tangential_damping = 40.0; // [kg/s] at walls and floor (paper gives no value)
  double pair_tangential_damping = 0.0;  // [kg/s] between particles (paper: none)
  double mass = 0.01;                    // m [kg] per particle
  double gravity = 9.82;                 // g [m/s^2]
  // hertz: Fn = k_h eps^(3/2) + Tsuji damping. The default k_h = k / sqrt(eps_ref) gives the linear
  // law's overlap eps_ref = 10 m g / k at a force of 10 m g (a contact carrying ten particles).
  double hertz_stiffness = 7.7e7;        // k_h [N/m^1.5]
  // Largest overlap expected under the hertz law [m]: the stability bound takes the stiffness
  // (3/2) k_h eps_max^(1/2) there. Default: a 0.45 m/s head-on pair impact (docs/md.md, "Integration").
  double hertz_max_overlap = 5e-5;
  // Restitution coefficient e of a head-on impact: hertz (Tsuji damping), walton_braun
  // (unloading stiffness k2 = k1 / e^2). The linear law's follows from k and nu instead.
  double restitution = 0.5;

  double wall_friction_coefficient() const { return wall_friction ? *wall_friction : friction; }

  // Throws std::invalid_argument naming the field, its value and the constraint.
  void validate() const;
};

}  // namespace janssen::md
