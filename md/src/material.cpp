#include "janssen/md/material.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "check.hpp"

namespace janssen::md {

namespace {
void require(bool ok, const char* field, double value, const char* constraint) {
  detail::require_field("Material", ok, field, value, constraint);
}
}  // namespace

void Material::validate() const {
  require(std::isfinite(normal_stiffness) && normal_stiffness > 0, "normal_stiffness", normal_stiffness, "a finite value > 0");
  require(std::isfinite(normal_damping) && normal_damping >= 0, "normal_damping", normal_damping, "a finite value >= 0");
  require(std::isfinite(tangential_ratio) && tangential_ratio >= 0, "tangential_ratio", tangential_ratio, "a finite value >= 0");
  require(std::isfinite(friction) && friction >= 0, "friction", friction, "a finite value >= 0");
  if (wall_friction)
    require(std::isfinite(*wall_friction) && *wall_friction >= 0, "wall_friction", *wall_friction, "a finite value >= 0");
  require(std::isfinite(pair_tangential_damping) && pair_tangential_damping >= 0, "pair_tangential_damping",
          pair_tangential_damping, "a finite value >= 0");
  require(std::isfinite(hertz_stiffness) && hertz_stiffness > 0, "hertz_stiffness", hertz_stiffness,
          "a finite value > 0 [N/m^1.5]");
  require(std::isfinite(hertz_max_overlap) && hertz_max_overlap > 0, "hertz_max_overlap", hertz_max_overlap,
          "a finite value > 0 [m]");
  require(std::isfinite(restitution) && restitution > 0 && restitution <= 1, "restitution", restitution,
          "a value in (0, 1]");
  require(std::isfinite(wall_tangential_damping) && wall_tangential_damping >= 0, "wall_tangential_damping",
          wall_tangential_damping, "a finite value >= 0");
  require(std::isfinite(mass) && mass > 0, "mass", mass, "a finite value > 0");
  require(std::isfinite(gravity) && gravity >= 0, "gravity", gravity, "a finite value >= 0");
}

}  // namespace janssen::md
