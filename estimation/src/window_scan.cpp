#include "janssen/estimation/window_scan.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include <boost/math/distributions/students_t.hpp>

#include "janssen/check.hpp"

namespace janssen::estimation {

void ScanOptions::validate() const {
  const char* fn = "janssen::estimation::ScanOptions::validate";
  if (h_grid.empty()) throw std::invalid_argument(std::string(fn) + ": field h_grid is empty: expected at least one h");
  for (std::size_t i = 0; i < h_grid.size(); ++i) {
    check::positive(fn, "h_grid[i]", h_grid[i]);
    if (i > 0 && !(h_grid[i] > h_grid[i - 1])) check::fail(fn, "h_grid[i]", h_grid[i], "values strictly increasing");
  }
  check::positive(fn, "plateau_lo", plateau_lo);
  check::positive(fn, "plateau_hi", plateau_hi);
  if (plateau_hi < plateau_lo) check::fail(fn, "plateau_hi", plateau_hi, "a value >= plateau_lo");
  const auto in = std::count_if(h_grid.begin(), h_grid.end(), [&](double h) {
    return h >= plateau_lo * (1 - 1e-12) && h <= plateau_hi * (1 + 1e-12);
  });
  if (in == 0)
    throw std::invalid_argument(std::string(fn) + ": no h of h_grid lies in the plateau range [" +
                                check::format_value(plateau_lo) + ", " + check::format_value(plateau_hi) + "]");
  if (jackknife_blocks != 0 && jackknife_blocks < 3)
    check::fail(fn, "jackknife_blocks", jackknife_blocks, "0 (automatic) or an integer >= 3");
  if (!std::isfinite(x_begin)) check::fail(fn, "x_begin", x_begin, "a finite depth");
  if (!std::isfinite(x_end)) check::fail(fn, "x_end", x_end, "a finite depth");
  mle.validate();
}

double friction_intensity_ratio(const std::vector<double>& G, const std::vector<double>& K) {
  const char* fn = "janssen::estimation::friction_intensity_ratio";
  if (G.size() != K.size())
    throw std::invalid_argument(std::string(fn) + ": arguments G and K have unequal lengths (" +
                                std::to_string(G.size()) + ", " + std::to_string(K.size()) + ")");
  if (K.size() < 2)
    throw std::invalid_argument(std::string(fn) + ": " + std::to_string(K.size()) + " pairs given, at least 2 needed");
  auto var = [](const std::vector<double>& v) {
    long double m = 0, s = 0;
    for (double y : v) m += y;
    m /= v.size();
    for (double y : v) s += (y - m) * (y - m);
    return static_cast<double>(s / (v.size() - 1));
  };
  const double vk = var(K);
  if (!(vk > 0)) check::fail(fn, "K", vk, "values that are not all equal (sd(K) > 0)");
  return std::sqrt(var(G) / vk);
}

const char* to_string(FrictionRatioMethod m) {
  switch (m) {
    case FrictionRatioMethod::automatic: return "automatic";
    case FrictionRatioMethod::gamma_intensities: return "gamma_intensities";
    case FrictionRatioMethod::sd_ratio: return "sd_ratio";
  }
  return "sd_ratio";
}

FrictionRatioMethod resolve_friction_ratio(FrictionRatioMethod requested, const WallContacts& wall) {
  if (requested != FrictionRatioMethod::automatic) return requested;
  for (double t : wall.shear)
    if (t < 0) return FrictionRatioMethod::sd_ratio;
  return FrictionRatioMethod::gamma_intensities;
}

double friction_intensity_ratio_mle(const std::vector<double>& G, const std::vector<double>& K,
                                    const GammaMleOptions& mle) {
  if (G.size() != K.size())
    throw std::invalid_argument("janssen::estimation::friction_intensity_ratio_mle: arguments G and K have unequal lengths (" +
                                std::to_string(G.size()) + ", " + std::to_string(K.size()) + ")");
  for (std::size_t i = 0; i < G.size(); ++i)
    if (G[i] < 0)
      throw std::invalid_argument("janssen::estimation::friction_intensity_ratio_mle: argument G[" + std::to_string(i) +
                                  "] = " + check::format_value(G[i]) +
                                  " is invalid: the gamma intensity ratio needs shear factors >= 0 (a window where "
                                  "the walls push the material down); use FrictionRatioMethod::sd_ratio "
                                  "(janssen estimate --mu-I-method sd)");
  const GammaFit fg = fit_gamma(G, mle), fk = fit_gamma(K, mle);
  // I_G / I_K = (k_G / lambda_G^2) / (k_K / lambda_K^2); the window length h cancels.
  return std::sqrt((fg.shape / (fg.rate * fg.rate)) / (fk.shape / (fk.rate * fk.rate)));
}

namespace {

struct Point {
  double kappa_K, I_K, mu_I;
};

double ratio(const ScanOptions& o, const std::vector<double>& G, const std::vector<double>& K) {
  return o.friction_ratio == FrictionRatioMethod::sd_ratio ? friction_intensity_ratio(G, K)
                                                           : friction_intensity_ratio_mle(G, K, o.mle);
}

// Options with friction_ratio resolved for these contacts.
ScanOptions resolved(const ScanOptions& o, const WallContacts& wall) {
  ScanOptions r = o;
  r.friction_ratio = resolve_friction_ratio(o.friction_ratio, wall);
  return r;
}

Point point_from(const GammaFit& f, double h, const ScanOptions& o, const std::vector<double>& G,
                 const std::vector<double>& K) {
  return {f.shape / f.rate, h * f.shape / (f.rate * f.rate), ratio(o, G, K)};
}

MovingAverageOptions window_options(const ScanOptions& o) {
  MovingAverageOptions m;
  m.x_begin = o.x_begin;
  m.x_end = o.x_end;
  m.step_fraction = 1.0;
  return m;
}

Estimate normal_interval(double value, double se) { return {value, se, value - 1.959963984540054 * se, value + 1.959963984540054 * se}; }

}  // namespace

std::vector<ScanRow> window_scan(const WallContacts& wall, const CrossSections& sections, const ScanOptions& requested) {
  requested.validate();
  const ScanOptions options = resolved(requested, wall);
  std::vector<ScanRow> rows;
  for (double h : options.h_grid) {
    ScanRow row;
    row.h = h;
    try {
      const WindowSeries w = moving_averages(wall, sections, h, window_options(options));
      row.windows = w.size();
      row.zeros = static_cast<std::size_t>(std::count(w.K.begin(), w.K.end(), 0.0));
      row.fit = fit_gamma(w.K, options.mle);
      const double k = row.fit.shape, r = row.fit.rate;
      const double vk = row.fit.shape_se * row.fit.shape_se, vr = row.fit.rate_se * row.fit.rate_se,
                   ckr = row.fit.shape_rate_cov;
      // Delta method: kappa_K = k / r, grad (1/r, -k/r^2); I_K = h k / r^2, grad (h/r^2, -2 h k / r^3).
      const double a1 = 1 / r, a2 = -k / (r * r);
      const double b1 = h / (r * r), b2 = -2 * h * k / (r * r * r);
      row.kappa_K = normal_interval(k / r, std::sqrt(a1 * a1 * vk + 2 * a1 * a2 * ckr + a2 * a2 * vr));
      row.I_K = normal_interval(h * k / (r * r), std::sqrt(b1 * b1 * vk + 2 * b1 * b2 * ckr + b2 * b2 * vr));
      row.ok = true;
      row.mu_I_method = options.friction_ratio;
      // mu_I: delete-a-group jackknife over the independent windows, in at most 50 groups of
      // consecutive windows (one window per group when there are fewer; cost O(50 n)).
      const double mu = ratio(options, w.G, w.K);
      const std::size_t n = w.size(), groups = std::min<std::size_t>(n, 50);
      std::vector<double> g, kk, reps;
      for (std::size_t drop = 0; drop < groups; ++drop) {
        g.clear();
        kk.clear();
        for (std::size_t i = 0; i < n; ++i)
          if (i * groups / n != drop) { g.push_back(w.G[i]); kk.push_back(w.K[i]); }
        reps.push_back(ratio(options, g, kk));
      }
      double m = 0, s = 0;
      for (double v : reps) m += v;
      m /= static_cast<double>(reps.size());
      for (double v : reps) s += (v - m) * (v - m);
      const double nn = static_cast<double>(reps.size());
      row.mu_I = normal_interval(mu, std::sqrt((nn - 1) / nn * s));
      row.mu_I_ok = true;
    } catch (const std::exception& e) {
      row.message = e.what();  // ok stays true when only mu_I failed
    }
    rows.push_back(row);
  }
  return rows;
}

int jackknife_block(const Plateau& p, double x) {
  const int b = static_cast<int>(std::floor((x - p.block_x0) / (p.block_x1 - p.block_x0) * p.blocks));
  return std::min(std::max(b, 0), p.blocks - 1);
}

Plateau plateau_estimate(const WallContacts& wall, const CrossSections& sections, const ScanOptions& requested) {
  requested.validate();
  const ScanOptions options = resolved(requested, wall);
  Plateau p;
  p.mu_I_method = options.friction_ratio;
  p.h_lo = options.plateau_lo;
  p.h_hi = options.plateau_hi;
  for (double h : options.h_grid)
    if (h >= options.plateau_lo * (1 - 1e-12) && h <= options.plateau_hi * (1 + 1e-12)) p.h_used.push_back(h);
  std::vector<WindowSeries> series;
  for (double h : p.h_used) series.push_back(moving_averages(wall, sections, h, window_options(options)));
  for (const WindowSeries& w : series) {
    long double sum = 0;
    for (double g : w.G) sum += g;
    p.G_mean += static_cast<double>(sum / static_cast<long double>(w.size())) / static_cast<double>(series.size());
  }
  p.block_x0 = series.front().x_begin.empty() ? sections.x.front() : series.front().x_begin.front();
  p.block_x1 = options.x_end < 0 ? sections.x.back() : options.x_end;
  p.blocks = options.jackknife_blocks > 0
                 ? options.jackknife_blocks
                 : std::clamp(static_cast<int>(std::floor((p.block_x1 - p.block_x0) / p.h_used.back())), 3, 20);
  const int B = p.blocks;
  auto block_of = [&](double xc) { return jackknife_block(p, xc); };
  // Plateau average with block `drop` left out (drop = -1: all data).
  auto average = [&](int drop) {
    Point sum{0, 0, 0};
    for (std::size_t q = 0; q < series.size(); ++q) {
      const WindowSeries& w = series[q];
      std::vector<double> K, G;
      for (std::size_t i = 0; i < w.size(); ++i)
        if (block_of(w.x_center(i)) != drop) { K.push_back(w.K[i]); G.push_back(w.G[i]); }
      Point pt{};
      try {
        pt = point_from(fit_gamma(K, options.mle), w.h, options, G, K);
      } catch (const std::exception& e) {
        throw EstimationError("plateau_fit_failed", "janssen::estimation::plateau_estimate: at h = " +
                                                        check::format_value(w.h) +
                                                        (drop < 0 ? std::string() : " without block " + std::to_string(drop)) +
                                                        ": " + e.what());
      }
      sum.kappa_K += pt.kappa_K;
      sum.I_K += pt.I_K;
      sum.mu_I += pt.mu_I;
    }
    const double m = static_cast<double>(series.size());
    return Point{sum.kappa_K / m, sum.I_K / m, sum.mu_I / m};
  };
  // Jackknife on the log scale: the three quantities are positive with right-skewed sampling laws,
  // for which log-scale intervals cover better (measured: docs/estimation.md).
  const Point full = average(-1);
  std::vector<Point> reps;
  for (int b = 0; b < B; ++b) reps.push_back(average(b));
  auto logs = [](const Point& q) { return std::array<double, 3>{std::log(q.kappa_K), std::log(q.I_K), std::log(q.mu_I)}; };
  for (const Point& r : reps) p.replicate_logs.push_back(logs(r));
  std::array<double, 3> mean{0, 0, 0};
  for (const Point& r : reps)
    for (int i = 0; i < 3; ++i) mean[i] += logs(r)[i] / B;
  double cov_log[3][3] = {};
  for (const Point& r : reps) {
    const auto l = logs(r);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) cov_log[i][j] += (l[i] - mean[i]) * (l[j] - mean[j]) * (B - 1.0) / B;
  }
  const double v[3] = {full.kappa_K, full.I_K, full.mu_I};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) p.cov[i][j] = v[i] * v[j] * cov_log[i][j];
  const double t = boost::math::quantile(boost::math::students_t(B - 1), 0.975);
  auto interval = [t](double value, double se_log) {
    return Estimate{value, value * se_log, value * std::exp(-t * se_log), value * std::exp(t * se_log)};
  };
  p.kappa_K = interval(full.kappa_K, std::sqrt(cov_log[0][0]));
  p.I_K = interval(full.I_K, std::sqrt(cov_log[1][1]));
  p.mu_I = interval(full.mu_I, std::sqrt(cov_log[2][2]));
  return p;
}

}  // namespace janssen::estimation
