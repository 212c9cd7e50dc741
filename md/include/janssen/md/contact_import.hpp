#pragma once
// A restartable State from another code's settled packing: positions, velocities and the contact
// forces that code computed (e.g. LAMMPS' pair gran/hooke/history and fix wall/gran, whose laws are
// this engine's: Fn = k eps + nu deps/dt, Ft = -kt xi - gamma v_t capped at mu |Fn|).
// The normal force follows from the geometry and velocities, so only the tangential springs are
// unknown: for each contact the engine finds, xi = -(Ft_target - Ft_0) / kt, where Ft_target is the
// imported force along the engine's tangent t = (-ny, nx) and Ft_0 the engine's tangential force
// at xi = 0 (the damper, -gamma v_t). With these springs the engine's contact forces (the ones
// `janssen measure` uses) equal the imported ones up to round-off and the cap.
#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "janssen/md/material.hpp"
#include "janssen/md/options.hpp"
#include "janssen/md/system.hpp"
#include "janssen/md/walls.hpp"

namespace janssen::md {

// Force of a contact as the other code gives it: the total force on particle i [N].
struct ImportedPairForce {
  std::size_t i = 0, j = 0;  // particle indices (any order)
  Eigen::Vector2d force_on_i = Eigen::Vector2d::Zero();
};
struct ImportedWallForce {
  std::size_t i = 0;
  std::uint32_t wall = 0;  // wall id (silo_walls: silo_floor, silo_left_wall, silo_right_wall)
  Eigen::Vector2d force_on_particle = Eigen::Vector2d::Zero();
};

struct ContactImportReport {
  std::size_t matched_pairs = 0, matched_walls = 0;
  std::size_t engine_only = 0;    // contacts the engine finds that the import lacks (spring left 0)
  std::size_t imported_only = 0;  // imported contacts without an engine contact (force dropped)
  double dropped_force = 0;       // largest |F| among the imported_only contacts [N]
  double max_force_error = 0;     // max over matched contacts of |F_engine - F_imported| [N]
  double max_normal_error = 0;    // max over matched contacts of the normal-component difference [N]
};

struct ImportedState {
  State state;
  ContactImportReport report;
};

// `particles` must hold x, y, angle, vx, vy, omega, a, b, mass, inertia (fx, fy, torque are
// replaced by the engine's totals with gravity). Throws std::invalid_argument for an index out of
// range, a wall id not in `walls`, non-finite forces, or what System's constructor refuses.
ImportedState state_from_contact_forces(ShapeKind shape, const Particles& particles, const Material& material,
                                        Options engine, const std::vector<Wall>& walls,
                                        const std::vector<ImportedPairForce>& pairs,
                                        const std::vector<ImportedWallForce>& wall_forces);

}  // namespace janssen::md
