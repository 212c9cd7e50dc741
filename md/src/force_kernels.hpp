#pragma once
// The force loop's kernels, private to janssen::md: one pair, the sum over one particle's pairs
// and walls in the canonical order, and the stored (frozen) force of a sleeper. Inline so that the
// loops of forces.cpp, activity.cpp and integrate.cpp compile them in place.
#include <cmath>

#include "system_impl.hpp"

namespace janssen::md {

// One pair of the force loop. Ellipses: the bounding-circle and f(l_stored) >= 1 rejections are
// inlined into the loop; pairs past them go to the out-of-line ellipse_pair_past_rejection.
template <class S>
inline void System::Impl::pair_kernel(std::size_t k, double dt, double* spring_k, double* hist_k, bool write_records) {
  const std::uint32_t i = pair_i[k], j = pair_j[k];
  if constexpr (S::is_ellipse) {
    const double rx = p.x[j] - p.x[i], ry = p.y[j] - p.y[i], rs = p.a[i] + p.a[j];
    const double d2 = rx * rx + ry * ry;
    if (!(d2 < rs * rs) || d2 == 0.0) {
      if (write_records && !(d2 < rs * rs)) lambda[k] = 0.5;  // bounding circles apart
      clear_pair<S>(k, spring_k, hist_k);
      return;
    }
    const double lambda0 = lambda[k], l0 = (lambda0 > 0.0 && lambda0 < 1.0) ? lambda0 : 0.5;
    const PwMatrix G0 = pw_matrix(rx, ry, shape_m[i], shape_m[j], l0);
    if (pw_separated(G0, l0)) {  // the record keeps its lambda
      clear_pair<S>(k, spring_k, hist_k);
      return;
    }
    ellipse_pair_past_rejection<S>(k, dt, spring_k, hist_k, write_records, rx, ry, d2, l0, G0);
  } else {
    ContactGeometry g;  // assigned, not initialised: GCC then keeps the fields in registers
    g = disk_disk_contact(p.x[i], p.y[i], p.a[i], p.x[j], p.y[j], p.a[j]);
    if (!g.touching) {
      clear_pair<S>(k, spring_k, hist_k);
      return;
    }
    pair_force_from<S>(k, i, j, g, dt, spring_k, hist_k);
  }
}

template <class S>
inline void System::Impl::clear_pair(std::size_t k, double* spring_k, double* hist_k) {
  *spring_k = 0.0;
  if constexpr (S::has_history) *hist_k = 0.0;
  pair_force[k] = PairForce{0, 0, 0, 0};
  pair_touch[k] = 0;
}

// Force of a touching pair from its geometry; v_c is the velocity of i's surface relative to j's
// at the contact point c.
template <class S>
inline void System::Impl::pair_force_from(std::size_t k, std::uint32_t i, std::uint32_t j, const ContactGeometry& g,
                                          double dt, double* spring_k, double* hist_k) {
  const double rix = g.cx - p.x[i], riy = g.cy - p.y[i];
  const double rjx = g.cx - p.x[j], rjy = g.cy - p.y[j];
  const double dvx = (p.vx[i] - p.omega[i] * riy) - (p.vx[j] - p.omega[j] * rjy);
  const double dvy = (p.vy[i] + p.omega[i] * rix) - (p.vy[j] + p.omega[j] * rjx);
  const double vn = dvx * g.nx + dvy * g.ny;
  const double vt = -dvx * g.ny + dvy * g.nx;
  double unused = 0.0;
  const NormalForce nf = pair_normal<S>().evaluate(g.overlap, vn, S::has_history ? *hist_k : unused);
  if constexpr (S::law == NormalLaw::hertz) *spring_k *= nf.spring_scale;
  const double fn = nf.fn;
  const double ft = laws.pair_tangential.force(*spring_k, vt, dt, fn, nf.kt);
  const double fx = -fn * g.nx - ft * g.ny, fy = -fn * g.ny + ft * g.nx;
  pair_force[k] = PairForce{fx, fy, rix * fy - riy * fx, -(rjx * fy - rjy * fx)};
  pair_view[k] = ContactView{g.nx, g.ny, g.cx, g.cy, g.overlap, fn, ft};
  pair_touch[k] = 1;
}

// Stored pair forces on q plus gravity, the first part of the canonical order: pairs with
// partners below q (ascending), pairs with partners above q (ascending), then -m g along y.
inline void System::Impl::gather_pair_forces(std::size_t q, double& fx_out, double& fy_out, double& t_out) const {
  double fx = 0, fy = 0, t = 0;
  for (std::uint32_t r = rev_start[q]; r < rev_start[q + 1]; ++r) {
    const PairForce& f = pair_force[rev_pair[r]];
    fx -= f.fx;
    fy -= f.fy;
    t += f.tj;
  }
  for (std::uint32_t k = start[q]; k < start[q + 1]; ++k) {
    const PairForce& f = pair_force[k];
    fx += f.fx;
    fy += f.fy;
    t += f.ti;
  }
  fy -= p.mass[q] * material.gravity;
  fx_out = fx;
  fy_out = fy;
  t_out = t;
}

// gather_pair_forces, the same bits: the slots of gather_slots first (padded), then any further pairs.
inline void System::Impl::gather_pair_forces_padded(std::size_t q, double& fx_out, double& fy_out,
                                                    double& t_out) const {
  double fx = 0, fy = 0, t = 0;
  const std::uint32_t* slot = &gather_slots[q * 2 * kGatherSlots];
  for (std::uint32_t s = 0; s < kGatherSlots; ++s) {
    const PairForce& f = pair_force[slot[s]];
    fx -= f.fx;
    fy -= f.fy;
    t += f.tj;
  }
  for (std::uint32_t r = rev_start[q] + kGatherSlots; r < rev_start[q + 1]; ++r) {
    const PairForce& f = pair_force[rev_pair[r]];
    fx -= f.fx;
    fy -= f.fy;
    t += f.tj;
  }
  for (std::uint32_t s = 0; s < kGatherSlots; ++s) {
    const PairForce& f = pair_force[slot[kGatherSlots + s]];
    fx += f.fx;
    fy += f.fy;
    t += f.ti;
  }
  for (std::uint32_t k = start[q] + kGatherSlots; k < start[q + 1]; ++k) {
    const PairForce& f = pair_force[k];
    fx += f.fx;
    fy += f.fy;
    t += f.ti;
  }
  fy -= p.mass[q] * material.gravity;
  fx_out = fx;
  fy_out = fy;
  t_out = t;
}

// Sum of the forces on particle q in canonical order: pairs with partners below q (ascending),
// pairs with partners above q (ascending), gravity, walls by id.
template <class S>
inline void System::Impl::particle_forces(std::size_t q, double dt, double* wall_spring_q, double* wall_hist_q,
                                          double& fx_out, double& fy_out, double& t_out) {
  double fx, fy, t;
  gather_pair_forces(q, fx, fy, t);
  add_wall_forces<S>(q, dt, wall_spring_q, wall_hist_q, fx, fy, t);
  fx_out = fx;
  fy_out = fy;
  t_out = t;
}

template <class S>
inline void System::Impl::store_particle_force(std::size_t q, double dt) {
  const std::size_t nw = walls.size();
  double fx, fy, t;
  gather_pair_forces_padded(q, fx, fy, t);
  // a wall_far particle's walls would write the clear records they hold and add nothing
  if (!wall_far[q]) add_wall_forces<S>(q, dt, &wall_spring[q * nw], &wall_hist[q * nw], fx, fy, t);
  p.fx[q] = fx;
  p.fy[q] = fy;
  p.torque[q] = t;
}

inline void System::Impl::half_kick(std::size_t q, double half) {
  const double im = half / p.mass[q];
  p.vx[q] += p.fx[q] * im;
  p.vy[q] += p.fy[q] * im;
  p.omega[q] += p.torque[q] * (half / p.inertia[q]);
}

// The walls by id added to (fx, fy, t), their records updated.
template <class S>
inline void System::Impl::add_wall_forces(std::size_t q, double dt, double* wall_spring_q, double* wall_hist_q,
                                          double& fx, double& fy, double& t) {
  const std::size_t nw = walls.size();
  for (std::size_t w = 0; w < nw; ++w) {
    const std::size_t slot = q * nw + w;
    ContactGeometry g;
    if constexpr (S::is_ellipse)
      g = ellipse_wall_contact(p.x[q], p.y[q], shape_m[q], walls[w], p.a[q]);
    else
      g = disk_wall_contact(p.x[q], p.y[q], p.a[q], walls[w]);
    if (!g.touching) {
      wall_spring_q[w] = 0.0;
      if constexpr (S::has_history) wall_hist_q[w] = 0.0;
      wall_touch[slot] = 0;
      continue;
    }
    const double rx = g.cx - p.x[q], ry = g.cy - p.y[q];
    const double dvx = p.vx[q] - p.omega[q] * ry, dvy = p.vy[q] + p.omega[q] * rx;
    const double vn = dvx * g.nx + dvy * g.ny;
    const double vt = -dvx * g.ny + dvy * g.nx;
    double unused = 0.0;
    const NormalForce nf = wall_normal<S>().evaluate(g.overlap, vn, S::has_history ? wall_hist_q[w] : unused);
    if constexpr (S::law == NormalLaw::hertz) wall_spring_q[w] *= nf.spring_scale;
    const double fn = nf.fn;
    const double ft = laws.wall_tangential.force(wall_spring_q[w], vt, dt, fn, nf.kt);
    const double wx = -fn * g.nx - ft * g.ny, wy = -fn * g.ny + ft * g.nx;
    fx += wx;
    fy += wy;
    t += rx * wy - ry * wx;
    wall_view[slot] = ContactView{g.nx, g.ny, g.cx, g.cy, g.overlap, fn, ft};
    wall_touch[slot] = 1;
  }
}

// Net force on q from the stored pair forces (fresh or frozen), gravity and the wall views, in
// particle_forces' order.
inline void System::Impl::stored_force(std::size_t q, double& fx_out, double& fy_out, double& t_out) const {
  double fx, fy, t;
  gather_pair_forces(q, fx, fy, t);
  const std::size_t nw = walls.size();
  for (std::size_t w = 0; w < nw; ++w) {
    const std::size_t slot = q * nw + w;
    if (!wall_touch[slot]) continue;
    const ContactView& v = wall_view[slot];
    const double wx = -v.fn * v.nx - v.ft * v.ny, wy = -v.fn * v.ny + v.ft * v.nx;
    fx += wx;
    fy += wy;
    t += (v.cx - p.x[q]) * wy - (v.cy - p.y[q]) * wx;
  }
  fx_out = fx;
  fy_out = fy;
  t_out = t;
}

}  // namespace janssen::md
