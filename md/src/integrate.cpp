// step(): the time loop in one OpenMP parallel region per call, and the three integrators
// (Options::integrator). Positions and velocities change only here.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <omp.h>

#include "disk_kernel_wide.hpp"
#include "force_kernels.hpp"

namespace janssen::md {

namespace {
// The awake list in blocks of 64 entries, shared among the threads of the enclosing parallel
// region: a block of consecutive particles q0, q0 + 1, ... (count of them) calls wide(q0, count / 4)
// for its first count / 4 * 4 particles and one(q) for the rest; any other block one(q) per entry.
template <class Wide, class One>
void for_each_awake_block(const std::vector<std::uint32_t>& awake, Wide&& wide, One&& one) {
  constexpr std::ptrdiff_t B = 64;
  const std::ptrdiff_t na = static_cast<std::ptrdiff_t>(awake.size());
  const std::ptrdiff_t nblocks = (na + B - 1) / B;
#pragma omp for schedule(static)
  for (std::ptrdiff_t blk = 0; blk < nblocks; ++blk) {
    const std::size_t first = static_cast<std::size_t>(blk * B);
    const std::size_t count = static_cast<std::size_t>(std::min(B, na - blk * B));
    const std::uint32_t q0 = awake[first];
    bool consecutive = true;
    for (std::size_t l = 1; l < count; ++l) consecutive &= awake[first + l] == q0 + l;
    std::size_t done = 0;
    if (consecutive) {
      done = count / 4 * 4;
      wide(q0, count / 4);
    }
    for (std::size_t l = done; l < count; ++l) one(awake[first + l]);
  }
}
}  // namespace

// Velocity Verlet, first half: v += F dt/2m, x += v dt on the awake particles; my_max = the
// thread's largest squared drift from the build positions [m^2]. Ellipses: in blocks of
// kShapeBlock particles, whose shape matrices are then formed together (detail::sin_cos_batch).
template <class S>
void System::Impl::kick_drift(double dt, double half, double& my_max) {
  my_max = 0.0;
  const std::ptrdiff_t na = static_cast<std::ptrdiff_t>(awake.size());
  const auto move = [&](std::size_t q) {
    half_kick(q, half);
    p.x[q] += p.vx[q] * dt;
    p.y[q] += p.vy[q] * dt;
    p.angle[q] += p.omega[q] * dt;
    const double dx = p.x[q] - x_build[q], dy = p.y[q] - y_build[q];
    my_max = std::max(my_max, dx * dx + dy * dy);
    if constexpr (!S::is_ellipse)
      if (wide_disk_kernel) set_wide_rows(q);
  };
  const detail::MoveArrays m = move_arrays(dt, half);
  if constexpr (!S::is_ellipse) {
    if (wide_moves) {
      // Consecutive particles move four at a time (kick_drift_avx2, the same operations per
      // particle), any other one by move.
      for_each_awake_block(
          awake, [&](std::uint32_t q0, std::size_t n4) { my_max = detail::kick_drift_avx2(m, q0, n4, my_max); },
          move);
      return;
    }
  }
  if constexpr (S::is_ellipse) {
    constexpr int B = kShapeBlock;
    const std::ptrdiff_t nblocks = (na + B - 1) / B;
#pragma omp for schedule(static)
    for (std::ptrdiff_t blk = 0; blk < nblocks; ++blk) {
      const std::ptrdiff_t first = blk * B, count = std::min<std::ptrdiff_t>(B, na - first);
      double two_angle[B] = {}, s2[B], c2[B];
      const std::uint32_t q0 = awake[static_cast<std::size_t>(first)];
      bool consecutive = wide_moves && count == B;
      for (std::ptrdiff_t l = 1; l < count && consecutive; ++l)
        consecutive = awake[static_cast<std::size_t>(first + l)] == q0 + static_cast<std::uint32_t>(l);
      if (consecutive) {  // move, then the shape matrices, in AVX2
        my_max = detail::kick_drift_avx2(m, q0, B / 4, my_max);
        detail::shape_matrices8_avx2(&p.angle[q0], &p.a[q0], &p.b[q0], &shape_m[q0]);
        continue;
      }
      for (std::ptrdiff_t l = 0; l < count; ++l) {
        const std::size_t q = awake[static_cast<std::size_t>(first + l)];
        move(q);
        two_angle[l] = 2.0 * p.angle[q];
      }
      static_assert(B == 8, "sin_cos_batch8_avx2 takes eight");
      if (wide_moves) detail::sin_cos_batch8_avx2(two_angle, s2, c2);
      else detail::sin_cos_batch<B>(two_angle, s2, c2);
      for (std::ptrdiff_t l = 0; l < count; ++l) {
        const std::size_t q = awake[static_cast<std::size_t>(first + l)];
        shape_m[q] = shape_matrix_from(p.a[q], p.b[q], s2[l], c2[l]);
      }
    }
  } else {
#pragma omp for schedule(static)
    for (std::ptrdiff_t qq = 0; qq < na; ++qq) move(awake[static_cast<std::size_t>(qq)]);
  }
}

// Net force on every awake particle from the pair forces of this step, then: velocity Verlet's
// second half v += F dt/2m; symplectic Euler v += F dt/m, x += v dt; explicit Euler x += v dt,
// v += F dt/m (old velocities). The Euler schemes update my_max as kick_drift does.
template <class S>
void System::Impl::forces_and_kick(double dt, double half, double& my_max) {
  const Integrator integ = options.integrator;
  const std::ptrdiff_t na = static_cast<std::ptrdiff_t>(awake.size());
  if (wide_moves && integ == Integrator::velocity_verlet) {
    forces_and_kick_wide<S>(dt, half);
    return;
  }
#pragma omp for schedule(static)
  for (std::ptrdiff_t qq = 0; qq < na; ++qq) {
    const std::size_t q = awake[static_cast<std::size_t>(qq)];
    store_particle_force<S>(q, dt);
    const double fx = p.fx[q], fy = p.fy[q], t = p.torque[q];
    if (integ == Integrator::velocity_verlet) {
      half_kick(q, half);
    } else {
      const double im = dt / p.mass[q], ii = dt / p.inertia[q];
      if (integ == Integrator::symplectic_euler) {
        p.vx[q] += fx * im;
        p.vy[q] += fy * im;
        p.omega[q] += t * ii;
        p.x[q] += p.vx[q] * dt;
        p.y[q] += p.vy[q] * dt;
        p.angle[q] += p.omega[q] * dt;
      } else {  // explicit Euler: positions advance with the old velocities
        p.x[q] += p.vx[q] * dt;
        p.y[q] += p.vy[q] * dt;
        p.angle[q] += p.omega[q] * dt;
        p.vx[q] += fx * im;
        p.vy[q] += fy * im;
        p.omega[q] += t * ii;
      }
      if constexpr (S::is_ellipse) shape_m[q] = shape_matrix(p.a[q], p.b[q], p.angle[q]);
      const double dx = p.x[q] - x_build[q], dy = p.y[q] - y_build[q];
      my_max = std::max(my_max, dx * dx + dy * dy);
    }
    if constexpr (!S::is_ellipse)
      if (wide_disk_kernel) set_wide_rows(q);  // the Euler schemes also move x, y
  }
  // implicit barrier: forces and thread_max complete before the next step reads them
}

detail::MoveArrays System::Impl::move_arrays(double dt, double half) {
  return {p.x.data(),      p.y.data(),       p.angle.data(),   p.vx.data(),
          p.vy.data(),     p.omega.data(),   p.fx.data(),      p.fy.data(),
          p.torque.data(), p.mass.data(),    p.inertia.data(), x_build.data(),
          y_build.data(),  wide_disk_kernel ? wide_pos.data() : nullptr,
          wide_disk_kernel ? wide_vel.data() : nullptr, dt, half};
}

void System::Impl::fill_wide_rows() {
  wide_pos.resize(p.size());
  wide_vel.resize(p.size());
  for (std::size_t q = 0; q < p.size(); ++q) set_wide_rows(q);
}

// forces_and_kick for velocity Verlet with the wide kernels (any shape): blocks of B awake entries; in a
// block of consecutive particles the pair sums (pair_sums_avx2), the walls of the particles near
// one (add_wall_forces, after the pairs and gravity as in particle_forces) and the kick (kick_avx2)
// run four particles at a time, the same operations per particle; any other block particle by particle.
template <class S>
void System::Impl::forces_and_kick_wide(double dt, double half) {
  const std::size_t nw = walls.size();
  const detail::SumArrays sums{pair_force.data(), gather_slots.data(), rev_start.data(), rev_pair.data(),
                                   start.data(), p.mass.data(), material.gravity, p.fx.data(), p.fy.data(),
                                   p.torque.data()};
  const detail::MoveArrays m = move_arrays(dt, half);
  const auto one = [&](std::size_t q) {
    store_particle_force<S>(q, dt);
    half_kick(q, half);
    if (wide_disk_kernel) set_wide_velocity(q);
  };
  const auto wide = [&](std::uint32_t q0, std::size_t n4) {
    detail::pair_sums_avx2(sums, q0, n4);
    for (std::size_t q = q0; q < q0 + 4 * n4; ++q)
      if (!wall_far[q]) add_wall_forces<S>(q, dt, &wall_spring[q * nw], &wall_hist[q * nw], p.fx[q], p.fy[q], p.torque[q]);
    detail::kick_avx2(m, q0, n4);
  };
  for_each_awake_block(awake, wide, one);
}

double System::Impl::thread_max_disp2(int nthreads) const {
  double m2 = 0;
  for (int t = 0; t < nthreads; ++t) m2 = std::max(m2, thread_max[static_cast<std::size_t>(t) * 8]);
  return m2;
}

// One scan for non-finite values (never return a silent NaN).
void System::Impl::check_finite(std::uint64_t nsteps) const {
  for (std::size_t q = 0; q < p.size(); ++q)
    if (!(std::isfinite(p.x[q]) && std::isfinite(p.y[q]) && std::isfinite(p.vx[q]) && std::isfinite(p.vy[q]) &&
          std::isfinite(p.omega[q]) && std::isfinite(p.angle[q])))
      throw std::runtime_error("janssen::md::System::step: non-finite state of particle " + std::to_string(q) +
                               " after step " + std::to_string(steps + nsteps) +
                               " (time step too large or particles placed deeply overlapping)");
}

template <class S>
void System::Impl::run(std::uint64_t nsteps) {
  const double dt = options.time_step, half = 0.5 * dt;
  const double lim2 = 0.25 * options.neighbour_skin * options.neighbour_skin;
  const double wake_g = options.wake_force_ratio * material.gravity;  // times m: force threshold
  const double wake_v2 = options.wake_speed * options.wake_speed;
  const bool verlet = options.integrator == Integrator::velocity_verlet;
  if (!neighbours_valid) rebuild();
  if (!activity_valid) refresh_activity<S>();
  else if (!activity_changes.empty()) update_activity<S>();
  if (wide_disk_kernel) fill_wide_rows();
  if (wall_far_stale) mark_far_walls();
  // Team size from the awake count at entry (Options::min_awake_per_thread): a few barriers per step
  // cost more than the work of a small awake set. Results do not depend on it.
  int nthreads = options.threads;
  if (options.min_awake_per_thread > 0)
    nthreads = static_cast<int>(std::min<std::size_t>(
        static_cast<std::size_t>(options.threads), std::max<std::size_t>(1, awake.size() / options.min_awake_per_thread)));
  thread_max.assign(static_cast<std::size_t>(nthreads) * 8, 0.0);

  // The loops run over awake (particles), active (pairs) and border (sleepers next to awake ones);
  // the lists change only inside `single` blocks, whose barriers every thread passes before reading
  // them again. The phases called here hold orphaned worksharing constructs of this region.
  // With one thread the loop runs outside a parallel region: its orphaned constructs then bind to
  // no team and cost nothing, where a team of one still enters libgomp's barrier (a futex system
  // call) several times a step.
  const auto step_loop = [&]() {
    double& my_max = thread_max[static_cast<std::size_t>(omp_get_thread_num()) * 8];
    for (std::uint64_t s = 0; s < nsteps; ++s) {
      if (verlet) kick_drift<S>(dt, half, my_max);
      // Every thread takes the same decision from the shared per-thread maxima. Sleepers do not
      // move, so their displacement stays below the skin criterion it last passed.
      if (thread_max_disp2(nthreads) > lim2) {
#pragma omp barrier
#pragma omp single
        {
          rebuild();
          refresh_activity<S>();
          mark_far_walls();
        }
      }
      pair_forces<S>(dt);
      if (!verlet) my_max = 0.0;
      forces_and_kick<S>(dt, half, my_max);
      // Wake rule on the sleepers next to awake particles (border is the same for every thread here).
      if (!border.empty()) {
        wake_rule_scan(wake_g, wake_v2);
        apply_wakes<S>();
      }
    }
  };
  if (nthreads == 1) {
    step_loop();
  } else {
#pragma omp parallel num_threads(nthreads)
    step_loop();
  }
  check_finite(nsteps);
  max_disp2 = thread_max_disp2(nthreads);
  if (max_disp2 > lim2) neighbours_valid = false;
}

void System::step(std::uint64_t n) {
  if (n == 0) return;
  impl_->with_kernel([this, n](auto k) { impl_->run<decltype(k)>(n); });
  impl_->steps += n;
  impl_->time += static_cast<double>(n) * impl_->options.time_step;  // t = steps dt (no drift)
  impl_->view_fresh = true;
}

}  // namespace janssen::md
