// The force loop over the pairs, and contacts(): the contact forces of the last evaluation.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "disk_kernel_wide.hpp"
#include "ellipse_kernel_wide.hpp"
#include "force_kernels.hpp"

namespace janssen::md {

// The ellipse pair past the cheap rejections (out of line, see JANSSEN_MD_NOINLINE).
template <class S>
void System::Impl::ellipse_pair_past_rejection(std::size_t k, double dt, double* spring_k, double* hist_k,
                                               bool write_records, double rx, double ry, double d2, double l0,
                                               const PwMatrix& G0) {
  const std::uint32_t i = pair_i[k], j = pair_j[k];
  ContactGeometry g;
  g = ellipse_ellipse_contact_past_rejection(
      p.x[i], p.y[i], shape_m[i], shape_m[j], rx, ry, d2, l0, G0,
      options.ellipse_force == EllipseForce::line_of_centres, options.pw_max_iterations, options.pw_tolerance);
  if (write_records) lambda[k] = g.lambda;
  if (!g.touching) {
    clear_pair<S>(k, spring_k, hist_k);
    return;
  }
  pair_force_from<S>(k, i, j, g, dt, spring_k, hist_k);
}

// Every active pair (one with an awake particle), shared among the threads of the enclosing
// parallel region; each pair writes its own records only.
template <class S>
void System::Impl::pair_forces(double dt) {
  const std::ptrdiff_t np = static_cast<std::ptrdiff_t>(active.size());
  if constexpr (std::is_same_v<S, detail::DiskLinear>) {
    if (wide_disk_kernel) {
      // Blocks of B pairs, four at a time: each pair writes its own records only, so neither the
      // split nor the order changes a bit.
      const detail::DiskPairArrays d{pair_i.data(), pair_j.data(), wide_pos.data(), wide_vel.data(), spring.data(), pair_force.data(),
                                     pair_view.data(), pair_touch.data(), laws.linear.stiffness,
                                     laws.linear.damping, laws.linear.tangential_stiffness,
                                     laws.linear.clamp_attractive, laws.pair_tangential.damping,
                                     laws.pair_tangential.friction,
                                     laws.pair_tangential.slip == TangentialSlip::reset_to_cap, dt};
      constexpr std::ptrdiff_t B = 64;  // pairs per call
      const std::ptrdiff_t nb = (np + B - 1) / B;
#pragma omp for schedule(static)
      for (std::ptrdiff_t b = 0; b < nb; ++b)
        detail::disk_linear_pairs_avx2(d, &active[static_cast<std::size_t>(b * B)],
                                       static_cast<std::size_t>(std::min(B, np - b * B)));
      return;
    }
  }
  if constexpr (std::is_same_v<S, detail::EllipseLinear>) {
    if (wide_ellipse_kernel) {
      // Blocks of kEllipseBlock pairs, each pair writing its own records only (as above).
      const detail::EllipsePairArrays e{pair_i.data(), pair_j.data(), p.x.data(), p.y.data(), p.a.data(),
                                        p.vx.data(), p.vy.data(), p.omega.data(), shape_m.data(), lambda.data(),
                                        spring.data(), pair_force.data(), pair_view.data(), pair_touch.data(),
                                        laws.linear.stiffness, laws.linear.damping, laws.linear.tangential_stiffness,
                                        laws.linear.clamp_attractive, laws.pair_tangential.damping,
                                        laws.pair_tangential.friction,
                                        laws.pair_tangential.slip == TangentialSlip::reset_to_cap, dt,
                                        options.ellipse_force == EllipseForce::line_of_centres,
                                        options.pw_max_iterations, options.pw_tolerance};
      constexpr std::ptrdiff_t B = static_cast<std::ptrdiff_t>(detail::kEllipseBlock);
      const std::ptrdiff_t nb = (np + B - 1) / B;
#pragma omp for schedule(static)
      for (std::ptrdiff_t b = 0; b < nb; ++b)
        detail::ellipse_linear_pairs_avx2(e, &active[static_cast<std::size_t>(b * B)],
                                          static_cast<std::size_t>(std::min(B, np - b * B)));
      return;
    }
  }
#pragma omp for schedule(static)
  for (std::ptrdiff_t kk = 0; kk < np; ++kk) {
    const std::size_t k = active[static_cast<std::size_t>(kk)];
    pair_kernel<S>(k, dt, &spring[k], &hist[k], true);
  }
}

// Evaluate at the current state on copies of the springs: no record changes.
template <class S>
void System::Impl::evaluate_views() {
  const std::size_t n = p.size(), nw = walls.size();
  if (!neighbours_valid) rebuild();
  std::vector<double> springs = spring, hists = hist, wsprings = wall_spring, whists = wall_hist, lambdas = lambda;
  for (std::size_t k = 0; k < pair_i.size(); ++k) pair_kernel<S>(k, 0.0, &springs[k], &hists[k], false);
  for (std::size_t q = 0; q < n; ++q) {
    double fx, fy, t;
    particle_forces<S>(q, 0.0, nw ? &wsprings[q * nw] : nullptr, nw ? &whists[q * nw] : nullptr, fx, fy, t);
  }
  lambda = lambdas;
  view_fresh = true;
}

#define JANSSEN_MD_INSTANTIATE(K) template void System::Impl::pair_forces<K>(double);
JANSSEN_MD_FOR_EACH_KERNEL(JANSSEN_MD_INSTANTIATE)
#undef JANSSEN_MD_INSTANTIATE
#define JANSSEN_MD_INSTANTIATE(K)                                                                             \
  template void System::Impl::ellipse_pair_past_rejection<K>(std::size_t, double, double*, double*, bool, double, \
                                                             double, double, double, const PwMatrix&);
JANSSEN_MD_FOR_EACH_KERNEL(JANSSEN_MD_INSTANTIATE)
#undef JANSSEN_MD_INSTANTIATE

std::vector<Contact> System::contacts() const {
  Impl& m = *impl_;
  const std::size_t n = m.p.size(), nw = m.walls.size();
  if (!m.view_fresh) m.with_kernel([&m](auto k) { m.evaluate_views<decltype(k)>(); });
  std::vector<Contact> out;
  auto emit = [&](ContactKind kind, std::uint32_t i, std::uint32_t j, const Impl::ContactView& v, double xi,
                  double lam, double eps_max) {
    Contact c;
    c.kind = kind;
    c.i = i;
    c.j = j;
    c.nx = v.nx;
    c.ny = v.ny;
    c.cx = v.cx;
    c.cy = v.cy;
    c.overlap = v.overlap;
    c.normal_force = v.fn;
    c.tangential_force = v.ft;
    c.fx = -v.fn * v.nx - v.ft * v.ny;
    c.fy = -v.fn * v.ny + v.ft * v.nx;
    c.tangential_displacement = xi;
    c.lambda = lam;
    c.overlap_history = eps_max;
    out.push_back(c);
  };
  for (std::size_t k = 0; k < m.pair_i.size(); ++k)
    if (m.pair_touch[k])
      emit(ContactKind::particle_particle, m.pair_i[k], m.pair_j[k], m.pair_view[k], m.spring[k],
           m.shape == ShapeKind::ellipse ? m.lambda[k] : 0.5, m.hist[k]);
  for (std::size_t q = 0; q < n; ++q)
    for (std::size_t w = 0; w < nw; ++w)
      if (m.wall_touch[q * nw + w])
        emit(ContactKind::particle_wall, static_cast<std::uint32_t>(q), static_cast<std::uint32_t>(w),
             m.wall_view[q * nw + w], m.wall_spring[q * nw + w], 0.5, m.wall_hist[q * nw + w]);
  return out;
}

}  // namespace janssen::md
