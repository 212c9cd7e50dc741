#include "janssen/estimation/bootstrap_intervals.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "janssen/check.hpp"

namespace janssen::estimation {

SyntheticSiloOptions bootstrap_silo_options(const CrossSections& sections, double kappa_K, double I_K, double mu_m,
                                            double mu_I, double cell) {
  const char* fn = "janssen::estimation::bootstrap_silo_options";
  sections.validate();
  check::positive(fn, "cell", cell);
  const double depth = sections.x.back();
  const double mean_spacing = (sections.x.back() - sections.x.front()) / static_cast<double>(sections.size() - 1);
  const double spacing = cell * std::max(1.0, std::round(mean_spacing / cell));
  SyntheticSiloOptions o;
  o.kappa_K = kappa_K;
  o.I_K = I_K;
  o.mu_m = mu_m;
  o.mu_I = mu_I;
  o.cell = cell;
  o.section_spacing = spacing;
  o.depth = spacing * std::ceil(depth / spacing - 1e-9);
  if (o.depth < 10 * spacing)
    check::fail(fn, "sections", depth, "a depth of at least 10 section spacings (" + check::format_value(spacing) + ")");
  o.validate();
  return o;
}

std::uint64_t bootstrap_seed(std::uint64_t seed, int b) {
  std::uint64_t z = seed + static_cast<std::uint64_t>(b + 1) * 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

std::array<double, 2> bootstrap_t_interval(double value, double se_log, double t_lo, double t_hi) {
  const double inf = std::numeric_limits<double>::infinity();
  const double lower = t_hi == inf ? 0.0 : value * std::exp(-t_hi * se_log);
  const double upper = t_lo == -inf ? inf : value * std::exp(-t_lo * se_log);
  return {lower, upper};
}

BootstrapTResult bootstrap_t(const SyntheticSiloOptions& silo, int samples, std::uint64_t seed,
                             const std::array<double, kQuantities>& log_value,
                             const std::function<BootstrapReplicate(const SyntheticSilo&)>& replicate) {
  if (samples < 19) check::fail("janssen::estimation::bootstrap_t", "samples", samples, "an integer >= 19");
  std::array<std::vector<double>, kQuantities> t;
  for (int b = 0; b < samples; ++b) {
    SyntheticSiloOptions o = silo;
    o.seed = bootstrap_seed(seed, b);
    const BootstrapReplicate r = replicate(synthetic_silo(o));
    for (int q = 0; q < kQuantities; ++q) {
      if (!r.ok[q]) continue;
      if (std::isinf(r.log_value[q])) {
        t[q].push_back(r.log_value[q]);  // +-inf: a runaway fit
      } else if (std::isfinite(r.log_value[q]) && std::isfinite(r.se_log[q]) && r.se_log[q] > 0) {
        t[q].push_back((r.log_value[q] - log_value[q]) / r.se_log[q]);
      }
    }
  }
  BootstrapTResult out;
  out.samples = samples;
  const double inf = std::numeric_limits<double>::infinity();
  for (int q = 0; q < kQuantities; ++q) {
    std::vector<double>& v = t[q];
    std::sort(v.begin(), v.end());
    const int n = static_cast<int>(v.size());
    out.used[q] = n;
    // Order statistics k and n + 1 - k (1-based), k = floor(0.025 (n + 1)); none: unbounded.
    const int k = static_cast<int>(std::floor(0.025 * (n + 1) + 1e-9));
    out.t_lo[q] = k >= 1 ? v[static_cast<std::size_t>(k - 1)] : -inf;
    out.t_hi[q] = k >= 1 ? v[static_cast<std::size_t>(n - k)] : inf;
  }
  return out;
}

}  // namespace janssen::estimation
