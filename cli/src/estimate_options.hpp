#pragma once
// The options of `janssen estimate` (and `janssen.estimate` in python/) with the command's defaults,
// and their translation into janssen::estimation::Options: both front ends run the same procedure.
#include <cstdint>
#include <string>

#include "janssen/estimation/procedure.hpp"

namespace janssen::cli {

struct EstimateSettings {
  std::string h_grid = "0.1:1.0:0.1";  // window lengths h / R: start:stop:step or a comma list
  std::string plateau = "0.3,0.7";     // plateau range lo,hi of h
  double bottom_layer = 2.0;           // depth / R excluded above the deepest section in the Janssen fit
  double top_layer = 1.0;              // depth / R below the first section left out of the scan and the fit
  double x_min = -1, x_max = -1;       // depth range of the scan and the fit (replace the layers when >= 0)
  double half_width = 0, ab = 0;       // R [m] and grain area a b [m^2] for I_K_grain (0: unknown)
  int verdict_samples = 99;            // bootstrap profiles of the Janssen-fit verdict (0: none)
  int jackknife_blocks = 0;            // 0: automatic
  int bootstrap_samples = 199;
  std::uint64_t seed = 20260613;       // goodness-of-fit bootstrap
  std::string interval_method = "bootstrap";  // 95% intervals: bootstrap (studentized, parametric) or jackknife
  int interval_samples = 199;          // silos drawn by the interval bootstrap
  std::uint64_t interval_seed = 20260615;
  std::string mu_I_method = "auto";    // auto, mle, sd
  std::string weighting = "uniform";   // uniform, model-variance
};

// Parses h_grid and plateau (parse_h_grid, parse_pair: errors name --h-grid, --plateau), maps the
// names (std::invalid_argument naming --mu-I-method, --weighting or --interval-method for an unknown one), sets
// grain_scale = R / sqrt(a b) when half_width and ab are both > 0 (std::invalid_argument naming
// the missing one when only one is), validates.
janssen::estimation::Options estimation_options(const EstimateSettings& s);

}  // namespace janssen::cli
