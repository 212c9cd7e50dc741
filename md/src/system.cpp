// System: construction and configuration, particles, the saved state, energies and the time-step
// bounds. The neighbour list, force loop, sleeping and integrators: see system_impl.hpp.
#include "janssen/md/system.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "disk_kernel_wide.hpp"
#include "system_impl.hpp"

namespace janssen::md {

using detail::num;
using ContactView = detail::ContactView;

namespace {

// Velocity-Verlet limit of x'' + g x' + w^2 x = 0 (g from the half-step velocity):
// dt < 2/w (sqrt(1 + z^2) - z), z = g / (2 w).
double damped_verlet_limit(double w2, double g) {
  const double w = std::sqrt(w2), z = g / (2 * w);
  return 2 / w * (std::sqrt(1 + z * z) - z);
}

// The normal stiffness and damping each law's stability bound takes [N/m, kg/s]: linear k, nu;
// hertz the tangent stiffness (3/2) k_h eps_max^(1/2) and the Tsuji damping eta eps_max^(1/4) at the
// largest expected overlap eps_max = Material::hertz_max_overlap; walton_braun the unloading k2
// (no viscous damping). kt: the tangential spring at that overlap.
struct BoundStiffness {
  double kn, nu_pair, nu_wall, kt;
};
BoundStiffness bound_stiffness(const Material& mt, const ContactLaws& L) {
  switch (L.normal_law) {
    case NormalLaw::hertz: {
      const double e = mt.hertz_max_overlap, kn = 1.5 * L.hertz_pair.stiffness * std::sqrt(e), q = std::sqrt(std::sqrt(e));
      return {kn, L.hertz_pair.damping * q, L.hertz_wall.damping * q, L.hertz_pair.tangential_ratio * kn};
    }
    case NormalLaw::walton_braun:
      return {L.walton_braun.unloading, 0.0, 0.0, L.walton_braun.tangential_stiffness};
    default:
      return {L.linear.stiffness, L.linear.damping, L.linear.damping, L.linear.tangential_stiffness};
  }
}

// The inverse effective masses of a pair of congruent particles and of one against a wall, for the
// normal (lever a - b) and the tangential (lever a) modes [1/kg].
struct InverseMasses {
  double pn, pt, wn, wt;
};
InverseMasses inverse_masses(const Material& mt, double a, double b) {
  const double m = mt.mass, I = m * (a * a + b * b) / 4;
  const double ln2 = (a - b) * (a - b), lt2 = a * a;  // lever arms^2: normal force <= a - b, tangential <= a
  return {2 / m + 2 * ln2 / I, 2 / m + 2 * lt2 / I, 1 / m + ln2 / I, 1 / m + lt2 / I};
}

}  // namespace

namespace detail {

double stable_time_step(const Material& mt, const ContactLaws& L, double a, double b) {
  const BoundStiffness s = bound_stiffness(mt, L);
  const InverseMasses r = inverse_masses(mt, a, b);
  return std::min({damped_verlet_limit(s.kn * r.pn, s.nu_pair * r.pn),
                   damped_verlet_limit(s.kt * r.pt, L.pair_tangential.damping * r.pt),
                   damped_verlet_limit(s.kn * r.wn, s.nu_wall * r.wn),
                   damped_verlet_limit(s.kt * r.wt, L.wall_tangential.damping * r.wt)});
}

double contact_time(const Material& mt, const ContactLaws& L, double a, double b) {
  const double pn = inverse_masses(mt, a, b).pn;
  if (L.normal_law == NormalLaw::walton_braun)  // half a period on each branch
    return M_PI / 2 * (1 / std::sqrt(L.walton_braun.loading * pn) + 1 / std::sqrt(L.walton_braun.unloading * pn));
  return M_PI / std::sqrt(bound_stiffness(mt, L).kn * pn);
}

std::string stability_basis(const Material& mt, const ContactLaws& L) {
  const BoundStiffness s = bound_stiffness(mt, L);
  switch (L.normal_law) {
    case NormalLaw::hertz:
      return "normal law hertz: stiffness (3/2) k_h eps_max^(1/2) = " + num(s.kn) +
             " N/m at Material::hertz_max_overlap eps_max = " + num(mt.hertz_max_overlap) + " m";
    case NormalLaw::walton_braun:
      return "normal law walton_braun: unloading stiffness k2 = k1 / restitution^2 = " + num(s.kn) + " N/m";
    default: return "normal law linear: stiffness k = " + num(s.kn) + " N/m";
  }
}

}  // namespace detail

void System::Impl::check_time_step() const {
  if (options.allow_unstable_time_step) return;
  const double limit = options.max_time_step_fraction * min_stable_step;
  if (options.time_step > limit)
    throw std::invalid_argument(
        "janssen::md::System: Options::time_step = " + num(options.time_step) +
        " s is unstable: expected <= max_time_step_fraction * (Verlet limit of the stiffest damped contact mode, " +
        num(min_stable_step) + " s) = " + num(limit) + " s (" + detail::stability_basis(material, laws) +
        "; contact time " + num(contact_time()) + " s); set Options::allow_unstable_time_step = true to override");
}
void System::Impl::configure() {
  material.validate();
  options.validate();
  laws = make_contact_laws(material, options);
  wide_disk_kernel = options.wide_kernels && shape == ShapeKind::disk && laws.normal_law == NormalLaw::linear &&
                     detail::cpu_has_avx2();
  wide_ellipse_kernel = options.wide_kernels && shape == ShapeKind::ellipse &&
                        laws.normal_law == NormalLaw::linear && detail::cpu_has_avx2();
  wide_moves = options.wide_kernels && detail::cpu_has_avx2();
  // The bounds over the particles present (a = b = 1 while empty; the disk values do not depend on size).
  min_contact_time = detail::contact_time(material, laws, 1.0, 1.0);
  min_stable_step = detail::stable_time_step(material, laws, 1.0, 1.0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    min_contact_time = std::min(min_contact_time, detail::contact_time(material, laws, p.a[i], p.b[i]));
    min_stable_step = std::min(min_stable_step, detail::stable_time_step(material, laws, p.a[i], p.b[i]));
  }
  for (std::size_t w = 0; w < walls.size(); ++w) {
    const double nn = walls[w].nx * walls[w].nx + walls[w].ny * walls[w].ny;
    if (!(std::fabs(nn - 1.0) < 1e-12) || !std::isfinite(walls[w].offset))
      throw std::invalid_argument("janssen::md::System: argument walls[" + std::to_string(w) +
                                  "] is invalid: expected a unit normal (|n|^2 = " + num(nn) +
                                  ") and a finite offset (" + num(walls[w].offset) + ")");
  }
  check_time_step();
}

double pair_contact_time(const Material& material, double a, double b, const Options& options) {
  material.validate();
  return detail::contact_time(material, make_contact_laws(material, options), a, b);
}

bool wide_kernels_supported() { return detail::cpu_has_avx2(); }

double pair_stable_time_step(const Material& material, double a, double b, const Options& options) {
  material.validate();
  return detail::stable_time_step(material, make_contact_laws(material, options), a, b);
}

System::System(ShapeKind shape, const Material& material, const Options& options, std::vector<Wall> walls)
    : impl_(new Impl{}) {
  impl_->shape = shape;
  impl_->material = material;
  impl_->options = options;
  impl_->walls = std::move(walls);
  impl_->configure();
}

// The contact records of a state, after the first rebuild: pair records into the Verlet list,
// wall springs into their slots.
void System::Impl::restore_records(const State& state) {
  const std::size_t n = p.size();
  for (const ContactHistory& c : state.contacts) {
    if (c.i >= n) throw std::invalid_argument("janssen::md::System: state.contacts entry with particle index " +
                                              std::to_string(c.i) + " >= " + std::to_string(n));
    if (c.kind == ContactKind::particle_wall) {
      if (c.j >= walls.size())
        throw std::invalid_argument("janssen::md::System: state.contacts entry with wall id " +
                                    std::to_string(c.j) + " >= " + std::to_string(walls.size()));
      wall_spring[c.i * walls.size() + c.j] = c.tangential_displacement;
      wall_hist[c.i * walls.size() + c.j] = c.overlap_history;
      continue;
    }
    const auto b = pair_j.begin() + start[c.i], e = pair_j.begin() + start[c.i + 1];
    const auto it = std::lower_bound(b, e, c.j);
    if (it == e || *it != c.j)
      throw std::invalid_argument("janssen::md::System: state.contacts pair (" + std::to_string(c.i) + ", " +
                                  std::to_string(c.j) + ") is not within the neighbour cutoff of the state");
    const std::size_t k = static_cast<std::size_t>(it - pair_j.begin());
    spring[k] = c.tangential_displacement;
    hist[k] = c.overlap_history;
    lambda[k] = c.lambda;
  }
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
    m.min_contact_time = std::min(m.min_contact_time, detail::contact_time(m.material, m.laws, s.a[i], s.b[i]));
    m.min_stable_step = std::min(m.min_stable_step, detail::stable_time_step(m.material, m.laws, s.a[i], s.b[i]));
  }
  m.check_time_step();
  m.time = state.time;
  m.steps = state.steps;
  m.shape_m.resize(m.shape == ShapeKind::ellipse ? n : 0);
  for (std::size_t i = 0; i < n; ++i) m.update_shape(i);
  m.wall_spring.assign(n * m.walls.size(), 0.0);
  m.wall_hist.assign(n * m.walls.size(), 0.0);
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
  m.restore_records(state);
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
  const double step_limit = detail::stable_time_step(m.material, m.laws, s.a, s.b);
  if (step_limit < m.min_stable_step) {  // a stiffer shape: the time step must still be stable for it
    const double old = m.min_stable_step, old_tc = m.min_contact_time;
    m.min_stable_step = step_limit;
    m.min_contact_time = std::min(m.min_contact_time, detail::contact_time(m.material, m.laws, s.a, s.b));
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
    m.wall_hist.push_back(0.0);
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
State System::state() const {
  const Impl& m = *impl_;
  State s;
  s.shape = m.shape;
  s.particles = m.p;
  s.time = m.time;
  s.steps = m.steps;
  if (m.sleepers > 0) s.sleeping = m.asleep;
  // Records that differ from the fresh-contact defaults (xi = 0, lambda = 0.5, eps_max = 0).
  for (std::size_t k = 0; k < m.pair_i.size(); ++k)
    if (m.spring[k] != 0.0 || m.lambda[k] != 0.5 || m.hist[k] != 0.0)
      s.contacts.push_back(
          {ContactKind::particle_particle, m.pair_i[k], m.pair_j[k], m.spring[k], m.lambda[k], m.hist[k]});
  const std::size_t nw = m.walls.size();
  for (std::size_t q = 0; q < m.p.size(); ++q)
    for (std::size_t w = 0; w < nw; ++w) {
      const std::size_t slot = q * nw + w;
      if (m.wall_spring[slot] != 0.0 || m.wall_hist[slot] != 0.0)
        s.contacts.push_back({ContactKind::particle_wall, static_cast<std::uint32_t>(q),
                              static_cast<std::uint32_t>(w), m.wall_spring[slot], 0.5, m.wall_hist[slot]});
    }
  return s;
}

double System::contact_time() const { return impl_->contact_time(); }
double System::max_stable_time_step() const { return impl_->options.max_time_step_fraction * impl_->min_stable_step; }

}  // namespace janssen::md
