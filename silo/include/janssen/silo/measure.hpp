#pragma once
// Measurements on a (relaxed) silo filling, computed from plain data: particle centres and the
// contact forces of the final state. SI units: lengths m, forces N (2D: per unit thickness),
// stresses N/m, weight density N/m^2.
//
// Conventions
// - Silo walls at x = x_left and x = x_right, half-width R = (x_right - x_left)/2, floor at y = floor_y.
// - Wall contact: normal = compressive force the wall exerts on the particle (>= 0 for a pushing
//   wall); shear = vertical component of that force, positive when the wall holds the material up.
// - Vertical stress over the horizontal cross-section at height y (compressive positive):
//     sigma_v(y) = F_cut(y) / (2R),
//   F_cut(y) = sum over the "branch segments" crossing the line y of the vertical force the lower
//   side exerts on the upper side. A branch segment joins a particle centre p to one of its
//   contact points c and carries that contact's force f (on the particle): it contributes -f_y
//   when p_y < y < c_y and +f_y when c_y < y < p_y. Weight acts at the centres. In static
//   equilibrium F_cut(y) = W_above(y) - G_above(y) exactly (weights of the centres above y minus
//   wall shear at contact points above y).
// - Love-Weber slab average over y_lo <= y < y_hi (particles assigned by centre):
//     sigma_LW = -1/(2R h) sum_{p in slab} sum_{c of p} (c_y - p_y) f_y.
//   It equals the slab mean of sigma_v(y) up to the branch segments crossing the slab faces.
// - Top surface height H: the silo width is cut into columns of width 2 a_max (a_max the largest
//   particle extent from its centre); in each column the highest particle point (of the particles
//   whose centres lie in it) is taken; H is the mean over columns (empty columns count as floor_y).
// - Weight density gamma = W / (2R (H - floor_y)); packing fraction phi = N A_p / (2R (H - floor_y)).
// - Coordination number z = 2 N_pp / N (particle-particle contacts with a non-zero normal force);
//   z_with_walls also counts wall and floor contacts once per particle.
#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "janssen/md/system.hpp"

namespace janssen::silo {

enum class Boundary { left_wall = 0, right_wall = 1, floor = 2 };

// Force of a particle-particle contact: `force_on_i` acts on particle i at `point`; j feels -force_on_i.
struct PairContactForce {
  std::size_t i = 0, j = 0;
  Eigen::Vector2d point = Eigen::Vector2d::Zero();
  Eigen::Vector2d force_on_i = Eigen::Vector2d::Zero();
};

// Force of a wall or the floor on particle i at `point`.
struct WallContactForce {
  std::size_t i = 0;
  Boundary wall = Boundary::floor;
  Eigen::Vector2d point = Eigen::Vector2d::Zero();
  Eigen::Vector2d force_on_particle = Eigen::Vector2d::Zero();
};

// Everything the measurements need from the final state.
struct PileSnapshot {
  double x_left = 0, x_right = 0, floor_y = 0;
  double particle_mass = 0;   // [kg], all particles congruent
  double particle_area = 0;   // [m^2], pi a b
  double particle_extent = 0; // a_max: largest distance of the particle surface from its centre [m]
  double gravity = 0;         // [m/s^2]
  std::vector<Eigen::Vector2d> centre;
  std::vector<double> top;    // highest point (y) of each particle [m]
  std::vector<PairContactForce> pairs;
  std::vector<WallContactForce> walls;
  double kinetic_energy = 0;  // total (translational + rotational) [J]
  std::vector<Eigen::Vector2d> velocity;  // [m/s] per particle; empty: every particle at rest
};

// Throws std::invalid_argument, naming `function`, for an inconsistent snapshot (see measure()).
void validate_snapshot(const PileSnapshot& snapshot, const char* function);

// The snapshot of a System built on silo_walls(R): active contacts of the last force evaluation,
// particle tops from the ellipse support function. Throws std::invalid_argument if the walls are
// not the silo layout (floor id 0, left id 1, right id 2).
PileSnapshot make_snapshot(const md::System& system);

struct MeasureOptions {
  double section_spacing = 0.05;    // depth grid step of the cross-sections, in units of R (> 0)
  double love_weber_slab = 1.0;     // slab height of the Love-Weber cross-check, in units of R (> 0)
  // Throws std::invalid_argument naming the field, its value and the constraint.
  void validate() const;
};

struct WallContact {
  double height = 0;   // y of the contact point [m]
  double depth = 0;    // x = (H - height) / R
  Boundary wall = Boundary::left_wall;
  double normal = 0;   // [N]
  double shear = 0;    // [N], positive when the wall holds the material up
};

struct Section {
  double height = 0;   // y of the cut [m]
  double depth = 0;    // x = (H - y) / R
  double sigma_v = 0;  // [N/m]
};

struct LoveWeberSlab {
  double y_lo = 0, y_hi = 0;
  double depth_mid = 0;         // x of the slab centre
  double sigma_cut_mean = 0;    // slab mean of sigma_v(y) [N/m] (exact integral of the cut profile)
  double sigma_love_weber = 0;  // Love-Weber average [N/m]
  std::size_t particles = 0;
};

struct Measurement {
  double half_width = 0;          // R [m]
  double top_height = 0;          // H [m]
  double total_weight = 0;        // W = N m g [N]
  double gamma = 0;               // weight density [N/m^2]
  double packing_fraction = 0;
  double coordination_number = 0;
  double coordination_with_walls = 0;
  double wall_shear_left = 0, wall_shear_right = 0;  // [N], summed vertical wall forces
  double floor_load = 0;                              // [N], summed vertical floor force
  double balance_relative = 0;    // (shear_left + shear_right + floor - W) / W
  double kinetic_energy = 0;      // [J]
  std::size_t particles = 0;
  std::vector<WallContact> wall_contacts;   // left and right walls, ordered by height descending
  std::vector<Section> sections;            // depth grid x = dx, 2dx, ... while y > floor
  std::vector<LoveWeberSlab> slabs;         // full slabs of height love_weber_slab R from the top down
};

// Throws std::invalid_argument for an inconsistent snapshot (no particles, walls not ordered,
// non-positive mass/area/extent/gravity, index out of range, non-finite values).
Measurement measure(const PileSnapshot& snapshot, const MeasureOptions& options = {});

// sigma_v(y) of the cut definition above, at one height.
double cut_vertical_stress(const PileSnapshot& snapshot, double y);
// The top surface height H of the conventions above from plain arrays: centre abscissae x[k] and
// highest points top[k] [m]; columns of width >= 2 extent across [x_left, x_right].
double top_surface_height(const std::vector<double>& x, const std::vector<double>& top, double x_left,
                          double x_right, double extent, double floor_y);

// The dimensionless form of the estimation (docs/theory.md): x = depth / R, forces / (R^2 gamma),
// S = sigma_v / (R gamma).
struct DimensionlessWallContact {
  double x = 0;
  bool right = false;  // false: left wall
  double normal = 0, shear = 0;
};
struct DimensionlessSection {
  double x = 0, S = 0;
};
struct DimensionlessProfiles {
  double half_width = 0, gamma = 0;  // the scales used [m], [N/m^2]
  std::vector<DimensionlessWallContact> wall;
  std::vector<DimensionlessSection> sections;
};
DimensionlessProfiles dimensionless(const Measurement& m);

}  // namespace janssen::silo
