#pragma once
// Test helpers for janssen::md: a small pile dropped from a jittered lattice and left to settle,
// and a shaken box of ellipses.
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

// Half-width [m] of shaken_box's silo, for restarting it from its State.
constexpr double shaken_box_half_width = 0.06;

// 60 ellipses of aspect 3 thrown from add_lattice (seed 11, velocities up to 0.5 m/s) into a silo of
// half-width shaken_box_half_width: a busy box (many collisions, rebuilds) for the determinism tests.
inline janssen::md::System shaken_box(const janssen::md::Options& options) {
  const auto [a, b] = janssen::md::semi_axes_for_aspect(3.0);
  janssen::md::System sys(janssen::md::ShapeKind::ellipse, janssen::md::Material{}, options,
                          janssen::md::silo_walls(shaken_box_half_width));
  add_lattice(sys, 60, shaken_box_half_width, a, b, 11u, 0.5);
  return sys;
}

}  // namespace md_test
