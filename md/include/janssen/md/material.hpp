#pragma once
// Contact and body parameters of the paper's DEM model (section 2), SI units.
#include <string>

namespace janssen::md {

struct Material {
  double normal_stiffness = 1.8e5;       // k [N/m], Fn = k eps + nu d(eps)/dt
  double normal_damping = 40.0;          // nu [kg/s]
  double tangential_ratio = 2.0 / 7.0;   // alpha: tangential spring stiffness = alpha k
  double friction = 0.9;                 // mu, Coulomb cap |Ft| <= mu |Fn|
  double wall_tangential_damping = 40.0; // [kg/s] at walls and floor (paper gives no value)
  double mass = 0.01;                    // m [kg] per particle
  double gravity = 9.82;                 // g [m/s^2]

  // Throws std::invalid_argument naming the field, its value and the constraint.
  void validate() const;
};

}  // namespace janssen::md
