#pragma once
// Contact records as seen by users (measurement, restart).
#include <cstdint>

namespace janssen::md {

enum class ContactKind : std::uint8_t { particle_particle, particle_wall };

// One active contact (overlap > 0) after the last force evaluation.
// particle_particle: i < j particle indices. particle_wall: i particle, j wall id.
// Normal (nx, ny): unit vector from i toward j (toward the wall for walls). Tangent t = (-ny, nx).
// Force on i from j: (fx, fy) = -normal_force * n + tangential_force * t; on j the opposite.
struct Contact {
  ContactKind kind = ContactKind::particle_particle;
  std::uint32_t i = 0, j = 0;
  double nx = 0, ny = 0;            // unit contact normal
  double cx = 0, cy = 0;            // contact point [m] (torque arm origin)
  double overlap = 0;               // eps [m] > 0
  double normal_force = 0;          // Fn of the normal law (linear: k eps + nu deps/dt) [N], > 0 repulsive
  double tangential_force = 0;      // component of the force on i along t [N], |.| <= mu |Fn|
  double fx = 0, fy = 0;            // total force on i [N]
  double tangential_displacement = 0;  // Cundall-Strack spring xi [m] along t, after this step
  double lambda = 0.5;              // Perram-Wertheim maximiser (disks and walls: 0.5)
  double overlap_history = 0;       // the normal law's record [m]: walton_braun eps_max, hertz the last overlap; linear 0
};

// What an exact restart needs of a contact besides the particles: the spring, the last lambda and
// the normal law's history.
struct ContactHistory {
  ContactKind kind = ContactKind::particle_particle;
  std::uint32_t i = 0, j = 0;       // as in Contact
  double tangential_displacement = 0;  // xi [m]
  double lambda = 0.5;
  double overlap_history = 0;       // as in Contact
};

}  // namespace janssen::md
