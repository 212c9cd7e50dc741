#include "janssen/estimation/synthetic.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "janssen/check.hpp"
#include "janssen/psi.hpp"

namespace janssen::estimation {

void SyntheticSiloOptions::validate() const {
  const char* fn = "janssen::estimation::SyntheticSiloOptions::validate";
  check::positive(fn, "kappa_K", kappa_K);
  check::positive(fn, "I_K", I_K);
  check::positive(fn, "mu_m", mu_m);
  check::positive(fn, "mu_I", mu_I);
  check::positive(fn, "depth", depth);
  check::positive(fn, "cell", cell);
  check::positive(fn, "section_spacing", section_spacing);
  if (cell > section_spacing) check::fail(fn, "cell", cell, "a value <= section_spacing");
  if (section_spacing > depth / 10) check::fail(fn, "section_spacing", section_spacing, "a value <= depth / 10");
  check::nonnegative(fn, "top_ramp", top_ramp);
  const double ratio = section_spacing / cell;
  if (std::abs(ratio - std::round(ratio)) > 1e-9 * ratio)
    check::fail(fn, "section_spacing", section_spacing, "an integer multiple of cell");
}

SyntheticSilo synthetic_silo(const SyntheticSiloOptions& o) {
  o.validate();
  const double d = o.cell;
  const double kappa = o.kappa_K * o.mu_m, I = o.I_K * o.mu_I * o.mu_I;
  std::mt19937_64 rng(o.seed);
  std::gamma_distribution<double> k_wall(d * o.kappa_K * o.kappa_K / (2 * o.I_K), 2 * o.I_K / o.kappa_K);
  std::gamma_distribution<double> g_wall(d * kappa * kappa / (2 * I), 2 * I / kappa);
  const auto cells = static_cast<long>(std::llround(o.depth / d));
  const auto per_section = static_cast<long>(std::llround(o.section_spacing / d));
  SyntheticSilo out;
  out.wall.x.reserve(2 * static_cast<std::size_t>(cells));
  double S = 0;
  out.sections.add(0.0, 0.0);
  for (long i = 0; i < cells; ++i) {
    const double xc = (static_cast<double>(i) + 0.5) * d;
    const double ramp = o.top_ramp > 0 ? std::min(1.0, xc / o.top_ramp) : 1.0;
    const double kl = k_wall(rng), kr = k_wall(rng), gl = ramp * g_wall(rng), gr = ramp * g_wall(rng);
    const double Y = 0.5 * (gl + gr);
    // Exact cell update and cell mean of S for G = Y / d inside the cell:
    //   f = (1 - e^-Y) / Y (-> 1 at Y = 0), S_end = S f' ... written with expm1 for small Y.
    const double f = janssen::psi(Y, 1.0);                                    // (1 - e^-Y) / Y
    const double g = Y > 1e-8 ? (1 - f) / Y : 0.5 - Y / 6;                   // (1 - f) / Y
    const double S_next = S * std::exp(-Y) + d * f;
    const double S_bar = S * f + d * g;                                     // (1/d) int_cell S
    out.wall.add(xc, Side::left, kl * S_bar, gl * S_bar);
    out.wall.add(xc, Side::right, kr * S_bar, gr * S_bar);
    S = S_next;
    if ((i + 1) % per_section == 0) out.sections.add(static_cast<double>(i + 1) * d, S);
  }
  return out;
}

}  // namespace janssen::estimation
