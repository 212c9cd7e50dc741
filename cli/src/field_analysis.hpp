#pragma once
// Statistics of the local side-pressure field K(X, x) = sxx / syy of a silo filling (docs/fields.md):
// its one-point distribution (gamma MLE and goodness of fit of janssen::estimation), correlation in
// depth and across the width, mean and intensity by column, and the column next to each wall against
// the wall K(x) (wall normal traction over the width-mean vertical stress, both smoothed alike).
#include <nlohmann/json.hpp>

#include "janssen/silo/measure.hpp"
#include "janssen/silo/stress_field.hpp"

namespace janssen::cli {

struct FieldAnalysisOptions {
  double particle_size = 0;     // d = 2 sqrt(a b) [m]: correlation lengths are also given in d
  double top_margin = 1.0;      // interior rows: depth x >= top_margin (units of R) ...
  int bootstrap_samples = 199;  // goodness-of-fit bootstrap
};

// The statistics as JSON (keys documented in docs/fields.md). `field` is the silo grid of
// silo_stress_field; the interior ends a kernel support above the floor. Throws std::runtime_error
// when fewer than 3 interior rows remain.
nlohmann::json analyse_k_field(const silo::StressFieldProfile& field, const silo::PileSnapshot& snapshot,
                               const silo::Measurement& measurement, const FieldAnalysisOptions& options);

}  // namespace janssen::cli
