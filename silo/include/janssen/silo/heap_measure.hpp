#pragma once
// Measurements of an open heap (a pile on the floor, far from the side walls) from a PileSnapshot.
// SI units (2D: per unit thickness).
//
// - Surface profile: the floor is cut into columns of width 2 a_max (a_max = particle_extent) from
//   the release point; the height of a column is the highest particle point whose centre lies in it
//   (0 above the floor when empty).
// - Base: from the release point outwards, the run of occupied columns on each side; its outer edges
//   X_left < 0 < X_right (particles beyond an empty column, e.g. one that rolled away, are outside
//   the heap); half base width L = (X_right - X_left) / 2.
// - Angle of repose: on each flank, the least-squares line through the column heights with
//   0.2 L <= |X| <= 0.8 L (away from the rounded apex and the toe), angle = atan |slope|.
// - Base pressure: p(X) = floor normal force per length in bins of bin_width L centred on the
//   release point, normalised by the mean pressure under the heap p_mean = (floor normal load) / (2L).
// - Weight density gamma = W / (area under the surface profile); height H = the highest column.
#include <cstddef>
#include <vector>

#include "janssen/silo/measure.hpp"
#include "janssen/silo/stress_field.hpp"

namespace janssen::silo {

struct HeapOptions {
  double release_x = 0;     // [m] x of the release point
  double bin_width = 0.1;   // base pressure bins, units of L (> 0)
  void validate() const;    // std::invalid_argument naming the field
};

struct FloorForce {
  double X = 0;       // contact point x - release_x [m]
  double normal = 0;  // [N], upward force of the floor
  double shear = 0;   // [N], horizontal force of the floor on the particle (+ towards +x)
};
struct PressureBin {
  double X = 0;          // bin centre / L
  double pressure = 0;   // p / p_mean
  std::size_t contacts = 0;
};
struct SurfacePoint {
  double X = 0;       // column centre - release_x [m]
  double height = 0;  // [m] above the floor
};

struct HeapMeasurement {
  std::size_t particles = 0;
  double total_weight = 0;       // W [N]
  double floor_normal = 0;       // sum of floor normal forces [N]
  double balance_relative = 0;   // (floor_normal - W) / W
  std::size_t side_wall_contacts = 0;  // contacts with the side walls (0 for a heap)
  std::size_t outside_particles = 0;   // particles whose centre is outside the base [X_left, X_right]
  double base_left = 0, base_right = 0;  // X_left, X_right [m] from the release point
  double half_base_width = 0;    // L [m]
  double height = 0;             // H [m]
  double gamma = 0;              // [N/m^2]
  double mean_pressure = 0;      // p_mean [N/m]
  double angle_left = 0, angle_right = 0, angle_of_repose = 0;  // [degrees]; the mean of both flanks
  std::vector<FloorForce> floor;         // every floor contact, in snapshot order
  std::vector<PressureBin> pressure;     // bins covering [X_left, X_right]
  std::vector<SurfacePoint> surface;     // every column between the walls
};

// Throws std::invalid_argument for an inconsistent snapshot (as measure()) or a heap too small to
// measure (fewer than 3 occupied columns on a flank).
HeapMeasurement measure_heap(const PileSnapshot& snapshot, const HeapOptions& options = {});

// The heap grid of `janssen measure --stress-field`: L = the half base width, columns from the base's
// left to its right edge at about grid_spacing L (X = (x - release_x) / L), rows at depths
// x = k grid_spacing below the heap's height (y = H - x L > floor_y), stress scale L gamma.
StressFieldProfile heap_stress_field(const PileSnapshot& snapshot, const HeapMeasurement& heap, double release_x,
                                     const CgOptions& options, double grid_spacing);

}  // namespace janssen::silo
