#include "estimate_options.hpp"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include "estimate_csv.hpp"

namespace janssen::cli {

namespace {

std::string trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

double parse_number(const std::string& text, const std::string& option, const std::string& whole) {
  const std::string s = trim(text);
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v))
    throw std::invalid_argument(option + " " + whole + ": '" + s + "' is not a finite number");
  return v;
}

}  // namespace

std::vector<double> parse_h_grid(const std::string& text, const std::string& option) {
  std::vector<double> grid;
  if (text.find(':') != std::string::npos) {
    std::vector<std::string> parts;
    std::size_t start = 0;
    for (;;) {
      const std::size_t c = text.find(':', start);
      parts.push_back(text.substr(start, c == std::string::npos ? std::string::npos : c - start));
      if (c == std::string::npos) break;
      start = c + 1;
    }
    if (parts.size() != 3) throw std::invalid_argument(option + " " + text + ": expected start:stop:step");
    const double a = parse_number(parts[0], option, text), b = parse_number(parts[1], option, text),
                 step = parse_number(parts[2], option, text);
    if (!(a > 0 && b >= a && step > 0))
      throw std::invalid_argument(option + " " + text + ": expected 0 < start <= stop and step > 0");
    const auto n = static_cast<long>(std::floor((b - a) / step * (1 + 1e-9) + 1e-9));
    if (n > 100000) throw std::invalid_argument(option + " " + text + ": more than 100000 grid points");
    for (long i = 0; i <= n; ++i) grid.push_back(a + static_cast<double>(i) * step);
  } else {
    std::size_t start = 0;
    for (;;) {
      const std::size_t c = text.find(',', start);
      grid.push_back(parse_number(text.substr(start, c == std::string::npos ? std::string::npos : c - start), option, text));
      if (c == std::string::npos) break;
      start = c + 1;
    }
  }
  return grid;
}

std::vector<double> parse_pair(const std::string& text, const std::string& option) {
  const std::size_t c = text.find(',');
  if (c == std::string::npos || text.find(',', c + 1) != std::string::npos)
    throw std::invalid_argument(option + " " + text + ": expected two numbers lo,hi");
  return {parse_number(text.substr(0, c), option, text), parse_number(text.substr(c + 1), option, text)};
}

janssen::estimation::Options estimation_options(const EstimateSettings& a) {
  janssen::estimation::Options o;
  o.scan.h_grid = parse_h_grid(a.h_grid, "--h-grid");
  const auto plateau = parse_pair(a.plateau, "--plateau");
  o.scan.plateau_lo = plateau[0];
  o.scan.plateau_hi = plateau[1];
  o.scan.jackknife_blocks = a.jackknife_blocks;
  using janssen::estimation::FrictionRatioMethod;
  if (a.mu_I_method != "auto" && a.mu_I_method != "mle" && a.mu_I_method != "sd")
    throw std::invalid_argument("--mu-I-method: value " + a.mu_I_method + " is invalid: expected auto, mle or sd");
  o.scan.friction_ratio = a.mu_I_method == "sd"    ? FrictionRatioMethod::sd_ratio
                          : a.mu_I_method == "mle" ? FrictionRatioMethod::gamma_intensities
                                                   : FrictionRatioMethod::automatic;
  o.fit.bottom_layer = a.bottom_layer;
  o.top_layer = a.top_layer;
  o.x_min = a.x_min;
  o.x_max = a.x_max;
  o.verdict.bootstrap_samples = a.verdict_samples;
  if ((a.half_width > 0) != (a.ab > 0))
    throw std::invalid_argument(std::string("janssen estimate: ") + (a.half_width > 0 ? "--ab" : "--half-width") +
                                " is missing: the width-free intensities I_K_grain = I_K R / sqrt(a b) need both R and a b");
  if (a.half_width > 0) o.grain_scale = a.half_width / std::sqrt(a.ab);
  if (a.weighting != "uniform" && a.weighting != "model-variance")
    throw std::invalid_argument("--weighting: value " + a.weighting + " is invalid: expected uniform or model-variance");
  o.weighting = a.weighting == "model-variance" ? janssen::estimation::JanssenWeighting::inverse_model_variance
                                                : janssen::estimation::JanssenWeighting::uniform;
  if (a.interval_method != "bootstrap" && a.interval_method != "jackknife")
    throw std::invalid_argument("--interval-method: value " + a.interval_method +
                                " is invalid: expected bootstrap or jackknife");
  o.intervals.method = a.interval_method == "jackknife" ? janssen::estimation::IntervalMethod::jackknife
                                                        : janssen::estimation::IntervalMethod::bootstrap_t;
  if (a.interval_samples < 19)
    throw std::invalid_argument("--interval-samples: value " + std::to_string(a.interval_samples) +
                                " is invalid: expected an integer >= 19");
  o.intervals.bootstrap_samples = a.interval_samples;
  o.intervals.seed = a.interval_seed;
  o.gof.bootstrap_samples = a.bootstrap_samples;
  o.gof.seed = a.seed;
  o.validate();
  return o;
}

}  // namespace janssen::cli
