#pragma once
// Conversion from dimensional silo data to the model's dimensionless variables (section 4).
//   x = depth / R, wall force F / (R^2 gamma), stress S = sigma_v / (R gamma),
// R the half-width [m], gamma the weight density of the filling [N/m^3; in 2D N/m^2 per unit thickness].

namespace janssen::estimation {

struct Scale {
  double half_width;      // R > 0
  double weight_density;  // gamma > 0

  // Throws std::invalid_argument when R or gamma is not finite and > 0.
  Scale(double half_width, double weight_density);

  double depth(double depth_m) const { return depth_m / half_width; }
  double force(double force) const { return force / (half_width * half_width * weight_density); }
  double stress(double sigma) const { return sigma / (half_width * weight_density); }
};

}  // namespace janssen::estimation
