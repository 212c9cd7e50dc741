#pragma once
// Synthetic silo data drawn from the model itself, with known parameters, for the tests and the
// validation program (validation/src/validate_estimation.cpp).
//
// The depth [0, depth] is cut into cells of length d. In cell i, independently:
//   K mass per wall  K_w ~ Gamma(shape d kappa_K^2 / (2 I_K), scale 2 I_K / kappa_K), w = left, right,
//   G mass per wall  G_w ~ Gamma(shape d kappa^2 / (2 I),     scale 2 I / kappa),
// with kappa = kappa_K mu_m, I = I_K mu_I^2. Each wall has intensity 2 I_K (2 I), so the average of
// the two walls, which drives the slice balance, is gamma white noise with mean kappa_K (kappa) and
// intensity I_K (I). The cell increment of the slice noise is Y = (G_left + G_right) / 2 ~
// Gamma(d kappa^2 / I, scale I / kappa), and S follows the exact cell update
//   S_{i+1} = S_i exp(-Y) + d (1 - exp(-Y)) / Y   (G constant = Y / d inside the cell).
// Each wall gets one contact per cell, at the cell centre, with
//   normal = K_w Sbar_i,  shear = G_w Sbar_i,   Sbar_i = (1/d) int_cell S dx (exact for that update),
// so the mean of the two walls' shear forces balances the slice exactly: Y Sbar_i d/d = S_i + d - S_{i+1}.
// Cross-sections report S at every multiple of section_spacing (S(0) = 0 included).
// K and G are independent here; the procedure uses only their marginal laws.
// top_ramp > 0 adds a hydrostatic top layer: G (and the wall shear) is multiplied by
// min(1, x / top_ramp), so S(x) follows S = x at the top and the walls carry nothing there, as in
// the DEM fillings.
#include <cstdint>

#include "janssen/estimation/data.hpp"

namespace janssen::estimation {

struct SyntheticSiloOptions {
  // The paper's e = 1.21 filling (Tables 2 and 3).
  double kappa_K = 0.90;
  double I_K = 0.25;
  double mu_m = 0.330;
  double mu_I = 0.425;
  double depth = 40.0;            // fill depth in units of R
  double cell = 0.01;             // cell length d; must divide section_spacing
  double section_spacing = 0.05;
  std::uint64_t seed = 1;         // seed of the std::mt19937_64 used for this one silo
  double top_ramp = 0;            // width of the hydrostatic top ramp (0: none)

  // Throws std::invalid_argument naming the field: parameters finite > 0, cell <= section_spacing
  // <= depth / 10, section_spacing an integer multiple of cell (to 1e-9),
  // top_ramp finite >= 0.
  void validate() const;
};

struct SyntheticSilo {
  WallContacts wall;
  CrossSections sections;
};

SyntheticSilo synthetic_silo(const SyntheticSiloOptions& options);

}  // namespace janssen::estimation
