#pragma once
// Coarse-grained continuum fields of a static snapshot (Goldhirsch 2010, Granular Matter 12:239;
// Weinhart, Thornton, Luding, Bokhove 2012, Granular Matter 14:289 for the walls). Computed from the
// plain PileSnapshot of measure.hpp; SI units (2D: per unit thickness): density kg/m^2, stress N/m.
//
// With a kernel phi (unit integral over the plane):
//   density   rho(r)      = sum_i m phi(r - p_i)
//   momentum  P(r)        = sum_i m v_i phi(r - p_i),  V = P / rho
//   contact   sc_ab(r)    = - sum_branches f_a b_b int_0^1 phi(r - p + s b) ... see below
//   kinetic   sk_ab(r)    = sum_i m v'_a v'_b phi(r - p_i) = sum_i m v_a v_b phi - P_a P_b / rho
// Compressive stresses are positive (the sign of S in measure.hpp). Every contact is split into
// branches from a particle centre p to the contact point c (b = c - p) carrying the force f on that
// particle; a pair contact gives two branches (f and -f), a wall or floor contact one (so boundary
// stresses close, Weinhart et al. 2012):
//   sc_ab(r) = - sum_branches f_a b_b int_0^1 phi(r - p - s b) ds.
// Then d_b sc_ab = sum_i F_i,a phi(r - p_i) - sum_wall contacts f_a phi(r - c): in static equilibrium
// (F_i = -m g_vec) the balance d_b s_ab = rho g_a (g_vec = (0, -g)) holds away from the walls.
// The line integrals are exact (closed forms, erf for the Gaussian, polynomials and asinh for Lucy).
//
// Kernels, w the standard deviation per coordinate of the uncut Gaussian (Lucy: the same second
// moment; the cut Gaussian's is 0.949 w^2):
//   gaussian: exp(-r^2 / 2w^2) / (2 pi w^2 (1 - e^{-9/2})) for r < 3w (cut at 3w, renormalised)
//   lucy:     5 / (pi c^2) (1 + 3 r/c)(1 - r/c)^3 for r < c, c = w sqrt(56/5) = 3.347 w
// Boundaries (reflect = true, the default): the method of images at the side walls x = x_left,
// x_right and the floor y = floor_y (and their corners): every branch and particle within a support
// radius of a boundary is also counted mirrored (positions and forces reflected). Inside the walls
// this keeps the mass and the width integral of the stress: the kernel weight that would fall
// outside the silo is folded back in. Evaluation points must then lie inside (x_left <= x <= x_right,
// y >= floor_y). reflect = false: the plain kernel sums (fields leak outside the walls).
//
// Cost: O((branches + particles) x points within a support radius), with the points binned in cells
// of one support radius; results do not depend on threads (serial, fixed order).
#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "janssen/silo/measure.hpp"

namespace janssen::silo {

enum class CgKernel { gaussian = 0, lucy = 1 };

struct CgOptions {
  CgKernel kernel = CgKernel::gaussian;
  double width = 0.02;  // w [m] > 0: standard deviation of the kernel per coordinate
  bool reflect = true;  // images at the side walls and the floor
  // Throws std::invalid_argument naming the field, its value and the constraint.
  void validate() const;
};

// Support radius of the kernel [m]: 3w (gaussian), sqrt(56/5) w (lucy).
double kernel_support(const CgOptions& options);
// phi(d) for a displacement d [1/m^2].
double kernel_value(const CgOptions& options, const Eigen::Vector2d& d);
// int_0^1 phi(d - s b) ds (exact) [1/m^2].
double kernel_line_integral(const CgOptions& options, const Eigen::Vector2d& d, const Eigen::Vector2d& b);
// The vertical marginal int phi(u, v) du [1/m] (exact).
double kernel_marginal(const CgOptions& options, double v);

struct CgSample {
  double density = 0;                                     // rho [kg/m^2]
  Eigen::Vector2d momentum = Eigen::Vector2d::Zero();     // P [kg/(m s)]
  Eigen::Matrix2d contact = Eigen::Matrix2d::Zero();      // sc_ab [N/m], not symmetrised
  Eigen::Matrix2d kinetic = Eigen::Matrix2d::Zero();      // sk_ab [N/m] (0 where rho = 0)
  Eigen::Matrix2d stress() const { return contact + kinetic; }
};

// Fields at arbitrary points. Throws std::invalid_argument for invalid options, an inconsistent
// snapshot (as measure()), a non-finite point, or (reflect) a point outside the walls.
std::vector<CgSample> coarse_grain(const PileSnapshot& snapshot, const CgOptions& options,
                                   const std::vector<Eigen::Vector2d>& points);

// A regular grid: nodes (x0 + j dx, y0 + k dy), j < nx, k < ny; samples[k * nx + j].
struct CgGrid {
  double x0 = 0, dx = 0, y0 = 0, dy = 0;
  std::size_t nx = 0, ny = 0;
  std::vector<CgSample> samples;
  const CgSample& at(std::size_t j, std::size_t k) const { return samples[k * nx + j]; }
};
CgGrid coarse_grain_grid(const PileSnapshot& snapshot, const CgOptions& options, double x0, double dx,
                         std::size_t nx, double y0, double dy, std::size_t ny);

// A grid field with the scales of its dimensionless form, as `janssen measure` stores it
// (profiles.h5 /stress_field, docs/hdf5.md): X = (x - origin_x) / L, depth = (top_height - y) / L,
// stresses / stress_scale.
struct StressFieldProfile {
  CgOptions options;
  double length_scale = 0;   // L [m]: R of the silo (a heap: its half base width)
  double stress_scale = 0;   // L gamma [N/m]
  double origin_x = 0;       // [m]
  double top_height = 0;     // [m]
  CgGrid grid;               // SI
};

// The silo grid of `janssen measure --stress-field`: columns X = -1 + j (2/n) across the walls,
// n = max(2, round(2 / grid_spacing)); rows at depths x = k grid_spacing (k = 0, 1, ...) below
// top_height H while y = H - x R > floor_y; L = R, stress scale R gamma. Throws std::invalid_argument
// for grid_spacing or gamma not finite and > 0 (and as coarse_grain).
StressFieldProfile silo_stress_field(const PileSnapshot& snapshot, double top_height, double gamma,
                                     const CgOptions& options, double grid_spacing);

// Principal stresses of the symmetric part of s: s1 >= s2, and the angle of the s1 direction from
// the x axis in (-pi/2, pi/2].
struct PrincipalStresses {
  double major = 0, minor = 0, angle = 0;
};
PrincipalStresses principal_stresses(const Eigen::Matrix2d& s);

}  // namespace janssen::silo
