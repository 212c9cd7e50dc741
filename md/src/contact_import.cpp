#include "janssen/md/contact_import.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>

namespace janssen::md {

namespace {

using Key = std::pair<std::uint64_t, std::uint64_t>;  // (i, j) with i < j, or (i, wall id) for walls

[[noreturn]] void bad(const std::string& what) {
  throw std::invalid_argument("janssen::md::state_from_contact_forces: " + what);
}

State bare_state(ShapeKind shape, const Particles& p) {
  State s;
  s.shape = shape;
  s.particles = p;
  const std::size_t n = p.size();
  s.particles.fx.assign(n, 0.0);
  s.particles.fy.assign(n, 0.0);
  s.particles.torque.assign(n, 0.0);
  return s;
}

}  // namespace

ImportedState state_from_contact_forces(ShapeKind shape, const Particles& particles, const Material& material,
                                        Options engine, const std::vector<Wall>& walls,
                                        const std::vector<ImportedPairForce>& pairs,
                                        const std::vector<ImportedWallForce>& wall_forces) {
  const std::size_t n = particles.size();
  // Imported forces by contact; a pair's force is stored as the force on the lower index.
  std::map<Key, Eigen::Vector2d> pair_target, wall_target;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const auto& c = pairs[k];
    if (c.i >= n || c.j >= n || c.i == c.j)
      bad("pairs[" + std::to_string(k) + "] = (" + std::to_string(c.i) + ", " + std::to_string(c.j) +
          ") is invalid: expected distinct particle indices < " + std::to_string(n));
    if (!c.force_on_i.allFinite()) bad("pairs[" + std::to_string(k) + "].force_on_i is not finite");
    const bool swap = c.j < c.i;
    pair_target[{std::min(c.i, c.j), std::max(c.i, c.j)}] = swap ? Eigen::Vector2d(-c.force_on_i) : c.force_on_i;
  }
  for (std::size_t k = 0; k < wall_forces.size(); ++k) {
    const auto& c = wall_forces[k];
    if (c.i >= n || c.wall >= walls.size())
      bad("wall_forces[" + std::to_string(k) + "] = (particle " + std::to_string(c.i) + ", wall " +
          std::to_string(c.wall) + ") is invalid: expected a particle < " + std::to_string(n) + " and a wall < " +
          std::to_string(walls.size()));
    if (!c.force_on_particle.allFinite()) bad("wall_forces[" + std::to_string(k) + "].force_on_particle is not finite");
    wall_target[{c.i, c.wall}] = c.force_on_particle;
  }

  engine.allow_unstable_time_step = true;  // no step is taken
  ImportedState out;
  ContactImportReport& rep = out.report;
  const double kt = material.tangential_ratio * material.normal_stiffness;
  State s = bare_state(shape, particles);
  std::map<Key, bool> used_pair, used_wall;
  {
    const System zero(s, material, engine, walls);  // every spring 0
    for (const Contact& c : zero.contacts()) {
      const bool pair = c.kind == ContactKind::particle_particle;
      const Key key{c.i, c.j};
      auto& target = pair ? pair_target : wall_target;
      const auto it = target.find(key);
      if (it == target.end()) {
        ++rep.engine_only;
        continue;
      }
      (pair ? used_pair : used_wall)[key] = true;
      (pair ? rep.matched_pairs : rep.matched_walls) += 1;
      // t = (-ny, nx); Ft_target = F . t; c.tangential_force = Ft_0 (xi = 0).
      const double ft_target = -it->second.x() * c.ny + it->second.y() * c.nx;
      const double xi = -(ft_target - c.tangential_force) / kt;
      if (xi != 0.0) s.contacts.push_back({c.kind, c.i, c.j, xi, 0.5});
    }
  }
  for (const auto* t : {&pair_target, &wall_target})
    for (const auto& [key, f] : *t)
      if (!(t == &pair_target ? used_pair : used_wall).count(key)) {
        ++rep.imported_only;
        rep.dropped_force = std::max(rep.dropped_force, f.norm());
      }

  // The engine's forces with the fitted springs; totals (gravity included) become the stored forces.
  const System sys(s, material, engine, walls);
  Particles& p = s.particles;
  for (std::size_t i = 0; i < n; ++i) p.fy[i] = -p.mass[i] * material.gravity;
  for (const Contact& c : sys.contacts()) {
    const bool pair = c.kind == ContactKind::particle_particle;
    const auto& target = pair ? pair_target : wall_target;
    const auto it = target.find({c.i, c.j});
    if (it != target.end()) {
      const Eigen::Vector2d f(c.fx, c.fy);
      rep.max_force_error = std::max(rep.max_force_error, (f - it->second).norm());
      const double fn_engine = -(c.fx * c.nx + c.fy * c.ny), fn_target = -it->second.dot(Eigen::Vector2d(c.nx, c.ny));
      rep.max_normal_error = std::max(rep.max_normal_error, std::fabs(fn_engine - fn_target));
    }
    auto add = [&](std::size_t q, double sign) {
      p.fx[q] += sign * c.fx;
      p.fy[q] += sign * c.fy;
      p.torque[q] += sign * ((c.cx - p.x[q]) * c.fy - (c.cy - p.y[q]) * c.fx);
    };
    add(c.i, 1.0);
    if (pair) add(c.j, -1.0);
  }
  out.state = std::move(s);
  return out;
}

}  // namespace janssen::md
