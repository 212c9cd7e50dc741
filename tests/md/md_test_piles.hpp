#pragma once
// Test helper for janssen::md: a small pile dropped from a jittered lattice and left to settle.
#include <algorithm>
#include <cstddef>
#include <cstdint>

#include "janssen/md/system.hpp"
#include "janssen/md/walls.hpp"
#include "md_test_util.hpp"

namespace md_test {

// n particles of semi-axes (a, b) from add_lattice in a silo of half-width half_width, stepped
// until settled: the largest kinetic energy sampled every 100 steps over 0.05 s (5000 steps of the
// default 1e-5 s) is below 1e-12 J per particle, or 60 such windows (3 s) have passed. Ellipse piles
// can keep a slow, barely damped rocking mode for seconds (no tangential damping between
// particles); the seeds the tests use settle within about 1 s.
inline janssen::md::System settled_pile(janssen::md::ShapeKind shape, double a, double b, std::size_t n,
                                        double half_width, std::uint32_t seed,
                                        const janssen::md::Options& options = janssen::md::Options{}) {
  janssen::md::System sys(shape, janssen::md::Material{}, options, janssen::md::silo_walls(half_width));
  add_lattice(sys, n, half_width, a, b, seed);
  for (int window = 0; window < 60; ++window) {
    double worst = 0;
    for (int k = 0; k < 50; ++k) {
      sys.step(100);
      worst = std::max(worst, sys.kinetic_energy());
    }
    if (worst < 1e-12 * static_cast<double>(n)) break;
  }
  return sys;
}

}  // namespace md_test
