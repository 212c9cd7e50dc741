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
  require(std::isfinite(wall_tangential_damping) && wall_tangential_damping >= 0, "wall_tangential_damping",
          wall_tangential_damping, "a finite value >= 0");
  require(std::isfinite(mass) && mass > 0, "mass", mass, "a finite value > 0");
  require(std::isfinite(gravity) && gravity >= 0, "gravity", gravity, "a finite value >= 0");
}

}  // namespace janssen::md
