#pragma once
// Test helpers for janssen::md: a Philox uniform stream and a jittered lattice bed.
#include <Random123/philox.h>
#include <Random123/uniform.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "janssen/md/system.hpp"

namespace md_test {

// Uniform doubles in (0, 1] from Philox4x32 keyed by (seed, stream id); counter = draw index.
class Uniform {
 public:
  Uniform(std::uint32_t seed, std::uint32_t stream) : key_{{seed, stream}} {}
  double operator()() {
    r123::Philox4x32::ctr_type c = {{static_cast<std::uint32_t>(n_), static_cast<std::uint32_t>(n_ >> 32), 0, 0}};
    ++n_;
    const auto r = gen_(c, key_);
    const std::uint64_t bits = (static_cast<std::uint64_t>(r[1]) << 32) | r[0];
    return r123::u01<double>(bits);
  }
  double in(double lo, double hi) { return lo + (hi - lo) * (*this)(); }

 private:
  r123::Philox4x32 gen_;
  r123::Philox4x32::key_type key_;
  std::uint64_t n_ = 0;
};

// n particles of semi-axes (a, b) on a jittered lattice of pitch 2a + gap inside |x| < R - a,
// rows from y = a + gap upward; random angles (ellipses) and velocities in [-v, v].
inline void add_lattice(janssen::md::System& sys, std::size_t n, double half_width, double a, double b,
                        std::uint32_t seed, double v = 0.05) {
  Uniform jitter(seed, 0x4D440001u), vel(seed, 0x4D440002u);
  const double gap = 0.2 * b, pitch = 2 * a + gap;
  const int per_row = static_cast<int>(std::floor((2 * (half_width - a) - gap) / pitch)) + 1;
  for (std::size_t k = 0; k < n; ++k) {
    const int row = static_cast<int>(k / per_row), col = static_cast<int>(k % per_row);
    janssen::md::ParticleSpec s;
    s.x = -half_width + a + gap + col * pitch + jitter.in(-0.2, 0.2) * gap;
    s.y = a + gap + row * pitch + jitter.in(-0.2, 0.2) * gap;
    s.angle = (a != b) ? jitter.in(0, M_PI) : 0.0;
    s.vx = vel.in(-v, v);
    s.vy = vel.in(-v, v);
    s.a = a;
    s.b = b;
    sys.add_particle(s);
  }
}

// Bitwise equality of two arrays, and of the dynamic arrays of two particle sets (positions,
// velocities, forces).
inline bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  // empty vectors may hold no storage (data() null): memcmp must not see them
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}
inline bool identical(const janssen::md::Particles& p, const janssen::md::Particles& q) {
  return same_bits(p.x, q.x) && same_bits(p.y, q.y) && same_bits(p.angle, q.angle) && same_bits(p.vx, q.vx) &&
         same_bits(p.vy, q.vy) && same_bits(p.omega, q.omega) && same_bits(p.fx, q.fx) && same_bits(p.fy, q.fy) &&
         same_bits(p.torque, q.torque);
}

}  // namespace md_test
