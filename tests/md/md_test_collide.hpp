#pragma once
// Test helper for janssen::md: a head-on collision of two particles or of one against a wall.
#include <cstdint>
#include <vector>

#include "janssen/md/system.hpp"

namespace md_test {

using namespace janssen::md;

struct Collision {
  double contact_time, restitution;
};

// Head-on collision along x: particle 0 at -d/2 moving +v0, particle 1 at +d/2 moving -v0
// (or one particle moving -v0 against the wall x = 0 when wall is set). No gravity.
inline Collision collide(ShapeKind shape, double a, double b, double angle, double reach, double v0, Material m,
                         Options o, bool wall) {
  m.gravity = 0;
  std::vector<Wall> walls;
  if (wall) walls.push_back(Wall{1.0, 0.0, 0.0});
  System sys(shape, m, o, walls);
  const double gap = 2e-4;
  if (wall) {
    sys.add_particle({reach + gap, 0, angle, -v0, 0, 0, a, b});
  } else {
    sys.add_particle({-reach - gap / 2, 0, angle, v0, 0, 0, a, b});
    sys.add_particle({reach + gap / 2, 0, angle, -v0, 0, 0, a, b});
  }
  const double rel0 = wall ? -v0 : -2 * v0;
  std::uint64_t touching_steps = 0;
  bool started = false;
  for (int s = 0; s < 100000; ++s) {
    sys.step(1);
    const bool touch = !sys.contacts().empty();
    if (touch) {
      started = true;
      ++touching_steps;
    } else if (started) {
      break;
    }
  }
  const Particles& p = sys.particles();
  const double rel1 = wall ? p.vx[0] : p.vx[1] - p.vx[0];
  return {static_cast<double>(touching_steps) * o.time_step, -rel1 / rel0};
}

}  // namespace md_test
