// IN PROGRESS: API skeleton; step() is not implemented yet.
#include "janssen/md/system.hpp"

#include <cmath>
#include <stdexcept>

namespace janssen::md {

struct System::Impl {
  ShapeKind shape;
  Material material;
  Options options;
  std::vector<Wall> walls;
  Particles p;
  double time = 0;
  std::uint64_t steps = 0;
};

System::System(ShapeKind shape, const Material& material, const Options& options, std::vector<Wall> walls)
    : impl_(new Impl{shape, material, options, std::move(walls), {}, 0, 0}) {
  material.validate();
  options.validate();
}
System::System(const State& state, const Material& material, const Options& options, std::vector<Wall> walls)
    : System(state.shape, material, options, std::move(walls)) {
  impl_->p = state.particles;
  impl_->time = state.time;
  impl_->steps = state.steps;
}
System::~System() = default;
System::System(System&&) noexcept = default;
System& System::operator=(System&&) noexcept = default;

ShapeKind System::shape() const { return impl_->shape; }
const Material& System::material() const { return impl_->material; }
const Options& System::options() const { return impl_->options; }
void System::set_options(const Options& o) { o.validate(); impl_->options = o; }
const std::vector<Wall>& System::walls() const { return impl_->walls; }
std::size_t System::size() const { return impl_->p.size(); }
const Particles& System::particles() const { return impl_->p; }
double System::time() const { return impl_->time; }
std::uint64_t System::steps() const { return impl_->steps; }

std::size_t System::add_particle(const ParticleSpec& s) {
  Particles& p = impl_->p;
  const double m = impl_->material.mass;
  p.x.push_back(s.x); p.y.push_back(s.y); p.angle.push_back(s.angle);
  p.vx.push_back(s.vx); p.vy.push_back(s.vy); p.omega.push_back(s.omega);
  p.a.push_back(s.a); p.b.push_back(s.b);
  p.mass.push_back(m); p.inertia.push_back(m * (s.a * s.a + s.b * s.b) / 4);
  p.fx.push_back(0); p.fy.push_back(-m * impl_->material.gravity); p.torque.push_back(0);
  return p.size() - 1;
}
void System::set_velocity(std::size_t i, double vx, double vy, double omega) {
  impl_->p.vx.at(i) = vx; impl_->p.vy.at(i) = vy; impl_->p.omega.at(i) = omega;
}
void System::step(std::uint64_t) { throw std::logic_error("janssen::md::System::step: in progress"); }
double System::translational_kinetic_energy() const { return 0; }
double System::rotational_kinetic_energy() const { return 0; }
double System::kinetic_energy() const { return 0; }
std::vector<Contact> System::contacts() const { return {}; }
State System::state() const { return {impl_->shape, impl_->p, {}, impl_->time, impl_->steps}; }
double System::contact_time() const {
  return M_PI * std::sqrt(0.5 * impl_->material.mass / impl_->material.normal_stiffness);
}
double System::max_stable_time_step() const { return impl_->options.max_time_step_fraction * contact_time(); }
std::uint64_t System::neighbour_rebuilds() const { return 0; }

}  // namespace janssen::md
