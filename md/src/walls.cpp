#include "janssen/md/walls.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "janssen/md/particles.hpp"

#include "check.hpp"

namespace janssen::md {

namespace {
std::string num(double v) { return detail::format_number(v); }
}  // namespace

std::vector<Wall> silo_walls(double half_width) {
  if (!(std::isfinite(half_width) && half_width > 0))
    throw std::invalid_argument("janssen::md::silo_walls: argument half_width = " + num(half_width) +
                                " is invalid: expected a finite value > 0 [m]");
  return {Wall{0.0, 1.0, 0.0}, Wall{1.0, 0.0, -half_width}, Wall{-1.0, 0.0, -half_width}};
}

std::pair<double, double> semi_axes_for_aspect(double aspect, double ab_product) {
  if (!(std::isfinite(aspect) && aspect >= 1.0))
    throw std::invalid_argument("janssen::md::semi_axes_for_aspect: argument aspect = " + num(aspect) +
                                " is invalid: expected a finite value >= 1");
  if (!(std::isfinite(ab_product) && ab_product > 0.0))
    throw std::invalid_argument("janssen::md::semi_axes_for_aspect: argument ab_product = " + num(ab_product) +
                                " is invalid: expected a finite value > 0 [m^2]");
  return {std::sqrt(ab_product * aspect), std::sqrt(ab_product / aspect)};
}

}  // namespace janssen::md
