#include "janssen/md/system.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

#include <omp.h>

#include "janssen/md/contact_geometry.hpp"
#include "janssen/md/contact_laws.hpp"

#include "check.hpp"

namespace janssen::md {

namespace {

std::string num(double v) { return detail::format_number(v); }

// Shape policies: the kernels are instantiated once per shape, so the disk instantiation holds no
// ellipse code.
struct DiskShape {
  static constexpr bool is_ellipse = false;
};
struct EllipseShape {
  static constexpr bool is_ellipse = true;
};

// The cheap part of the ellipse pair kernel is inlined into the force loop, the contact part kept
// out of line (inlining all of it was slower).
#if defined(__GNUC__)
#define JANSSEN_MD_ALWAYS_INLINE inline __attribute__((always_inline))
#define JANSSEN_MD_NOINLINE __attribute__((noinline))
#else
#define JANSSEN_MD_ALWAYS_INLINE inline
#define JANSSEN_MD_NOINLINE
#endif

// Per-pair result of the force loop: force on i and the torques on i and j.
struct PairForce {
  double fx, fy, ti, tj;
};
// What Contact reports, written only for touching pairs / walls.
struct ContactView {
  double nx, ny, cx, cy, overlap, fn, ft;
};

}  // namespace

struct System::Impl {
  ShapeKind shape;
  Material material;
  Options options;
  std::vector<Wall> walls;
  ContactLaws laws;
  Particles p;
  double time = 0;
  std::uint64_t steps = 0;
  std::uint64_t rebuilds = 0;

  // Ellipse shape matrices A = R diag(a^2, b^2) R^T at the current angles.
  std::vector<ShapeMatrix> shape_m;

  // Verlet half list in CSR form, pairs (i, j > i) sorted by i then j; records aligned with it.
  bool neighbours_valid = false;
  std::vector<std::uint32_t> start;       // n + 1
  std::vector<std::uint32_t> pair_i, pair_j;
  std::vector<double> spring;             // Cundall-Strack xi [m]; 0 when not touching
  std::vector<double> lambda;             // PW maximiser; 0.5 when bounding circles apart
  std::vector<PairForce> pair_force;
  std::vector<ContactView> pair_view;
  std::vector<std::uint32_t> pair_touch;  // not char: char stores alias everything
  std::vector<std::uint32_t> rev_start, rev_pair;  // pairs (k) where particle is j, sorted by i
  std::vector<double> x_build, y_build;
  double max_disp2 = 0;  // of the last drift, relative to the build positions

  // Wall records: index i * walls.size() + w.
  std::vector<double> wall_spring;
  std::vector<ContactView> wall_view;
  std::vector<std::uint32_t> wall_touch;

  bool view_fresh = false;  // pair/wall views belong to the last force evaluation of the state

  std::vector<double> thread_max;  // per-thread scratch
  // rebuild() scratch (swapped with the live arrays)
  std::vector<std::uint32_t> sc_start, sc_j, sc_i, sc_cell_of, sc_cell_start, sc_items, sc_touch;
  std::vector<double> sc_spring, sc_lambda;
  std::vector<PairForce> sc_force;
  std::vector<ContactView> sc_view;
  std::vector<std::uint8_t> sc_frozen;

  // Sleeping particles (System::set_sleeping). The lists below follow asleep and the pair list;
  // activity_valid = false after either changes.
  std::vector<std::uint8_t> asleep;        // per particle, 1 = asleep
  std::size_t sleepers = 0;
  std::uint64_t wakes = 0;                 // engine wakes (diagnostics)
  bool activity_valid = false;
  std::vector<std::uint32_t> awake;        // awake particles, ascending
  std::vector<std::uint32_t> active;       // pairs with an awake particle, ascending
  std::vector<std::uint32_t> border;       // sleeping particles with an awake Verlet partner, ascending
  std::vector<std::uint8_t> pair_frozen;   // pair of two sleepers whose at-rest force is in pair_force
  std::vector<std::uint8_t> walls_frozen;  // sleeper whose at-rest wall views are in wall_view
  std::vector<std::uint8_t> wake_flag;     // per border entry
  std::vector<double> wake_fx, wake_fy, wake_t;  // per border entry: the net force now

  void check_time_step() const {
    if (options.allow_unstable_time_step) return;
    const double limit = options.max_time_step_fraction * min_stable_step;
    if (options.time_step > limit)
      throw std::invalid_argument(
          "janssen::md::System: Options::time_step = " + num(options.time_step) +
          " s is unstable: expected <= max_time_step_fraction * (Verlet limit of the stiffest damped contact mode, " +
          num(min_stable_step) + " s) = " + num(limit) + " s (contact time " + num(contact_time()) +
          " s); set Options::allow_unstable_time_step = true to override");
  }
  // Shortest pair contact time and Verlet limit over the particles added so far (disk values while empty).
  double min_contact_time = 0, min_stable_step = 0;
  double contact_time() const { return min_contact_time; }

  void configure() {
    material.validate();
    options.validate();
    if (p.size() == 0) {
      min_contact_time = pair_contact_time(material, 1.0, 1.0);
      min_stable_step = pair_stable_time_step(material, 1.0, 1.0);
    }
    for (std::size_t w = 0; w < walls.size(); ++w) {
      const double nn = walls[w].nx * walls[w].nx + walls[w].ny * walls[w].ny;
      if (!(std::fabs(nn - 1.0) < 1e-12) || !std::isfinite(walls[w].offset))
        throw std::invalid_argument("janssen::md::System: argument walls[" + std::to_string(w) +
                                    "] is invalid: expected a unit normal (|n|^2 = " + num(nn) +
                                    ") and a finite offset (" + num(walls[w].offset) + ")");
    }
    check_time_step();
    laws = make_contact_laws(material, options);
  }

  void update_shape(std::size_t i) {
    if (shape == ShapeKind::ellipse) shape_m[i] = shape_matrix(p.a[i], p.b[i], p.angle[i]);
  }

  // Cell list sized for the longest particle, then the half list with cutoff a_i + a_j + skin;
  // records of pairs present before and after are carried over.
  void rebuild() {
    const std::size_t n = p.size();
    const double skin = options.neighbour_skin;
    double amax = 0, xmin = std::numeric_limits<double>::infinity(), ymin = xmin, xmax = -xmin, ymax = -xmin;
    for (std::size_t i = 0; i < n; ++i) {
      amax = std::max(amax, p.a[i]);
      xmin = std::min(xmin, p.x[i]);
      xmax = std::max(xmax, p.x[i]);
      ymin = std::min(ymin, p.y[i]);
      ymax = std::max(ymax, p.y[i]);
    }
    // Scratch arrays are members swapped with the live ones, so a rebuild allocates nothing once
    // the sizes have been reached (frequent rebuilds otherwise cost page faults).
    std::vector<std::uint32_t>&nstart = sc_start, &nj = sc_j;
    nstart.assign(n + 1, 0);
    nj.clear();
    if (n > 0) {
      double h = 2.0 * amax + skin;
      const double ex = xmax - xmin, ey = ymax - ymin;
      // Cap the grid at about 4n + 64 cells (a stray particle far away must not blow it up).
      const double cells_max = 4.0 * static_cast<double>(n) + 64.0;
      while ((std::floor(ex / h) + 1.0) * (std::floor(ey / h) + 1.0) > cells_max) h *= 1.5;
      const int nx = static_cast<int>(std::floor(ex / h)) + 1, ny = static_cast<int>(std::floor(ey / h)) + 1;
      std::vector<std::uint32_t>&cell_of = sc_cell_of, &cell_start = sc_cell_start, &items = sc_items;
      cell_of.resize(n);
      items.resize(n);
      cell_start.assign(static_cast<std::size_t>(nx) * ny + 1, 0);
      for (std::size_t i = 0; i < n; ++i) {
        const int cx = std::min(nx - 1, static_cast<int>((p.x[i] - xmin) / h));
        const int cy = std::min(ny - 1, static_cast<int>((p.y[i] - ymin) / h));
        cell_of[i] = static_cast<std::uint32_t>(cy * nx + cx);
        ++cell_start[cell_of[i] + 1];
      }
      for (std::size_t c = 0; c + 1 < cell_start.size(); ++c) cell_start[c + 1] += cell_start[c];
      {
        std::vector<std::uint32_t> fill(cell_start.begin(), cell_start.end() - 1);
        for (std::size_t i = 0; i < n; ++i) items[fill[cell_of[i]]++] = static_cast<std::uint32_t>(i);
      }
      nj.reserve(4 * n);
      for (std::size_t i = 0; i < n; ++i) {
        const int cx = static_cast<int>(cell_of[i] % nx), cy = static_cast<int>(cell_of[i] / nx);
        const std::size_t first = nj.size();
        for (int yy = std::max(0, cy - 1); yy <= std::min(ny - 1, cy + 1); ++yy)
          for (int xx = std::max(0, cx - 1); xx <= std::min(nx - 1, cx + 1); ++xx) {
            const std::size_t c = static_cast<std::size_t>(yy) * nx + xx;
            for (std::uint32_t q = cell_start[c]; q < cell_start[c + 1]; ++q) {
              const std::uint32_t j = items[q];
              if (j <= i) continue;
              const double dx = p.x[j] - p.x[i], dy = p.y[j] - p.y[i], rc = p.a[i] + p.a[j] + skin;
              if (dx * dx + dy * dy < rc * rc) nj.push_back(j);
            }
          }
        std::sort(nj.begin() + static_cast<std::ptrdiff_t>(first), nj.end());
        nstart[i + 1] = static_cast<std::uint32_t>(nj.size());
      }
    }
    const std::size_t np = nj.size();
    std::vector<std::uint32_t>& ni = sc_i;
    ni.resize(np);
    std::vector<double>&nspring = sc_spring, &nlambda = sc_lambda;
    nspring.assign(np, 0.0);
    nlambda.assign(np, 0.5);
    // Frozen pairs (two sleepers) keep their at-rest force and view: re-evaluating them would give
    // the same bits (same positions, spring and lambda), so carrying them only saves the work.
    std::vector<PairForce>& nforce = sc_force;
    std::vector<ContactView>& nview = sc_view;
    std::vector<std::uint32_t>& ntouch = sc_touch;
    std::vector<std::uint8_t>& nfrozen = sc_frozen;
    nforce.assign(np, PairForce{0, 0, 0, 0});
    nview.assign(np, ContactView{0, 0, 0, 0, 0, 0, 0});
    ntouch.assign(np, 0);
    nfrozen.assign(np, 0);
    for (std::size_t i = 0; i < n; ++i) {
      for (std::uint32_t k = nstart[i]; k < nstart[i + 1]; ++k) ni[k] = static_cast<std::uint32_t>(i);
      if (i + 1 >= start.size()) continue;  // particle added since the last build
      std::uint32_t o = start[i];
      const std::uint32_t oend = start[i + 1];
      for (std::uint32_t k = nstart[i]; k < nstart[i + 1] && o < oend; ++k) {
        while (o < oend && pair_j[o] < nj[k]) ++o;
        if (o < oend && pair_j[o] == nj[k]) {
          nspring[k] = spring[o];
          nlambda[k] = lambda[o];
          if (o < pair_frozen.size() && pair_frozen[o]) {
            nforce[k] = pair_force[o];
            nview[k] = pair_view[o];
            ntouch[k] = pair_touch[o];
            nfrozen[k] = 1;
          }
        }
      }
    }
    start.swap(nstart);
    pair_i.swap(ni);
    pair_j.swap(nj);
    spring.swap(nspring);
    lambda.swap(nlambda);
    pair_force.swap(nforce);
    pair_view.swap(nview);
    pair_touch.swap(ntouch);
    pair_frozen.swap(nfrozen);
    rev_start.assign(n + 1, 0);
    for (std::size_t k = 0; k < np; ++k) ++rev_start[pair_j[k] + 1];
    for (std::size_t i = 0; i < n; ++i) rev_start[i + 1] += rev_start[i];
    rev_pair.resize(np);
    {
      std::vector<std::uint32_t> fill(rev_start.begin(), rev_start.end() - 1);
      for (std::size_t k = 0; k < np; ++k) rev_pair[fill[pair_j[k]]++] = static_cast<std::uint32_t>(k);
    }
    activity_valid = false;
    x_build = p.x;
    y_build = p.y;
    max_disp2 = 0;
    neighbours_valid = true;
    ++rebuilds;
  }

  // One pair of the force loop. Ellipses: the bounding-circle and f(l_stored) >= 1 rejections are
  // inlined into the loop; pairs past them go to the out-of-line ellipse_pair_past_rejection.
  template <class S>
  void pair_kernel(std::size_t k, double dt, double* spring_k, bool write_records) {
    const std::uint32_t i = pair_i[k], j = pair_j[k];
    if constexpr (S::is_ellipse) {
      const double rx = p.x[j] - p.x[i], ry = p.y[j] - p.y[i], rs = p.a[i] + p.a[j];
      const double d2 = rx * rx + ry * ry;
      if (!(d2 < rs * rs) || d2 == 0.0) {
        if (write_records && !(d2 < rs * rs)) lambda[k] = 0.5;  // bounding circles apart
        clear_pair(k, spring_k);
        return;
      }
      const double lambda0 = lambda[k], l0 = (lambda0 > 0.0 && lambda0 < 1.0) ? lambda0 : 0.5;
      const PwMatrix G0 = pw_matrix(rx, ry, shape_m[i], shape_m[j], l0);
      if (pw_separated(G0, l0)) {  // the record keeps its lambda
        clear_pair(k, spring_k);
        return;
      }
      ellipse_pair_past_rejection(k, dt, spring_k, write_records, rx, ry, d2, l0, G0);
    } else {
      ContactGeometry g;  // assigned, not initialised: GCC then keeps the fields in registers
      g = disk_disk_contact(p.x[i], p.y[i], p.a[i], p.x[j], p.y[j], p.a[j]);
      if (!g.touching) {
        clear_pair(k, spring_k);
        return;
      }
      pair_force_from(k, i, j, g, dt, spring_k);
    }
  }

  JANSSEN_MD_NOINLINE void ellipse_pair_past_rejection(std::size_t k, double dt, double* spring_k,
                                                       bool write_records, double rx, double ry, double d2,
                                                       double l0, const PwMatrix& G0) {
    const std::uint32_t i = pair_i[k], j = pair_j[k];
    ContactGeometry g;
    g = ellipse_ellipse_contact_past_rejection(
        p.x[i], p.y[i], shape_m[i], shape_m[j], rx, ry, d2, l0, G0,
        options.ellipse_force == EllipseForce::line_of_centres, options.pw_max_iterations, options.pw_tolerance);
    if (write_records) lambda[k] = g.lambda;
    if (!g.touching) {
      clear_pair(k, spring_k);
      return;
    }
    pair_force_from(k, i, j, g, dt, spring_k);
  }

  JANSSEN_MD_ALWAYS_INLINE void clear_pair(std::size_t k, double* spring_k) {
    *spring_k = 0.0;
    pair_force[k] = PairForce{0, 0, 0, 0};
    pair_touch[k] = 0;
  }

  // Force of a touching pair from its geometry; v_c is the velocity of i's surface relative to j's
  // at the contact point c.
  JANSSEN_MD_ALWAYS_INLINE void pair_force_from(std::size_t k, std::uint32_t i, std::uint32_t j,
                                                const ContactGeometry& g, double dt, double* spring_k) {
    const double rix = g.cx - p.x[i], riy = g.cy - p.y[i];
    const double rjx = g.cx - p.x[j], rjy = g.cy - p.y[j];
    const double dvx = (p.vx[i] - p.omega[i] * riy) - (p.vx[j] - p.omega[j] * rjy);
    const double dvy = (p.vy[i] + p.omega[i] * rix) - (p.vy[j] + p.omega[j] * rjx);
    const double vn = dvx * g.nx + dvy * g.ny;
    const double vt = -dvx * g.ny + dvy * g.nx;
    const double fn = laws.normal.force(g.overlap, vn);
    const double ft = laws.pair_tangential.force(*spring_k, vt, dt, fn);
    const double fx = -fn * g.nx - ft * g.ny, fy = -fn * g.ny + ft * g.nx;
    pair_force[k] = PairForce{fx, fy, rix * fy - riy * fx, -(rjx * fy - rjy * fx)};
    pair_view[k] = ContactView{g.nx, g.ny, g.cx, g.cy, g.overlap, fn, ft};
    pair_touch[k] = 1;
  }

  // Stored pair forces on q plus gravity, the first part of the canonical order: pairs with
  // partners below q (ascending), pairs with partners above q (ascending), then -m g along y.
  JANSSEN_MD_ALWAYS_INLINE void gather_pair_forces(std::size_t q, double& fx_out, double& fy_out,
                                                   double& t_out) const {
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

  // Sum of the forces on particle q in canonical order: pairs with partners below q (ascending),
  // pairs with partners above q (ascending), gravity, walls by id.
  template <class S>
  void particle_forces(std::size_t q, double dt, double* wall_spring_q, double& fx_out, double& fy_out,
                       double& t_out) {
    double fx, fy, t;
    gather_pair_forces(q, fx, fy, t);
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
        wall_touch[slot] = 0;
        continue;
      }
      const double rx = g.cx - p.x[q], ry = g.cy - p.y[q];
      const double dvx = p.vx[q] - p.omega[q] * ry, dvy = p.vy[q] + p.omega[q] * rx;
      const double vn = dvx * g.nx + dvy * g.ny;
      const double vt = -dvx * g.ny + dvy * g.nx;
      const double fn = laws.normal.force(g.overlap, vn);
      const double ft = laws.wall_tangential.force(wall_spring_q[w], vt, dt, fn);
      const double wx = -fn * g.nx - ft * g.ny, wy = -fn * g.ny + ft * g.nx;
      fx += wx;
      fy += wy;
      t += rx * wy - ry * wx;
      wall_view[slot] = ContactView{g.nx, g.ny, g.cx, g.cy, g.overlap, fn, ft};
      wall_touch[slot] = 1;
    }
    fx_out = fx;
    fy_out = fy;
    t_out = t;
  }

  // Net force on q from the stored pair forces (fresh or frozen), gravity and the wall views, in
  // particle_forces' order.
  void stored_force(std::size_t q, double& fx_out, double& fy_out, double& t_out) const {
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

  // Rebuilds awake / active / border from asleep and the pair list, and evaluates at rest (dt = 0,
  // on copies of the springs, lambda not written) every sleeping pair and sleeper's walls not yet
  // frozen. Serial; O(n + pairs) plus the newly frozen evaluations.
  template <class S>
  void refresh_activity() {
    const std::size_t n = p.size(), np = pair_i.size(), nw = walls.size();
    asleep.resize(n, 0);
    walls_frozen.resize(n, 0);
    pair_frozen.resize(np, 0);
    awake.clear();
    for (std::size_t i = 0; i < n; ++i)
      if (!asleep[i]) awake.push_back(static_cast<std::uint32_t>(i));
    active.clear();
    for (std::size_t k = 0; k < np; ++k) {
      if (!(asleep[pair_i[k]] && asleep[pair_j[k]])) {
        active.push_back(static_cast<std::uint32_t>(k));
        pair_frozen[k] = 0;
      } else if (!pair_frozen[k]) {
        double xi = spring[k];
        pair_kernel<S>(k, 0.0, &xi, false);
        pair_frozen[k] = 1;
      }
    }
    border.clear();
    std::vector<double> ws(nw);
    for (std::size_t q = 0; q < n; ++q) {
      if (!asleep[q]) {
        walls_frozen[q] = 0;
        continue;
      }
      if (!walls_frozen[q] && nw > 0) {
        std::copy(wall_spring.begin() + q * nw, wall_spring.begin() + (q + 1) * nw, ws.begin());
        double fx, fy, t;
        particle_forces<S>(q, 0.0, ws.data(), fx, fy, t);
      }
      walls_frozen[q] = 1;
      bool edge = false;
      for (std::uint32_t r = rev_start[q]; r < rev_start[q + 1] && !edge; ++r) edge = !asleep[pair_i[rev_pair[r]]];
      for (std::uint32_t k = start[q]; k < start[q + 1] && !edge; ++k) edge = !asleep[pair_j[k]];
      if (edge) border.push_back(static_cast<std::uint32_t>(q));
    }
    wake_flag.assign(border.size(), 0);
    wake_fx.assign(border.size(), 0.0);
    wake_fy.assign(border.size(), 0.0);
    wake_t.assign(border.size(), 0.0);
    activity_valid = true;
  }

  template <class S>
  void run(std::uint64_t nsteps);
};

template <class S>
void System::Impl::run(std::uint64_t nsteps) {
  const std::size_t n = p.size();
  const double dt = options.time_step, half = 0.5 * dt;
  const double lim2 = 0.25 * options.neighbour_skin * options.neighbour_skin;
  const double wake_g = options.wake_force_ratio * material.gravity;  // times m: force threshold
  const double wake_v2 = options.wake_speed * options.wake_speed;
  const Integrator integ = options.integrator;
  const std::size_t nw = walls.size();
  if (!neighbours_valid) rebuild();
  if (!activity_valid) refresh_activity<S>();
  // Team size from the awake count at entry (Options::min_awake_per_thread): a few barriers per step
  // cost more than the work of a small awake set. Results do not depend on it.
  int nthreads = options.threads;
  if (options.min_awake_per_thread > 0)
    nthreads = static_cast<int>(std::min<std::size_t>(
        static_cast<std::size_t>(options.threads), std::max<std::size_t>(1, awake.size() / options.min_awake_per_thread)));
  thread_max.assign(static_cast<std::size_t>(nthreads) * 8, 0.0);

  // The loops run over awake (particles), active (pairs) and border (sleepers next to awake ones);
  // the lists change only inside `single` blocks, whose barriers every thread passes before reading
  // them again.
#pragma omp parallel num_threads(nthreads)
  {
    const int tid = omp_get_thread_num();
    double& my_max = thread_max[static_cast<std::size_t>(tid) * 8];  // padded against false sharing
    for (std::uint64_t s = 0; s < nsteps; ++s) {
      if (integ == Integrator::velocity_verlet) {
        my_max = 0.0;
        const std::ptrdiff_t na = static_cast<std::ptrdiff_t>(awake.size());
#pragma omp for schedule(static)
        for (std::ptrdiff_t qq = 0; qq < na; ++qq) {
          const std::size_t q = awake[static_cast<std::size_t>(qq)];
          const double im = half / p.mass[q];
          p.vx[q] += p.fx[q] * im;
          p.vy[q] += p.fy[q] * im;
          p.omega[q] += p.torque[q] * (half / p.inertia[q]);
          p.x[q] += p.vx[q] * dt;
          p.y[q] += p.vy[q] * dt;
          p.angle[q] += p.omega[q] * dt;
          if constexpr (S::is_ellipse) shape_m[q] = shape_matrix(p.a[q], p.b[q], p.angle[q]);
          const double dx = p.x[q] - x_build[q], dy = p.y[q] - y_build[q];
          my_max = std::max(my_max, dx * dx + dy * dy);
        }
      }
      // Every thread takes the same decision from the shared per-thread maxima. Sleepers do not
      // move, so their displacement stays below the skin criterion it last passed.
      double m2 = 0;
      for (int t = 0; t < nthreads; ++t) m2 = std::max(m2, thread_max[static_cast<std::size_t>(t) * 8]);
      if (m2 > lim2) {
#pragma omp barrier
#pragma omp single
        {
          rebuild();
          refresh_activity<S>();
        }
      }
      const std::ptrdiff_t np = static_cast<std::ptrdiff_t>(active.size());
#pragma omp for schedule(static)
      for (std::ptrdiff_t kk = 0; kk < np; ++kk) {
        const std::size_t k = active[static_cast<std::size_t>(kk)];
        pair_kernel<S>(k, dt, &spring[k], true);
      }
      if (integ != Integrator::velocity_verlet) my_max = 0.0;
      const std::ptrdiff_t na = static_cast<std::ptrdiff_t>(awake.size());
#pragma omp for schedule(static)
      for (std::ptrdiff_t qq = 0; qq < na; ++qq) {
        const std::size_t q = awake[static_cast<std::size_t>(qq)];
        double fx, fy, t;
        particle_forces<S>(q, dt, nw ? &wall_spring[q * nw] : nullptr, fx, fy, t);
        p.fx[q] = fx;
        p.fy[q] = fy;
        p.torque[q] = t;
        if (integ == Integrator::velocity_verlet) {
          const double im = half / p.mass[q];
          p.vx[q] += fx * im;
          p.vy[q] += fy * im;
          p.omega[q] += t * (half / p.inertia[q]);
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
      }
      // implicit barrier: forces and thread_max complete before the next step reads them
      // Wake rule on the sleepers next to awake particles (border is the same for every thread here).
      const std::ptrdiff_t nb = static_cast<std::ptrdiff_t>(border.size());
      if (nb > 0) {
#pragma omp for schedule(static)
        for (std::ptrdiff_t bb = 0; bb < nb; ++bb) {
          const std::size_t b = static_cast<std::size_t>(bb), q = border[b];
          double fx, fy, t;
          stored_force(q, fx, fy, t);
          const double dfx = fx - p.fx[q], dfy = fy - p.fy[q], dt_ = t - p.torque[q];
          const double lim = wake_g * p.mass[q];
          bool wake = wake_g > 0 && (dfx * dfx + dfy * dfy > lim * lim || std::fabs(dt_) > lim * p.a[q]);
          if (wake_v2 > 0) {  // speed of a touching awake partner at the contact point (q is at rest)
            auto fast = [&](std::size_t k, std::size_t o) {
              if (!pair_touch[k] || asleep[o]) return false;
              const ContactView& v = pair_view[k];
              const double ux = p.vx[o] - p.omega[o] * (v.cy - p.y[o]), uy = p.vy[o] + p.omega[o] * (v.cx - p.x[o]);
              return ux * ux + uy * uy > wake_v2;
            };
            for (std::uint32_t r = rev_start[q]; r < rev_start[q + 1] && !wake; ++r)
              wake = fast(rev_pair[r], pair_i[rev_pair[r]]);
            for (std::uint32_t k = start[q]; k < start[q + 1] && !wake; ++k) wake = fast(k, pair_j[k]);
          }
          wake_flag[b] = wake ? 1 : 0;
          wake_fx[b] = fx;
          wake_fy[b] = fy;
          wake_t[b] = t;
        }
#pragma omp single
        {
          bool any = false;
          for (std::size_t b = 0; b < border.size(); ++b) {
            if (!wake_flag[b]) continue;
            const std::size_t q = border[b];
            asleep[q] = 0;
            --sleepers;
            ++wakes;
            p.fx[q] = wake_fx[b];
            p.fy[q] = wake_fy[b];
            p.torque[q] = wake_t[b];
            any = true;
          }
          if (any) refresh_activity<S>();
        }
      }
    }
  }
  // One scan for non-finite values (never return a silent NaN).
  for (std::size_t q = 0; q < n; ++q)
    if (!(std::isfinite(p.x[q]) && std::isfinite(p.y[q]) && std::isfinite(p.vx[q]) && std::isfinite(p.vy[q]) &&
          std::isfinite(p.omega[q]) && std::isfinite(p.angle[q]))) {

      throw std::runtime_error("janssen::md::System::step: non-finite state of particle " + std::to_string(q) +
                               " after step " + std::to_string(steps + nsteps) +
                               " (time step too large or particles placed deeply overlapping)");
    }
  double m2 = 0;
  for (int t = 0; t < nthreads; ++t) m2 = std::max(m2, thread_max[static_cast<std::size_t>(t) * 8]);
  max_disp2 = m2;
  if (max_disp2 > lim2) neighbours_valid = false;
}

double pair_contact_time(const Material& material, double a, double b) {
  const double m = material.mass, I = m * (a * a + b * b) / 4;
  const double lever = a - b;  // largest distance from a centre to the line of the normal force
  return M_PI / std::sqrt(material.normal_stiffness * (2 / m + 2 * lever * lever / I));
}

namespace {
// Velocity-Verlet limit of x'' + g x' + w^2 x = 0 (g from the half-step velocity):
// dt < 2/w (sqrt(1 + z^2) - z), z = g / (2 w).
double damped_verlet_limit(double w2, double g) {
  const double w = std::sqrt(w2), z = g / (2 * w);
  return 2 / w * (std::sqrt(1 + z * z) - z);
}
}  // namespace

double pair_stable_time_step(const Material& mt, double a, double b) {
  const double m = mt.mass, I = m * (a * a + b * b) / 4, k = mt.normal_stiffness, kt = mt.tangential_ratio * k;
  const double ln2 = (a - b) * (a - b), lt2 = a * a;  // lever arms^2: normal force <= a - b, tangential <= a
  const double pn = 2 / m + 2 * ln2 / I, pt = 2 / m + 2 * lt2 / I;  // 1/m_eff of a pair
  const double wn = 1 / m + ln2 / I, wt = 1 / m + lt2 / I;          // 1/m_eff against a wall
  return std::min({damped_verlet_limit(k * pn, mt.normal_damping * pn), damped_verlet_limit(kt * pt, 0.0),
                   damped_verlet_limit(k * wn, mt.normal_damping * wn),
                   damped_verlet_limit(kt * wt, mt.wall_tangential_damping * wt)});
}

System::System(ShapeKind shape, const Material& material, const Options& options, std::vector<Wall> walls)
    : impl_(new Impl{}) {
  impl_->shape = shape;
  impl_->material = material;
  impl_->options = options;
  impl_->walls = std::move(walls);
  impl_->configure();
}

System::System(const State& state, const Material& material, const Options& options, std::vector<Wall> walls)
    : System(state.shape, material, options, std::move(walls)) {
  Impl& m = *impl_;
  const Particles& s = state.particles;
  const std::size_t n = s.size();
  auto same = [n](const std::vector<double>& v) { return v.size() == n; };
  if (!(same(s.y) && same(s.angle) && same(s.vx) && same(s.vy) && same(s.omega) && same(s.a) && same(s.b) &&
        same(s.mass) && same(s.inertia) && same(s.fx) && same(s.fy) && same(s.torque)))
    throw std::invalid_argument("janssen::md::System: argument state.particles is invalid: expected all arrays of "
                                "length " + std::to_string(n));
  m.p = s;
  for (std::size_t i = 0; i < n; ++i) {
    m.min_contact_time = std::min(m.min_contact_time, pair_contact_time(material, s.a[i], s.b[i]));
    m.min_stable_step = std::min(m.min_stable_step, pair_stable_time_step(material, s.a[i], s.b[i]));
  }
  m.check_time_step();
  m.time = state.time;
  m.steps = state.steps;
  m.shape_m.resize(m.shape == ShapeKind::ellipse ? n : 0);
  for (std::size_t i = 0; i < n; ++i) m.update_shape(i);
  m.wall_spring.assign(n * m.walls.size(), 0.0);
  m.wall_view.assign(n * m.walls.size(), ContactView{0, 0, 0, 0, 0, 0, 0});
  m.wall_touch.assign(n * m.walls.size(), 0);
  m.asleep.assign(n, 0);
  m.walls_frozen.assign(n, 0);
  if (!state.sleeping.empty()) {
    if (state.sleeping.size() != n)
      throw std::invalid_argument("janssen::md::System: argument state.sleeping is invalid: expected " +
                                  std::to_string(n) + " flags or none, got " + std::to_string(state.sleeping.size()));
    for (std::size_t i = 0; i < n; ++i) {
      if (!state.sleeping[i]) continue;
      if (s.vx[i] != 0.0 || s.vy[i] != 0.0 || s.omega[i] != 0.0)
        throw std::invalid_argument("janssen::md::System: argument state is invalid: sleeping particle " +
                                    std::to_string(i) + " has a non-zero velocity or spin");
      m.asleep[i] = 1;
      ++m.sleepers;
    }
  }
  m.rebuild();
  for (const ContactHistory& c : state.contacts) {
    if (c.i >= n) throw std::invalid_argument("janssen::md::System: state.contacts entry with particle index " +
                                              std::to_string(c.i) + " >= " + std::to_string(n));
    if (c.kind == ContactKind::particle_wall) {
      if (c.j >= m.walls.size())
        throw std::invalid_argument("janssen::md::System: state.contacts entry with wall id " +
                                    std::to_string(c.j) + " >= " + std::to_string(m.walls.size()));
      m.wall_spring[c.i * m.walls.size() + c.j] = c.tangential_displacement;
      continue;
    }
    const auto b = m.pair_j.begin() + m.start[c.i], e = m.pair_j.begin() + m.start[c.i + 1];
    const auto it = std::lower_bound(b, e, c.j);
    if (it == e || *it != c.j)
      throw std::invalid_argument("janssen::md::System: state.contacts pair (" + std::to_string(c.i) + ", " +
                                  std::to_string(c.j) + ") is not within the neighbour cutoff of the state");
    const std::size_t k = static_cast<std::size_t>(it - m.pair_j.begin());
    m.spring[k] = c.tangential_displacement;
    m.lambda[k] = c.lambda;
  }
  m.view_fresh = false;
}

System::~System() = default;
System::System(System&&) noexcept = default;
System& System::operator=(System&&) noexcept = default;

ShapeKind System::shape() const { return impl_->shape; }
const Material& System::material() const { return impl_->material; }
const Options& System::options() const { return impl_->options; }
void System::set_options(const Options& o) {
  Options old = impl_->options;
  impl_->options = o;
  try {
    impl_->configure();
  } catch (...) {
    impl_->options = old;
    impl_->configure();
    throw;
  }
  impl_->neighbours_valid = false;  // the skin may have changed
}
const std::vector<Wall>& System::walls() const { return impl_->walls; }
std::size_t System::size() const { return impl_->p.size(); }
const Particles& System::particles() const { return impl_->p; }
double System::time() const { return impl_->time; }
std::uint64_t System::steps() const { return impl_->steps; }
std::uint64_t System::neighbour_rebuilds() const { return impl_->rebuilds; }

std::size_t System::add_particle(const ParticleSpec& s) {
  const char* bad = nullptr;
  double val = 0;
  const double f[] = {s.x, s.y, s.angle, s.vx, s.vy, s.omega, s.a, s.b};
  const char* names[] = {"x", "y", "angle", "vx", "vy", "omega", "a", "b"};
  for (int k = 0; k < 8; ++k)
    if (!std::isfinite(f[k])) {
      bad = names[k];
      val = f[k];
    }
  if (bad)
    throw std::invalid_argument(std::string("janssen::md::System::add_particle: argument spec.") + bad + " = " +
                                num(val) + " is invalid: expected a finite value");
  if (!(s.b > 0 && s.a >= s.b))
    throw std::invalid_argument("janssen::md::System::add_particle: argument spec.(a, b) = (" + num(s.a) + ", " +
                                num(s.b) + ") is invalid: expected a >= b > 0");
  if (impl_->shape == ShapeKind::disk && s.a != s.b)
    throw std::invalid_argument("janssen::md::System::add_particle: argument spec.(a, b) = (" + num(s.a) + ", " +
                                num(s.b) + ") is invalid: expected a == b in a disk system");
  if (impl_->p.size() >= std::numeric_limits<std::uint32_t>::max() - 1)
    throw std::invalid_argument("janssen::md::System::add_particle: too many particles");
  Impl& m = *impl_;
  Particles& p = m.p;
  const double mass = m.material.mass;
  const double step_limit = pair_stable_time_step(m.material, s.a, s.b);
  if (step_limit < m.min_stable_step) {  // a stiffer shape: the time step must still be stable for it
    const double old = m.min_stable_step, old_tc = m.min_contact_time;
    m.min_stable_step = step_limit;
    m.min_contact_time = std::min(m.min_contact_time, pair_contact_time(m.material, s.a, s.b));
    try {
      m.check_time_step();
    } catch (const std::invalid_argument& e) {
      m.min_stable_step = old;
      m.min_contact_time = old_tc;
      throw std::invalid_argument(std::string("janssen::md::System::add_particle: argument spec.(a, b) = (") +
                                  num(s.a) + ", " + num(s.b) + ") is invalid for the time step: " + e.what());
    }
  }
  p.x.push_back(s.x);
  p.y.push_back(s.y);
  p.angle.push_back(s.angle);
  p.vx.push_back(s.vx);
  p.vy.push_back(s.vy);
  p.omega.push_back(s.omega);
  p.a.push_back(s.a);
  p.b.push_back(s.b);
  p.mass.push_back(mass);
  p.inertia.push_back(mass * (s.a * s.a + s.b * s.b) / 4.0);
  p.fx.push_back(0.0);
  p.fy.push_back(-mass * m.material.gravity);
  p.torque.push_back(0.0);
  if (m.shape == ShapeKind::ellipse) m.shape_m.push_back(shape_matrix(s.a, s.b, s.angle));
  for (std::size_t w = 0; w < m.walls.size(); ++w) {
    m.wall_spring.push_back(0.0);
    m.wall_view.push_back(ContactView{0, 0, 0, 0, 0, 0, 0});
    m.wall_touch.push_back(0);
  }
  m.asleep.push_back(0);
  m.walls_frozen.push_back(0);
  m.neighbours_valid = false;
  m.view_fresh = false;
  return p.size() - 1;
}

void System::set_velocity(std::size_t i, double vx, double vy, double omega) {
  if (i >= size())
    throw std::invalid_argument("janssen::md::System::set_velocity: argument i = " + std::to_string(i) +
                                " is invalid: expected < " + std::to_string(size()));
  if (!(std::isfinite(vx) && std::isfinite(vy) && std::isfinite(omega)))
    throw std::invalid_argument("janssen::md::System::set_velocity: arguments (vx, vy, omega) = (" + num(vx) + ", " +
                                num(vy) + ", " + num(omega) + ") are invalid: expected finite values");
  if (impl_->asleep[i])
    throw std::invalid_argument("janssen::md::System::set_velocity: argument i = " + std::to_string(i) +
                                " is invalid: the particle is asleep (wake it first)");
  impl_->p.vx[i] = vx;
  impl_->p.vy[i] = vy;
  impl_->p.omega[i] = omega;
  impl_->view_fresh = false;
}

void System::set_sleeping(std::size_t i, bool asleep) {
  Impl& m = *impl_;
  if (i >= size())
    throw std::invalid_argument("janssen::md::System::set_sleeping: argument i = " + std::to_string(i) +
                                " is invalid: expected < " + std::to_string(size()));
  if (bool(m.asleep[i]) == asleep) return;
  m.asleep[i] = asleep ? 1 : 0;
  if (asleep) {
    m.p.vx[i] = 0.0;
    m.p.vy[i] = 0.0;
    m.p.omega[i] = 0.0;
    ++m.sleepers;
  } else {
    --m.sleepers;
  }
  m.activity_valid = false;
  m.view_fresh = false;
}
bool System::sleeping(std::size_t i) const { return i < size() && impl_->asleep[i] != 0; }
void System::wake_all() {
  Impl& m = *impl_;
  if (m.sleepers == 0) return;
  std::fill(m.asleep.begin(), m.asleep.end(), std::uint8_t(0));
  m.sleepers = 0;
  m.activity_valid = false;
  m.view_fresh = false;
}
std::size_t System::sleeping_count() const { return impl_->sleepers; }
std::uint64_t System::engine_wakes() const { return impl_->wakes; }

void System::step(std::uint64_t n) {
  if (n == 0) return;
  if (impl_->shape == ShapeKind::disk)
    impl_->run<DiskShape>(n);
  else
    impl_->run<EllipseShape>(n);
  impl_->steps += n;
  impl_->time += static_cast<double>(n) * impl_->options.time_step;  // t = steps dt (no drift)
  impl_->view_fresh = true;
}

double System::translational_kinetic_energy() const {
  const Particles& p = impl_->p;
  double e = 0;
  for (std::size_t i = 0; i < p.size(); ++i) e += p.mass[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i]);
  return 0.5 * e;
}
double System::rotational_kinetic_energy() const {
  const Particles& p = impl_->p;
  double e = 0;
  for (std::size_t i = 0; i < p.size(); ++i) e += p.inertia[i] * p.omega[i] * p.omega[i];
  return 0.5 * e;
}
double System::kinetic_energy() const { return translational_kinetic_energy() + rotational_kinetic_energy(); }

std::vector<Contact> System::contacts() const {
  Impl& m = *impl_;
  const std::size_t n = m.p.size(), nw = m.walls.size();
  if (!m.view_fresh) {
    // Evaluate at the current state on copies of the springs: no record changes.
    if (!m.neighbours_valid) m.rebuild();
    std::vector<double> springs = m.spring, wsprings = m.wall_spring, lambdas = m.lambda;
    for (std::size_t k = 0; k < m.pair_i.size(); ++k) {
      if (m.shape == ShapeKind::disk)
        m.pair_kernel<DiskShape>(k, 0.0, &springs[k], false);
      else
        m.pair_kernel<EllipseShape>(k, 0.0, &springs[k], false);
    }
    for (std::size_t q = 0; q < n; ++q) {
      double fx, fy, t;
      if (m.shape == ShapeKind::disk)
        m.particle_forces<DiskShape>(q, 0.0, nw ? &wsprings[q * nw] : nullptr, fx, fy, t);
      else
        m.particle_forces<EllipseShape>(q, 0.0, nw ? &wsprings[q * nw] : nullptr, fx, fy, t);
    }
    m.lambda = lambdas;
    m.view_fresh = true;
  }
  std::vector<Contact> out;
  auto emit = [&](ContactKind kind, std::uint32_t i, std::uint32_t j, const ContactView& v, double xi, double lam) {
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
    out.push_back(c);
  };
  for (std::size_t k = 0; k < m.pair_i.size(); ++k)
    if (m.pair_touch[k])
      emit(ContactKind::particle_particle, m.pair_i[k], m.pair_j[k], m.pair_view[k], m.spring[k],
           m.shape == ShapeKind::ellipse ? m.lambda[k] : 0.5);
  for (std::size_t q = 0; q < n; ++q)
    for (std::size_t w = 0; w < nw; ++w)
      if (m.wall_touch[q * nw + w])
        emit(ContactKind::particle_wall, static_cast<std::uint32_t>(q), static_cast<std::uint32_t>(w),
             m.wall_view[q * nw + w], m.wall_spring[q * nw + w], 0.5);
  return out;
}

State System::state() const {
  const Impl& m = *impl_;
  State s;
  s.shape = m.shape;
  s.particles = m.p;
  s.time = m.time;
  s.steps = m.steps;
  if (m.sleepers > 0) s.sleeping = m.asleep;
  // Records that differ from the fresh-contact defaults (xi = 0, lambda = 0.5).
  for (std::size_t k = 0; k < m.pair_i.size(); ++k)
    if (m.spring[k] != 0.0 || m.lambda[k] != 0.5)
      s.contacts.push_back({ContactKind::particle_particle, m.pair_i[k], m.pair_j[k], m.spring[k], m.lambda[k]});
  const std::size_t nw = m.walls.size();
  for (std::size_t q = 0; q < m.p.size(); ++q)
    for (std::size_t w = 0; w < nw; ++w)
      if (m.wall_spring[q * nw + w] != 0.0)
        s.contacts.push_back({ContactKind::particle_wall, static_cast<std::uint32_t>(q),
                              static_cast<std::uint32_t>(w), m.wall_spring[q * nw + w], 0.5});
  return s;
}

double System::contact_time() const { return impl_->contact_time(); }
double System::max_stable_time_step() const { return impl_->options.max_time_step_fraction * impl_->min_stable_step; }

}  // namespace janssen::md
