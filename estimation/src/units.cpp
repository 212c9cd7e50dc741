#include "janssen/estimation/units.hpp"

#include "janssen/check.hpp"

namespace janssen::estimation {

Scale::Scale(double half_width_, double weight_density_) : half_width(half_width_), weight_density(weight_density_) {
  check::positive("janssen::estimation::Scale", "half_width", half_width);
  check::positive("janssen::estimation::Scale", "weight_density", weight_density);
}

}  // namespace janssen::estimation
