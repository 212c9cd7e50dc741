#pragma once
// The ellipse pair kernel of the linear law with AVX2, private to janssen::md. Each lane does the
// IEEE operations of pair_kernel<EllipseLinear> (force_kernels.hpp, contact_geometry.hpp) in their
// order (no FMA: the functions' target is AVX2 alone), so the records are the same bits as the
// scalar kernel's; docs/md.md, "Ellipse kernel".
#include <cstddef>
#include <cstdint>

#include "system_impl.hpp"

namespace janssen::md::detail {

// What the wide ellipse kernel reads and writes (System::Impl's arrays, the linear laws, Options).
struct EllipsePairArrays {
  const std::uint32_t *pair_i, *pair_j;
  const double *x, *y, *a, *vx, *vy, *omega;
  const ShapeMatrix* shape;  // System::Impl::shape_m
  double* lambda;
  double* spring;
  PairForce* force;
  ContactView* view;
  std::uint32_t* touch;
  double k, nu, kt;  // LinearNormalLaw stiffness, damping, tangential_stiffness
  bool clamp;        // LinearNormalLaw clamp_attractive
  double gamma, mu;  // TangentialLaw damping, friction
  bool reset;        // TangentialSlip::reset_to_cap
  double dt;
  bool line_of_centres;  // Options::ellipse_force == EllipseForce::line_of_centres
  int max_iterations;    // Options::pw_max_iterations
  double tolerance;      // Options::pw_tolerance
};

// Pairs per call of ellipse_linear_pairs_avx2 at most.
constexpr std::size_t kEllipseBlock = 64;

// The pairs active[0..count) (distinct, count <= kEllipseBlock), each as
// pair_kernel<EllipseLinear>(k, dt, &spring[k], &hist[k], true). Pass 1, four pairs a vector: the
// bounding circles and f(l_stored) >= 1, the records of the rejected pairs, the survivors' inputs
// compacted; pass 2, four survivors a vector: the Perram-Wertheim maximiser (lanes that stop are
// masked), the finish and the linear law. Call only when cpu_has_avx2().
void ellipse_linear_pairs_avx2(const EllipsePairArrays& e, const std::uint32_t* active, std::size_t count);

}  // namespace janssen::md::detail
