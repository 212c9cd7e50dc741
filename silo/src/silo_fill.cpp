#include "janssen/silo/silo_fill.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include <Random123/philox.h>

#include "janssen/md/particles.hpp"
#include "janssen/md/walls.hpp"
#include "janssen/silo/measure.hpp"

#include "check.hpp"

namespace janssen::silo {

namespace {

void require(bool ok, const char* field, double value, const char* constraint) {
  if (!ok) detail::bad("janssen::silo::SiloFillOptions", std::string("field ") + field, value, constraint);
}

bool pos(double v) { return std::isfinite(v) && v > 0; }
bool nonneg(double v) { return std::isfinite(v) && v >= 0; }

}  // namespace

void SiloFillOptions::validate() const {
  require(pos(half_width), "half_width", half_width, "a finite value > 0 [m]");
  require(std::isfinite(aspect) && aspect >= 1, "aspect", aspect, "a finite value >= 1");
  require(pos(ab_product), "ab_product", ab_product, "a finite value > 0 [m^2]");
  require(particles >= 1, "particles", double(particles), "at least 1");
  require(nonneg(target_height), "target_height", target_height, "a finite value >= 0 (units of R; 0: off)");
  require(std::isfinite(release_gap) && release_gap > 1, "release_gap", release_gap, "a finite value > 1");
  require(nonneg(release_jitter), "release_jitter", release_jitter, "a finite value >= 0");
  require(release_mode == ReleaseMode::point || release_mode == ReleaseMode::rain, "release_mode",
          double(int(release_mode)), "point (0) or rain (1)");
  require(nonneg(release_span), "release_span", release_span, "a finite value >= 0 [m]");
  require(release_sources >= 1, "release_sources", double(release_sources), "at least 1");
  require(nonneg(release_speed), "release_speed", release_speed, "a finite value >= 0 [m/s]");
  require(nonneg(release_spin), "release_spin", release_spin, "a finite value >= 0 [rad/s]");
  require(pos(ke_per_particle), "ke_per_particle", ke_per_particle, "a finite value > 0 [J]");
  require(pos(ke_max), "ke_max", ke_max, "a finite value > 0 [J]");
  require(pos(check_interval), "check_interval", check_interval, "a finite value > 0 [s]");
  require(nonneg(min_drop_interval), "min_drop_interval", min_drop_interval, "a finite value >= 0 [s]");
  require(pos(max_drop_interval) && max_drop_interval >= min_drop_interval, "max_drop_interval", max_drop_interval,
          "a finite value > 0 and >= min_drop_interval [s]");
  require(pos(fill_time_step) && fill_time_step <= check_interval, "fill_time_step", fill_time_step,
          "a finite value > 0 and <= check_interval [s]");
  require(pos(relax_time_step) && relax_time_step <= check_interval, "relax_time_step", relax_time_step,
          "a finite value > 0 and <= check_interval [s]");
  require(pos(relax_ke_per_particle), "relax_ke_per_particle", relax_ke_per_particle, "a finite value > 0 [J]");
  require(pos(relax_ke_max), "relax_ke_max", relax_ke_max, "a finite value > 0 [J]");
  require(pos(relax_force_ratio), "relax_force_ratio", relax_force_ratio, "a finite value > 0");
  require(relax_quiet_checks >= 1, "relax_quiet_checks", double(relax_quiet_checks), "at least 1");
  require(nonneg(relax_min_time), "relax_min_time", relax_min_time, "a finite value >= 0 [s]");
  require(pos(relax_max_time) && relax_max_time >= relax_min_time, "relax_max_time", relax_max_time,
          "a finite value > 0 and >= relax_min_time [s]");
  require(pos(sleep_depth), "sleep_depth", sleep_depth, "a finite value > 0 (units of a)");
  require(pos(sleep_ke), "sleep_ke", sleep_ke, "a finite value > 0 [J]");
  require(nonneg(sleep_force_ratio), "sleep_force_ratio", sleep_force_ratio, "a finite value >= 0 (0: no force test)");
  require(threads >= 1, "threads", double(threads), "at least 1");
  // The drip must fit between the walls: the release point needs 2a of room, in each lane of 2R / K.
  const double a = std::sqrt(ab_product * aspect);
  require(2 * half_width > 2 * a * (1 + release_jitter), "half_width", half_width,
          "a silo wider than the particle's major axis 2a (1 + release_jitter)");
  const double lane = 2 * half_width / double(std::max<std::uint64_t>(1, release_sources));
  if (release_sources > 1)
    require(lane > 2 * a * (1 + release_jitter), "release_sources", double(release_sources),
            "lanes 2R / release_sources wider than the particle's major axis 2a (1 + release_jitter)");
  if (release_mode == ReleaseMode::rain)
    require(release_span + 2 * a * (1 + release_jitter) < lane, "release_span", release_span,
            "a rain span that leaves 2a (1 + release_jitter) of room in its lane, 2R / release_sources wide [m]");
}

double ellipse_half_height(double a, double b, double angle) {
  const double s = std::sin(angle), c = std::cos(angle);
  return std::sqrt(a * a * s * s + b * b * c * c);
}

namespace {

constexpr double pi = 3.141592653589793238462643383279502884;

// Uniform in [0, 1) from the top 53 bits.
double unit(std::uint64_t u) { return double(u >> 11) * 0x1.0p-53; }

md::Options engine_for(const md::Options& base, const SiloFillOptions& f, double dt) {
  md::Options o = base;
  o.time_step = dt;
  o.threads = f.threads;
  o.allow_unstable_time_step = base.allow_unstable_time_step || f.allow_unstable_time_step;
  return o;
}

std::uint64_t steps_per_check(double interval, double dt) {
  return std::max<std::uint64_t>(1, std::uint64_t(std::llround(interval / dt)));
}

}  // namespace

// Per-particle values cached against the inputs they came from (a sleeper keeps its angle and its
// stored force, so its half height and |F| are computed once per sleep, not at every check). A
// value is reused only when its inputs compare equal, so every figure is the one computed afresh.
struct HalfHeightMemo {
  double angle = std::nan(""), value = 0;  // NaN: never equal, so the first use computes
};
struct ForceMemo {
  double fx = std::nan(""), fy = 0, norm = 0, ratio = 0;  // norm = |F| [N], ratio = |F| / (m g)
};

struct SiloFill::Impl {
  SiloFillOptions opt;
  md::Options engine;
  md::System sys;
  FillProgress prog;
  double a = 0, b = 0;
  std::size_t last_index = 0;
  mutable std::vector<HalfHeightMemo> half_height_memo;
  mutable std::vector<ForceMemo> force_memo;
  mutable double mass_sum = 0;  // sum m_i over mass_count particles (check_energy's quick test)
  mutable std::size_t mass_count = 0;

  // The memos sized to the particles (call before half_height / force).
  void size_memos() const {
    const std::size_t n = sys.size();
    if (half_height_memo.size() < n) half_height_memo.resize(n);
    if (force_memo.size() < n) force_memo.resize(n);
  }
  double half_height(const md::Particles& p, std::size_t i) const {
    HalfHeightMemo& m = half_height_memo[i];
    if (!(p.angle[i] == m.angle)) m = {p.angle[i], ellipse_half_height(p.a[i], p.b[i], p.angle[i])};
    return m.value;
  }
  const ForceMemo& force(const md::Particles& p, std::size_t i, double g) const {
    ForceMemo& m = force_memo[i];
    if (!(p.fx[i] == m.fx && p.fy[i] == m.fy)) {
      const double norm = std::hypot(p.fx[i], p.fy[i]);
      m = {p.fx[i], p.fy[i], norm, norm / (p.mass[i] * g)};
    }
    return m;
  }

  Impl(const SiloFillOptions& o, const md::Options& e, md::System s)
      : opt(o), engine(e), sys(std::move(s)) {
    std::tie(a, b) = md::semi_axes_for_aspect(o.aspect, o.ab_product);
  }

  // Per-particle kinetic energies: total and maximum; the last particle's; max |F_i| / (m_i g).
  void kinetic(double& total, double& max, double& last, double& force_ratio, double& mean_force_ratio) const {
    const md::Particles& p = sys.particles();
    const double g = sys.material().gravity;
    size_memos();
    total = 0;
    max = 0;
    last = 0;
    force_ratio = 0;
    mean_force_ratio = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double e = 0.5 * p.mass[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i]) + 0.5 * p.inertia[i] * p.omega[i] * p.omega[i];
      total += e;
      max = std::max(max, e);
      if (i + 1 == p.size()) last = e;
      const double r = force(p, i, g).ratio;
      force_ratio = std::max(force_ratio, r);
      mean_force_ratio += r;
    }
    if (p.size() > 0) mean_force_ratio /= double(p.size());
  }

  // Energy guard: no particle can hold more than its potential energy at the release height plus
  // the release energy, E_i <= m_i g H + m_i v_r^2 + I_i w_r^2 / 2 with H = top() + (gap + 1) a, a
  // above the centre height top() + gap a at which drop() releases (v_r, w_r: release_speed,
  // release_spin). A total kinetic energy above 10 sum_i E_i, or not finite, means the integration
  // is injecting energy: std::runtime_error naming the time step.
  void check_energy(double total, double dt) const {
    const md::Particles& p = sys.particles();
    const double g = sys.material().gravity;
    const double height = top() + (opt.release_gap + 1) * a;
    // bound >= g H sum m_i (height > 0): well below that, the sum below cannot be exceeded.
    if (mass_count != p.size()) {
      mass_sum = 0;
      for (std::size_t i = 0; i < p.size(); ++i) mass_sum += p.mass[i];
      mass_count = p.size();
    }
    if (total <= 9 * g * height * mass_sum) return;
    double bound = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
      bound += p.mass[i] * g * height + p.mass[i] * opt.release_speed * opt.release_speed +
               0.5 * p.inertia[i] * opt.release_spin * opt.release_spin;
    if (total <= 10 * bound) return;
    char msg[640];
    std::snprintf(msg, sizeof msg,
                  "janssen::silo::SiloFill: kinetic energy %.6g J at t = %.6g s exceeds 10 x the energy the %zu particles "
                  "can have gained (%.6g J): the integration is unstable; the likely cause is the time step %.6g s "
                  "against the stability limit %.6g s (max_time_step_fraction x md::pair_stable_time_step; contact time %.6g s)%s",
                  total, sys.time(), p.size(), bound, dt, sys.max_stable_time_step(), sys.contact_time(),
                  opt.allow_unstable_time_step || engine.allow_unstable_time_step
                      ? "; allow_unstable_time_step skipped the engine's check"
                      : "");
    throw std::runtime_error(msg);
  }

  // Highest particle point (the floor y = 0 when empty).
  double top() const {
    const md::Particles& p = sys.particles();
    double t = 0;
    size_memos();
    for (std::size_t i = 0; i < p.size(); ++i) t = std::max(t, p.y[i] + half_height(p, i));
    return t;
  }

  // Top surface H of measure.hpp (columns of width 2a across the silo) [m].
  double surface() const {
    const md::Particles& p = sys.particles();
    std::vector<double> tops(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) tops[i] = p.y[i] + ellipse_half_height(p.a[i], p.b[i], p.angle[i]);
    return top_surface_height(p.x, tops, -opt.half_width, opt.half_width, a, 0.0);
  }

  // The sleep rule of SiloFillOptions::sleep (state only, no history).
  void put_to_sleep() {
    const md::Particles& p = sys.particles();
    const double below = top() - opt.sleep_depth * a, g = sys.material().gravity;
    const std::vector<std::uint8_t>& asleep = sys.sleeping_flags();
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (asleep[i] || !(p.y[i] < below)) continue;
      const double e = 0.5 * p.mass[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i]) + 0.5 * p.inertia[i] * p.omega[i] * p.omega[i];
      if (e < opt.sleep_ke &&
          (opt.sleep_force_ratio == 0 || force(p, i, g).norm < opt.sleep_force_ratio * p.mass[i] * g)) {
        sys.set_sleeping(i, true);
        ++prog.slept;
      }
    }
    prog.sleeping = sys.sleeping_count();
  }

  // Highest point of the particles whose centre lies within 2a of x (the floor y = 0 when none).
  double top_near(double x) const {
    const md::Particles& p = sys.particles();
    double t = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (std::abs(p.x[i] - x) < 2 * a) t = std::max(t, p.y[i] + ellipse_half_height(p.a[i], p.b[i], p.angle[i]));
    return t;
  }

  // One release: a particle at each of the K sources (fewer when the count runs out).
  void drop() {
    const std::uint64_t k_sources = opt.release_sources;
    const double global_top = k_sources == 1 ? top() : 0.0;
    const double lane = 2 * opt.half_width / double(k_sources);
    for (std::uint64_t k = 0; k < k_sources && prog.dropped < opt.particles; ++k) {
      using rng = r123::Philox4x64;
      const rng::key_type key = {{opt.seed, md::streams::silo_drop}};
      const rng::ctr_type c0 = {{prog.dropped, 0, 0, 0}}, c1 = {{prog.dropped, 1, 0, 0}};
      rng gen;
      const rng::ctr_type r0 = gen(c0, key), r1 = gen(c1, key);
      md::ParticleSpec spec;
      spec.a = a;
      spec.b = b;
      spec.x = opt.release_jitter * a * (2 * unit(r1[0]) - 1);
      if (k_sources > 1) spec.x += -opt.half_width + (double(k) + 0.5) * lane;
      if (opt.release_mode == ReleaseMode::rain) spec.x += opt.release_span * (unit(r1[1]) - 0.5);
      spec.y = (k_sources == 1 ? global_top : top_near(spec.x)) + opt.release_gap * a;
      spec.vx = opt.release_speed * (2 * unit(r0[0]) - 1);
      spec.vy = opt.release_speed * (2 * unit(r0[1]) - 1);
      spec.omega = opt.release_spin * (2 * unit(r0[2]) - 1);
      spec.angle = (opt.random_orientation && a != b) ? pi * unit(r0[3]) : 0.0;
      last_index = sys.add_particle(spec);
      ++prog.dropped;
    }
    prog.last_drop_time = sys.time();
  }

  void start_relaxation() {
    sys.wake_all();
    prog.sleeping = 0;
    sys.set_options(engine_for(engine, opt, opt.relax_time_step));
    if (!opt.keep_velocities_at_restart)
      for (std::size_t i = 0; i < sys.size(); ++i) sys.set_velocity(i, 0, 0, 0);
    prog.phase = FillPhase::relaxing;
    prog.relax_start_time = sys.time();
  }

  // One chunk of check_interval, then the trigger. Returns false when done.
  bool advance() {
    if (prog.phase == FillPhase::done) return false;
    const double dt = prog.phase == FillPhase::dropping ? opt.fill_time_step : opt.relax_time_step;
    sys.step(steps_per_check(opt.check_interval, dt));
    double total, max, last, force_ratio, mean_force_ratio;
    kinetic(total, max, last, force_ratio, mean_force_ratio);
    check_energy(total, dt);
    const double n = double(std::max<std::size_t>(1, sys.size()));
    prog.time = sys.time();
    prog.steps = sys.steps();
    prog.kinetic_energy = total;
    prog.max_particle_kinetic_energy = max;
    prog.max_force_ratio = force_ratio;
    prog.mean_force_ratio = mean_force_ratio;
    if (prog.phase == FillPhase::dropping) {
      const double since = prog.time - prog.last_drop_time;
      bool fire = false;
      switch (opt.trigger) {
        case DropTrigger::mean_kinetic_energy: fire = total / n < opt.ke_per_particle; break;
        case DropTrigger::max_kinetic_energy: fire = max < opt.ke_max; break;
        case DropTrigger::last_particle_at_rest: fire = last < opt.ke_max; break;
      }
      fire = fire && since >= opt.min_drop_interval;
      const bool timeout = !fire && since >= opt.max_drop_interval;
      if (fire || timeout) {
        if (timeout) ++prog.timeouts;
        const double h = opt.target_height > 0 ? surface() : 0.0;
        const bool high = opt.target_height > 0 && h >= opt.target_height * opt.half_width;
        if (!high && prog.dropped < opt.particles) {
          drop();
        } else {
          prog.drip_stop = high ? DripStop::target_height : DripStop::count;
          prog.stop_surface_height = opt.target_height > 0 ? h : surface();
          start_relaxation();
        }
      }
      if (opt.sleep && prog.phase == FillPhase::dropping) put_to_sleep();
      else prog.sleeping = sys.sleeping_count();
    } else {
      const double since = prog.time - prog.relax_start_time;
      const bool quiet =
          total / n < opt.relax_ke_per_particle && max < opt.relax_ke_max && mean_force_ratio < opt.relax_force_ratio;
      prog.quiet_checks = quiet ? prog.quiet_checks + 1 : 0;
      if (opt.relax_quench) {
        const md::Particles& q = sys.particles();
        for (std::size_t i = 0; i < q.size(); ++i) {
          const double power = q.fx[i] * q.vx[i] + q.fy[i] * q.vy[i] + q.torque[i] * q.omega[i];
          if (power < 0) {
            sys.set_velocity(i, 0, 0, 0);
            ++prog.quenches;
          }
        }
      }
      if (since >= opt.relax_min_time && prog.quiet_checks >= opt.relax_quiet_checks) {
        prog.relaxed = true;
        prog.phase = FillPhase::done;
      } else if (since >= opt.relax_max_time) {
        prog.phase = FillPhase::done;
      }
    }
    return prog.phase != FillPhase::done;
  }
};

SiloFill::SiloFill(const SiloFillOptions& options, const md::Material& material, const md::Options& engine) {
  options.validate();
  impl_ = std::make_unique<Impl>(options, engine,
                                 md::System(md::ShapeKind(options.aspect == 1.0 ? md::ShapeKind::disk : md::ShapeKind::ellipse), material,
                                        engine_for(engine, options, options.fill_time_step),
                                        md::silo_walls(options.half_width)));
  impl_->drop();
}

SiloFill::SiloFill(const SiloFillOptions& options, const md::Material& material, const md::Options& engine, const md::State& state,
                   const FillProgress& progress) {
  options.validate();
  if (progress.dropped != state.particles.size())
    throw std::invalid_argument("janssen::silo::SiloFill: argument progress.dropped = " + std::to_string(progress.dropped) +
                                " is invalid: expected the number of particles in the state (" +
                                std::to_string(state.particles.size()) + ")");
  const double dt = progress.phase == FillPhase::dropping ? options.fill_time_step : options.relax_time_step;
  impl_ = std::make_unique<Impl>(options, engine,
                                 md::System(state, material, engine_for(engine, options, dt), md::silo_walls(options.half_width)));
  impl_->prog = progress;
  impl_->last_index = state.particles.size() == 0 ? 0 : state.particles.size() - 1;
}

SiloFill::~SiloFill() = default;
SiloFill::SiloFill(SiloFill&&) noexcept = default;
SiloFill& SiloFill::operator=(SiloFill&&) noexcept = default;

bool SiloFill::run(const std::function<bool(const FillProgress&)>& on_check) {
  while (impl_->advance()) {
    if (on_check && !on_check(impl_->prog)) return false;
  }
  if (on_check) on_check(impl_->prog);
  return true;
}

const FillProgress& SiloFill::progress() const { return impl_->prog; }
const md::System& SiloFill::system() const { return impl_->sys; }
md::State SiloFill::state() const { return impl_->sys.state(); }
const SiloFillOptions& SiloFill::options() const { return impl_->opt; }
double SiloFill::a() const { return impl_->a; }
double SiloFill::b() const { return impl_->b; }

}  // namespace janssen::silo
