#pragma once
// The disk pair kernel of the linear law four pairs at a time (AVX2), private to janssen::md.
// Each lane does the IEEE operations of pair_kernel<DiskLinear> (force_kernels.hpp) in its order
// (no FMA: the function's target is AVX2 alone), so the records are the same bits as the scalar
// kernel's; docs/md.md, "Disk kernel".
#include <cstddef>
#include <cstdint>

#include "system_impl.hpp"

namespace janssen::md::detail {

// True when the CPU and the OS run AVX2 (checked once).
bool cpu_has_avx2();

// What the wide kernel reads and writes (System::Impl's arrays and the linear laws).
struct DiskPairArrays {
  const std::uint32_t *pair_i, *pair_j;
  const Row4 *pos, *vel;  // System::Impl::wide_pos, wide_vel
  double* spring;
  PairForce* force;
  ContactView* view;
  std::uint32_t* touch;
  double k, nu, kt;             // LinearNormalLaw stiffness, damping, tangential_stiffness
  bool clamp;                   // LinearNormalLaw clamp_attractive
  double gamma, mu;             // TangentialLaw damping, friction
  bool reset;                   // TangentialSlip::reset_to_cap
  double dt;
};

// The pairs active[0..count) (distinct), each as pair_kernel<DiskLinear>(k, dt, &spring[k], &hist[k],
// true), four at a time. Call only when cpu_has_avx2().
void disk_linear_pairs_avx2(const DiskPairArrays& d, const std::uint32_t* active, std::size_t count);

// Velocity Verlet's half-kicks and drift (any shape): what they read and write.
struct MoveArrays {
  double *x, *y, *angle, *vx, *vy, *omega;
  const double *fx, *fy, *torque, *mass, *inertia, *x_build, *y_build;
  Row4 *pos, *vel;  // System::Impl::wide_pos, wide_vel, or nullptr when not kept (not wide_disk_kernel)
  double dt, half;
};

// kick_drift's move on the particles q0 .. q0 + 4 n4 - 1, four at a time with the scalar code's
// operations; returns the largest of my_max and their squared drifts from the build positions.
// Call only when cpu_has_avx2().
double kick_drift_avx2(const MoveArrays& m, std::size_t q0, std::size_t n4, double my_max);

// forces_and_kick (any shape): the stored pair forces and gravity of particles q0 .. q0 + 4 n4 - 1
// summed four particles at a time in gather_pair_forces_padded's order into fx, fy, torque.
struct SumArrays {
  const PairForce* force;
  const std::uint32_t *slots, *rev_start, *rev_pair, *start;  // System::Impl's (gather_slots, kGatherSlots = 4)
  const double* mass;
  double gravity;
  double *fx, *fy, *torque;
};
void pair_sums_avx2(const SumArrays& s, std::size_t q0, std::size_t n4);

// detail::sin_cos_batch<8> (contact_geometry.hpp) compiled for AVX2: the same bits, four lanes a vector.
void sin_cos_batch8_avx2(const double* x, double* sin_x, double* cos_x);
// The shape matrices of eight ellipses out[l] = shape_matrix_from(a[l], b[l], sin 2t, cos 2t), t = angle[l],
// as kick_drift forms them (2 angle, sin_cos_batch<8>), compiled for AVX2.
void shape_matrices8_avx2(const double* angle, const double* a, const double* b, ShapeMatrix* out);

// Velocity Verlet's second half v += F dt/2m on particles q0 .. q0 + 4 n4 - 1 (MoveArrays'
// fx, fy, torque, mass, inertia, vx, vy, omega, vel and half).
void kick_avx2(const MoveArrays& m, std::size_t q0, std::size_t n4);

}  // namespace janssen::md::detail
