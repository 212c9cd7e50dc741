#pragma once
// Contact force laws (paper eqs 1-3) as small evaluators: parameters + a pure evaluate function.
// Sign conventions: n unit normal from i toward j, t = (-ny, nx); v_t the tangential velocity of
// i's surface relative to j's at the contact point, (v_i,c - v_j,c) . t. Force on i is
// -Fn n + Ft t.
#include <cmath>

#include "janssen/md/material.hpp"
#include "janssen/md/options.hpp"

namespace janssen::md {

// Fn = k eps + nu deps/dt [N], deps/dt = (v_i,c - v_j,c) . n [m/s]. Optionally clamped at 0.
struct NormalLaw {
  double stiffness = 1.8e5;  // k [N/m]
  double damping = 40.0;     // nu [kg/s]
  bool clamp_attractive = false;

  double force(double overlap, double overlap_rate) const {
    const double f = stiffness * overlap + damping * overlap_rate;
    return (clamp_attractive && f < 0.0) ? 0.0 : f;
  }
};

// Cundall-Strack: xi += v_t dt; Ft = -kt xi - gamma v_t, |Ft| <= mu |Fn|.
// On slip (cap hit) with reset_to_cap: Ft = cap sign(trial), xi = -(Ft + gamma v_t) / kt.
// Particle pairs: gamma = 0 (paper); walls: gamma = Material::wall_tangential_damping.
struct TangentialLaw {
  double stiffness = 2.0 / 7.0 * 1.8e5;  // kt = alpha k [N/m]
  double damping = 0.0;                  // gamma [kg/s]
  double friction = 0.9;                 // mu
  TangentialSlip slip = TangentialSlip::reset_to_cap;

  // Updates the spring xi [m] in place and returns Ft [N].
  double force(double& xi, double tangential_velocity, double dt, double normal_force) const {
    xi += tangential_velocity * dt;
    const double trial = -stiffness * xi - damping * tangential_velocity;
    const double cap = friction * std::fabs(normal_force);
    if (std::fabs(trial) <= cap) return trial;
    const double ft = std::copysign(cap, trial);
    if (slip == TangentialSlip::reset_to_cap && stiffness > 0.0)
      xi = -(ft + damping * tangential_velocity) / stiffness;
    return ft;
  }
};

struct ContactLaws {
  NormalLaw normal;
  TangentialLaw pair_tangential;  // particle-particle
  TangentialLaw wall_tangential;  // particle-wall (with the viscous damper)
};

inline ContactLaws make_contact_laws(const Material& m, const Options& o) {
  ContactLaws L;
  L.normal = {m.normal_stiffness, m.normal_damping, o.clamp_attractive_normal_force};
  const double kt = m.tangential_ratio * m.normal_stiffness;
  L.pair_tangential = {kt, 0.0, m.friction, o.tangential_slip};
  L.wall_tangential = {kt, m.wall_tangential_damping, m.friction, o.tangential_slip};
  return L;
}

}  // namespace janssen::md
