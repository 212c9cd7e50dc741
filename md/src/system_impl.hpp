#pragma once
// System::Impl, private to janssen::md. Its members are defined by responsibility:
//   system.cpp       construction, configuration, particles, state, energies, time-step bounds
//   neighbours.cpp   the cell list and the Verlet half list (rebuild)
//   forces.cpp       the pair loop and contacts(); the kernels themselves in force_kernels.hpp
//   activity.cpp     sleeping particles: the awake/active/border lists and the wake rules
//   integrate.cpp    step(): the time loop and the three integrators
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "janssen/md/contact_geometry.hpp"
#include "janssen/md/contact_laws.hpp"
#include "janssen/md/system.hpp"

#include "check.hpp"

// The cheap part of the ellipse pair kernel is inlined into the force loop, the contact part kept
// out of line (docs/md.md, "Neighbours, threads, determinism").
#if defined(__GNUC__)
#define JANSSEN_MD_ALWAYS_INLINE inline __attribute__((always_inline))
#define JANSSEN_MD_NOINLINE __attribute__((noinline))
#else
#define JANSSEN_MD_ALWAYS_INLINE inline
#define JANSSEN_MD_NOINLINE
#endif

namespace janssen::md {

namespace detail {

// Shape policies: the kernels are instantiated once per shape, so the disk instantiation holds no
// ellipse code.
struct DiskShape {
  static constexpr bool is_ellipse = false;
};
struct EllipseShape {
  static constexpr bool is_ellipse = true;
};
// Kernel policy: a shape and a normal law, so that the law is chosen once per step() call and the
// pair loop holds no branch on it.
template <class Shape, NormalLaw L>
struct Kernel {
  static constexpr bool is_ellipse = Shape::is_ellipse;
  static constexpr NormalLaw law = L;
  // Per-contact overlap record: walton_braun eps_max, hertz the last overlap.
  static constexpr bool has_history = L != NormalLaw::linear;
};
using DiskLinear = Kernel<DiskShape, NormalLaw::linear>;
using DiskHertz = Kernel<DiskShape, NormalLaw::hertz>;
using DiskWaltonBraun = Kernel<DiskShape, NormalLaw::walton_braun>;
using EllipseLinear = Kernel<EllipseShape, NormalLaw::linear>;
using EllipseHertz = Kernel<EllipseShape, NormalLaw::hertz>;
using EllipseWaltonBraun = Kernel<EllipseShape, NormalLaw::walton_braun>;
// X(K) for every kernel policy K (explicit instantiations).
#define JANSSEN_MD_FOR_EACH_KERNEL(X)                                                                    \
  X(detail::DiskLinear) X(detail::DiskHertz) X(detail::DiskWaltonBraun) X(detail::EllipseLinear) \
      X(detail::EllipseHertz) X(detail::EllipseWaltonBraun)

// Four doubles on a 32-byte boundary (the wide disk kernel's particle rows).
struct alignas(32) Row4 {
  double v[4];
};
struct MoveArrays;  // disk_kernel_wide.hpp

// Per-pair result of the force loop: force on i and the torques on i and j.
struct PairForce {
  double fx, fy, ti, tj;
};
// What Contact reports, written only for touching pairs / walls.
struct ContactView {
  double nx, ny, cx, cy, overlap, fn, ft;
};

inline std::string num(double v) { return format_number(v); }

// The bounds of system.hpp's pair_contact_time / pair_stable_time_step for laws already made, and
// what the bound of the law rests on, for the error message (system.cpp).
double stable_time_step(const Material& material, const ContactLaws& laws, double a, double b);
double contact_time(const Material& material, const ContactLaws& laws, double a, double b);
std::string stability_basis(const Material& material, const ContactLaws& laws);

}  // namespace detail

struct System::Impl {
  using PairForce = detail::PairForce;
  using ContactView = detail::ContactView;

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
  std::vector<double> hist;               // normal-law history (walton_braun eps_max [m]); 0 when not touching
  std::vector<double> lambda;             // PW maximiser; 0.5 when bounding circles apart
  std::vector<PairForce> pair_force;
  std::vector<ContactView> pair_view;
  std::vector<std::uint32_t> pair_touch;  // not char: char stores alias everything
  std::vector<std::uint32_t> rev_start, rev_pair;  // pairs (k) where particle is j, sorted by i
  // Per particle q, 2 kGatherSlots pair indices: its first kGatherSlots pairs with partners below
  // (rev_pair order), then above (start order), padded with the records pair_force[np] (below) and
  // pair_force[np + 1] (above), whose terms leave a sum unchanged: gather_pair_forces_padded sums
  // a fixed count without a loop exit to mispredict.
  static constexpr std::uint32_t kGatherSlots = 4;
  std::vector<std::uint32_t> gather_slots;
  std::vector<double> x_build, y_build;
  double max_disp2 = 0;  // of the last drift, relative to the build positions

  // Wall records: index i * walls.size() + w.
  std::vector<double> wall_spring;
  std::vector<double> wall_hist;
  std::vector<ContactView> wall_view;
  std::vector<std::uint32_t> wall_touch;

  // configure(): pair_forces runs the AVX2 disk kernel (disk_kernel_wide.hpp): disks, linear law,
  // Options::wide_kernels and a CPU with AVX2.
  bool wide_disk_kernel = false;
  // configure(): pair_forces runs the AVX2 ellipse kernel (ellipse_kernel_wide.hpp): ellipses, linear
  // law, Options::wide_kernels and a CPU with AVX2.
  bool wide_ellipse_kernel = false;
  // configure(): the per-particle sums, half-kicks and drift four particles at a time (MoveArrays,
  // SumArrays): Options::wide_kernels and a CPU with AVX2, any shape and law.
  bool wide_moves = false;
  // Copies for the wide kernel, kept by run() while wide_disk_kernel: (x, y, a, 0) and (vx, vy, omega, 0).
  std::vector<detail::Row4> wide_pos, wide_vel;
  void fill_wide_rows();
  void set_wide_rows(std::size_t q) {
    wide_pos[q] = detail::Row4{{p.x[q], p.y[q], p.a[q], 0.0}};
    set_wide_velocity(q);
  }
  void set_wide_velocity(std::size_t q) { wide_vel[q] = detail::Row4{{p.vx[q], p.vy[q], p.omega[q], 0.0}}; }
  // The particle arrays (and the wide rows while wide_disk_kernel) for the wide moves.
  detail::MoveArrays move_arrays(double dt, double half);

  // Particles that touch no wall before the next rebuild: every wall at least a + skin away at the
  // build positions (a particle moves at most skin/2 between rebuilds) and their wall records clear
  // (+0.0, not touching), so that forces_and_kick may skip their walls. Marked by run() after a rebuild.
  std::vector<std::uint8_t> wall_far;
  bool wall_far_stale = true;
  void mark_far_walls();

  bool view_fresh = false;  // pair/wall views belong to the last force evaluation of the state

  std::vector<double> thread_max;  // per-thread scratch, padded to 8 doubles against false sharing
  // rebuild() scratch (swapped with the live arrays)
  std::vector<std::uint32_t> sc_start, sc_j, sc_i, sc_cell_of, sc_cell_start, sc_items, sc_touch;
  std::vector<double> sc_spring, sc_hist, sc_lambda;
  std::vector<PairForce> sc_force;
  std::vector<ContactView> sc_view;
  std::vector<std::uint8_t> sc_frozen;
  std::vector<std::uint8_t> sc_moved;
  std::vector<std::uint32_t> sc_fill, sc_moved_list, sc_found_lo, sc_found_hi, sc_found_start, sc_found;
  std::vector<std::uint32_t> sc_old;  // per new pair: its index in the last list, or absent_pair
  static constexpr std::uint32_t absent_pair = 0xffffffffu;
  double build_skin = 0;  // the skin of the last build

  // Sleeping particles (System::set_sleeping). The lists below follow asleep and the pair list;
  // activity_valid = false after either changes.
  std::vector<std::uint8_t> asleep;        // per particle, 1 = asleep
  std::size_t sleepers = 0;
  std::uint64_t wakes = 0;                 // engine wakes (diagnostics)
  bool activity_valid = false;
  // Unordered (every loop over them does per-item work that no other item reads, so the order
  // cannot change a result); *_pos: an item's position in its list, 0xffffffff when not in it.
  std::vector<std::uint32_t> awake;        // awake particles
  std::vector<std::uint32_t> active;       // pairs with an awake particle
  std::vector<std::uint32_t> border;       // sleeping particles with an awake Verlet partner
  std::vector<std::uint32_t> awake_pos, active_pos, border_pos;
  std::vector<std::uint8_t> pair_frozen;   // pair of two sleepers whose at-rest force is in pair_force
  std::vector<std::uint8_t> walls_frozen;  // sleeper whose at-rest wall views are in wall_view
  std::vector<std::uint8_t> wake_flag;     // per border entry
  std::vector<double> wake_fx, wake_fy, wake_t;  // per border entry: the net force now
  // Incremental upkeep of the lists above (update_activity): awake ends per pair, awake Verlet
  // partners per particle, and the particles set_sleeping changed since.
  std::vector<std::uint8_t> pair_awake_ends;
  std::vector<std::uint32_t> awake_partners;
  std::vector<std::uint32_t> activity_changes, touched_pairs, touched_particles;
  std::vector<double> wall_scratch, wall_hist_scratch;

  // Shortest pair contact time and Verlet limit over the particles added so far (disk values while empty).
  double min_contact_time = 0, min_stable_step = 0;
  double contact_time() const { return min_contact_time; }

  // Calls f(K{}) with the kernel policy K of this system's shape and normal law.
  template <class F>
  void with_kernel(F&& f) {
    const auto by_law = [&](auto shape_tag) {
      using Shape = decltype(shape_tag);
      switch (laws.normal_law) {
        case NormalLaw::hertz: f(detail::Kernel<Shape, NormalLaw::hertz>{}); break;
        case NormalLaw::walton_braun: f(detail::Kernel<Shape, NormalLaw::walton_braun>{}); break;
        default: f(detail::Kernel<Shape, NormalLaw::linear>{}); break;
      }
    };
    if (shape == ShapeKind::disk) by_law(detail::DiskShape{});
    else by_law(detail::EllipseShape{});
  }

  // system.cpp
  void check_time_step() const;
  void configure();
  void update_shape(std::size_t i) {
    if (shape == ShapeKind::ellipse) shape_m[i] = shape_matrix(p.a[i], p.b[i], p.angle[i]);
  }
  void restore_records(const State& state);

  // neighbours.cpp
  void rebuild();
  void build_cells(int& nx, int& ny);
  template <class F>
  void for_cell_neighbours(std::size_t i, int nx, int ny, F&& f) const;
  bool within_cutoff(std::uint32_t i, std::uint32_t j, double skin) const;
  void find_pairs(std::vector<std::uint32_t>& nstart, std::vector<std::uint32_t>& nj);
  bool find_pairs_of_moved(std::vector<std::uint32_t>& nstart, std::vector<std::uint32_t>& nj);
  void map_old_pairs(const std::vector<std::uint32_t>& nstart, const std::vector<std::uint32_t>& nj);
  void carry_records(std::vector<std::uint32_t>& nstart, std::vector<std::uint32_t>& nj);
  void index_partners();

  // force_kernels.hpp (inline: the loops of forces.cpp, activity.cpp and integrate.cpp inline them)
  // spring_k, hist_k: the pair's records (or copies of them); hist_k is touched only by laws with
  // a history (Kernel::has_history).
  template <class S>
  void pair_kernel(std::size_t k, double dt, double* spring_k, double* hist_k, bool write_records);
  template <class S>
  JANSSEN_MD_NOINLINE void ellipse_pair_past_rejection(std::size_t k, double dt, double* spring_k, double* hist_k,
                                                       bool write_records, double rx, double ry, double d2,
                                                       double l0, const PwMatrix& G0);
  template <class S>
  JANSSEN_MD_ALWAYS_INLINE void clear_pair(std::size_t k, double* spring_k, double* hist_k);
  template <class S>
  JANSSEN_MD_ALWAYS_INLINE void pair_force_from(std::size_t k, std::uint32_t i, std::uint32_t j,
                                                const ContactGeometry& g, double dt, double* spring_k,
                                                double* hist_k);
  JANSSEN_MD_ALWAYS_INLINE void gather_pair_forces(std::size_t q, double& fx_out, double& fy_out,
                                                   double& t_out) const;
  JANSSEN_MD_ALWAYS_INLINE void gather_pair_forces_padded(std::size_t q, double& fx_out, double& fy_out,
                                                          double& t_out) const;
  template <class S>
  JANSSEN_MD_ALWAYS_INLINE void add_wall_forces(std::size_t q, double dt, double* wall_spring_q, double* wall_hist_q,
                                                double& fx, double& fy, double& t);
  template <class S>
  void particle_forces(std::size_t q, double dt, double* wall_spring_q, double* wall_hist_q, double& fx_out,
                       double& fy_out, double& t_out);
  // forces_and_kick's net force: the padded pair sums, gravity and (unless wall_far) the walls, stored
  // in p.fx, p.fy, p.torque.
  template <class S>
  JANSSEN_MD_ALWAYS_INLINE void store_particle_force(std::size_t q, double dt);
  // Velocity Verlet's half-kick v += F dt/2m, omega += T dt/2I from the stored force.
  JANSSEN_MD_ALWAYS_INLINE void half_kick(std::size_t q, double half);
  // The normal laws of kernel S between particles and against walls.
  template <class S>
  const auto& pair_normal() const {
    if constexpr (S::law == NormalLaw::linear) return laws.linear;
    else if constexpr (S::law == NormalLaw::hertz) return laws.hertz_pair;
    else return laws.walton_braun;
  }
  template <class S>
  const auto& wall_normal() const {
    if constexpr (S::law == NormalLaw::linear) return laws.linear;
    else if constexpr (S::law == NormalLaw::hertz) return laws.hertz_wall;
    else return laws.walton_braun;
  }
  void stored_force(std::size_t q, double& fx_out, double& fy_out, double& t_out) const;

  // forces.cpp
  template <class S>
  void pair_forces(double dt);  // inside a parallel region: every active pair
  template <class S>
  void evaluate_views();        // contacts() before any step: forces at the state, records unchanged

  // activity.cpp
  template <class S>
  void refresh_activity();
  template <class S>
  void update_activity();  // after activity_changes only (the pair list unchanged): same lists as refresh_activity
  template <class S>
  void settle_touched();
  void wake_rule_scan(double wake_g, double wake_v2);  // inside a parallel region: every border sleeper
  template <class S>
  void apply_wakes();                                  // inside a parallel region, after wake_rule_scan

  // integrate.cpp
  template <class S>
  void run(std::uint64_t nsteps);
  static constexpr int kShapeBlock = 8;  // kick_drift's batch of shape matrices
  template <class S>
  void kick_drift(double dt, double half, double& my_max);  // velocity Verlet's first half
  template <class S>
  void forces_and_kick(double dt, double half, double& my_max);
  template <class S>
  void forces_and_kick_wide(double dt, double half);
  double thread_max_disp2(int nthreads) const;
  void check_finite(std::uint64_t nsteps) const;
};

}  // namespace janssen::md
