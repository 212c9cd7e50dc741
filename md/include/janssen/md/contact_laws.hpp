#pragma once
// Contact force laws as small evaluators: parameters + a pure evaluate function (docs/md.md,
// "Contact laws"). Sign conventions: n unit normal from i toward j, t = (-ny, nx); v_t the
// tangential velocity of i's surface relative to j's at the contact point, (v_i,c - v_j,c) . t.
// Force on i is -Fn n + Ft t.
//
// Normal laws (Options::normal_law), each with evaluate(eps, deps/dt, history) -> {Fn, kt}: the
// normal force and the tangential spring stiffness kt at this overlap. `history` is the per-contact
// state kept next to the tangential spring (Walton-Braun: the largest overlap; unused otherwise).
#include <cmath>

#include "janssen/md/material.hpp"
#include "janssen/md/options.hpp"

namespace janssen::md {

struct NormalForce {
  double fn;                 // Fn [N], > 0 repulsive
  double kt;                 // tangential spring stiffness at this overlap [N/m]
  double spring_scale = 1;   // hertz: factor on the tangential spring xi before this step's increment
};

// linear (the paper's eq 1): Fn = k eps + nu deps/dt [N], deps/dt = (v_i,c - v_j,c) . n [m/s];
// optionally clamped at 0. kt = alpha k, constant.
struct LinearNormalLaw {
  double stiffness = 1.8e5;  // k [N/m]
  double damping = 40.0;     // nu [kg/s]
  bool clamp_attractive = false;
  double tangential_stiffness = 2.0 / 7.0 * 1.8e5;  // kt = alpha k [N/m]

  double force(double overlap, double overlap_rate) const {
    const double f = stiffness * overlap + damping * overlap_rate;
    return (clamp_attractive && f < 0.0) ? 0.0 : f;
  }
  NormalForce evaluate(double overlap, double overlap_rate, double& /*history*/) const {
    return {force(overlap, overlap_rate), tangential_stiffness};
  }
};

// hertz: Fn = k_h eps^(3/2) + eta eps^(1/4) deps/dt (Tsuji, Tanaka & Ishida 1992), optionally
// clamped at 0. eta = a(e) sqrt(m_eff k_h) gives a restitution coefficient e independent of the
// impact speed (tsuji_damping_ratio). Mindlin-style tangential stiffness, growing with the overlap:
// kt = alpha dFn/deps = alpha (3/2) k_h eps^(1/2) (the plane simplification of k_t ~ sqrt(eps)).
// A spring Ft = -kt(eps) xi would do work as kt changes (energy 1/2 dkt xi^2 created on loading);
// instead, while the overlap grows the elastic force is held (xi scaled by kt_old / kt_new =
// (eps_old / eps)^(1/2)) and while it shrinks xi is held (the force falls with kt), so neither
// creates energy. history: the overlap of the last evaluation [m] (0 for a new contact).
struct HertzNormalLaw {
  double stiffness = 7.7e7;       // k_h [N/m^1.5]
  double damping = 0.0;           // eta [kg s^-1 m^-1/4]
  bool clamp_attractive = false;
  double tangential_ratio = 2.0 / 7.0;  // alpha

  NormalForce evaluate(double overlap, double overlap_rate, double& last_overlap) const {
    const double s = std::sqrt(overlap);  // eps^(1/2)
    const double f = stiffness * overlap * s + damping * std::sqrt(s) * overlap_rate;
    const double scale = (overlap > last_overlap && last_overlap > 0.0) ? std::sqrt(last_overlap) / s : 1.0;
    last_overlap = overlap;
    return {(clamp_attractive && f < 0.0) ? 0.0 : f, tangential_ratio * 1.5 * stiffness * s, scale};
  }
};

// walton_braun (Walton & Braun 1986): loading along k1 eps, unloading and reloading along
// k2 (eps - eps0), eps0 = (1 - k1/k2) eps_max the plastic overlap, eps_max the largest overlap of
// the contact (history, updated here):
//   Fn = max(0, min(k1 eps, k2 (eps - eps0))) = eps >= eps_max ? k1 eps : max(0, k2 eps - (k2 - k1) eps_max).
// Restitution sqrt(k1/k2) at any impact speed; no rate dependence. kt = alpha k1, constant.
struct WaltonBraunNormalLaw {
  double loading = 1.8e5;     // k1 [N/m]
  double unloading = 7.2e5;   // k2 >= k1 [N/m]
  double tangential_stiffness = 2.0 / 7.0 * 1.8e5;  // kt = alpha k1 [N/m]

  NormalForce evaluate(double overlap, double /*overlap_rate*/, double& max_overlap) const {
    if (overlap >= max_overlap) {
      max_overlap = overlap;
      return {loading * overlap, tangential_stiffness};
    }
    const double f = unloading * overlap - (unloading - loading) * max_overlap;
    return {f > 0.0 ? f : 0.0, tangential_stiffness};
  }
};

// Cundall-Strack: xi += v_t dt; Ft = -kt xi - gamma v_t, |Ft| <= mu |Fn|.
// On slip (cap hit) with reset_to_cap: Ft = cap sign(trial), xi = -(Ft + gamma v_t) / kt.
// Particle pairs: gamma = Material::pair_tangential_damping (paper: 0); walls: gamma =
// Material::wall_tangential_damping. kt from the normal law (NormalForce::kt).
struct TangentialLaw {
  double stiffness = 2.0 / 7.0 * 1.8e5;  // kt = alpha k [N/m] (the linear law's; force() without kt)
  double damping = 0.0;                  // gamma [kg/s]
  double friction = 0.9;                 // mu
  TangentialSlip slip = TangentialSlip::reset_to_cap;

  // Updates the spring xi [m] in place and returns Ft [N], with spring stiffness kt [N/m].
  double force(double& xi, double tangential_velocity, double dt, double normal_force, double kt) const {
    xi += tangential_velocity * dt;
    const double trial = -kt * xi - damping * tangential_velocity;
    const double cap = friction * std::fabs(normal_force);
    if (std::fabs(trial) <= cap) return trial;
    const double ft = std::copysign(cap, trial);
    if (slip == TangentialSlip::reset_to_cap && kt > 0.0) xi = -(ft + damping * tangential_velocity) / kt;
    return ft;
  }
  double force(double& xi, double tangential_velocity, double dt, double normal_force) const {
    return force(xi, tangential_velocity, dt, normal_force, stiffness);
  }
};

struct ContactLaws {
  NormalLaw normal_law = NormalLaw::linear;
  LinearNormalLaw linear;                     // pairs and walls
  HertzNormalLaw hertz_pair, hertz_wall;      // eta differs: m_eff = m/2 (pairs), m (walls)
  WaltonBraunNormalLaw walton_braun;          // pairs and walls
  TangentialLaw pair_tangential;  // particle-particle (friction mu, optional damper)
  TangentialLaw wall_tangential;  // particle-wall (friction mu_w, with the viscous damper)
};

// The Tsuji damping ratio a(e): with eta = a sqrt(m_eff k_h), a head-on impact of effective mass
// m_eff under HertzNormalLaw rebounds with the restitution coefficient e at every speed (the
// equation scales to x'' = -x^(3/2) - a x^(1/4) x', x(0) = 0, x'(0) = 1; e = -x'(exit)). Solved
// numerically (RK4 + TOMS 748). clamp: the force clamped at 0 (Options::clamp_attractive_normal_force).
// Throws std::invalid_argument unless 0 < e <= 1.
double tsuji_damping_ratio(double restitution, bool clamp = false);
// The restitution coefficient of that scaled impact for a damping ratio a >= 0 (0 when it does not
// leave the contact within tau = 1000).
double tsuji_restitution(double damping_ratio, bool clamp = false);

// The laws of a material and engine: kt = alpha k (linear), alpha (3/2) k_h eps^(1/2) (hertz),
// alpha k1 (walton_braun, k1 = normal_stiffness, k2 = k1 / restitution^2); friction mu between
// particles and mu_w (Material::wall_friction_coefficient) at walls.
ContactLaws make_contact_laws(const Material& m, const Options& o);

// The name of a normal law ("linear", "hertz", "walton_braun").
const char* normal_law_name(NormalLaw law);

}  // namespace janssen::md
