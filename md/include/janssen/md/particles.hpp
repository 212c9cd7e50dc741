#pragma once
// Particle storage (structure of arrays) and particle shapes.
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace janssen::md {

// Shape family of a System, fixed at construction. The force kernels are templates on the shape,
// so a disk system never runs ellipse code.
enum class ShapeKind : std::uint8_t { disk, ellipse };

// Semi-axes (a, b), a >= b, of an ellipse of aspect ratio e = a/b and area pi a b = pi * ab_product.
// Paper: ab = 1 cm^2 -> a = sqrt(1e-4 e), b = sqrt(1e-4 / e) [m]. Throws std::invalid_argument for
// e < 1 or ab_product <= 0 (or non-finite).
std::pair<double, double> semi_axes_for_aspect(double aspect, double ab_product = 1e-4);

// One particle to add. angle [rad] is the direction of the major semi-axis a from +x.
struct ParticleSpec {
  double x = 0, y = 0, angle = 0;  // [m], [m], [rad]
  double vx = 0, vy = 0, omega = 0;  // [m/s], [m/s], [rad/s]
  double a = 0.01, b = 0.01;       // semi-axes [m], a >= b > 0 (disk: a == b = radius)
};

// Structure of arrays. mass from Material::mass, inertia = m (a^2 + b^2) / 4.
// fx, fy, torque: total force [N] and torque [N m] (gravity included) of the last force
// evaluation; part of the dynamic state (velocity Verlet's first half-kick uses them).
struct Particles {
  std::vector<double> x, y, angle;
  std::vector<double> vx, vy, omega;
  std::vector<double> a, b;
  std::vector<double> mass, inertia;
  std::vector<double> fx, fy, torque;

  std::size_t size() const { return x.size(); }
};

}  // namespace janssen::md
