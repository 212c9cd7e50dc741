#pragma once
// JSON form of janssen::estimation::Summary, used by `janssen estimate --json` and the pipeline.
// Top-level keys: termination, message; kappa_K, I_K, mu_m, mu_I, alpha, kappa, intensity, lambda,
// each with <name>_se and <name>_interval ([lower, upper], 95%); I_K_grain, intensity_grain likewise
// (I R / sqrt(a b); null without R and a b) and grain_scale; <name>_undefined (the reason) for
// alpha, mu_m, kappa, lambda when the Janssen fit ran away; depth_range [x_min, x_max] of the scan;
// notes (what did not degrade the estimate, e.g. an alternative law not fitted); mu_m_deterministic;
// interval_method ("bootstrap_t" or "jackknife") and interval_bootstrap_samples (B; 0 for the
// jackknife; an interval end the bootstrap leaves unbounded is null); covariance (theta = kappa_K, I_K, mu_I, alpha); window_scan (one object per h); plateau;
// janssen_fit (with statistic, p_value, verdict, reason:
// fit_verdict.hpp); goodness_of_fit (one object per h); predictions. A value that could not be
// estimated is null (never NaN); numbers carry 17 significant digits.
#include <ostream>

#include "janssen/estimation/procedure.hpp"

namespace janssen::cli {

void write_summary_json(std::ostream& out, const janssen::estimation::Summary& summary);

}  // namespace janssen::cli
