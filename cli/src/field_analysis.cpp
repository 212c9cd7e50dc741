#include "field_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "janssen/estimation/gamma_mle.hpp"
#include "janssen/estimation/goodness_of_fit.hpp"

namespace janssen::cli {

namespace {

// Pooled autocorrelation of deviations d[line][k] along k, lags 0..max_lag: sum d_k d_{k+l} / sum d_k^2
// with both sums over the pairs available at that lag (normalised by the lag-0 variance).
std::vector<double> autocorrelation(const std::vector<std::vector<double>>& lines, std::size_t max_lag) {
  std::vector<double> c(max_lag + 1, 0.0);
  std::vector<double> pairs(max_lag + 1, 0.0);
  for (const auto& d : lines)
    for (std::size_t l = 0; l <= max_lag && l < d.size(); ++l)
      for (std::size_t k = 0; k + l < d.size(); ++k) c[l] += d[k] * d[k + l], pairs[l] += 1;
  const double var = c[0] / pairs[0];
  for (std::size_t l = 0; l <= max_lag; ++l) c[l] = pairs[l] > 0 ? c[l] / pairs[l] / var : 0.0;
  return c;
}

// Integral scale int_0^{first zero} rho(l) dl (trapezoid, step h) and the 1/e length (linear interpolation).
std::pair<double, double> lengths(const std::vector<double>& rho, double h) {
  double integral = 0, efold = double(rho.size()) * h;
  bool found = false;
  for (std::size_t l = 1; l < rho.size(); ++l) {
    if (!found && rho[l] < std::exp(-1.0)) {
      efold = h * (double(l - 1) + (rho[l - 1] - std::exp(-1.0)) / (rho[l - 1] - rho[l]));
      found = true;
    }
    if (rho[l] <= 0) {
      integral += 0.5 * h * rho[l - 1] * rho[l - 1] / (rho[l - 1] - rho[l]);
      return {integral, efold};
    }
    integral += 0.5 * h * (rho[l - 1] + rho[l]);
  }
  return {integral, efold};
}

double mean_of(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s / double(v.size());
}
double var_of(const std::vector<double>& v) {
  const double m = mean_of(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return s / double(v.size() - 1);
}

}  // namespace

// Over 80 lines: the statistics in the order of stress_field_stats.json (interior rows, deviations, goodness of
// fit on a thinned subsample, intensity in depth, wall columns); each step uses the previous one's rows.
nlohmann::json analyse_k_field(const silo::StressFieldProfile& f, const silo::PileSnapshot& s, const silo::Measurement& m,
                               const FieldAnalysisOptions& o) {
  using nlohmann::json;
  const silo::CgGrid& g = f.grid;
  const double R = f.length_scale, H = f.top_height, support = silo::kernel_support(f.options);
  const double dX = g.dx / R, dx = g.dy / R;
  // Interior rows (grid rows are bottom-up).
  std::vector<std::size_t> rows;
  for (std::size_t k = 0; k < g.ny; ++k) {
    const double y = g.y0 + double(k) * g.dy, depth = (H - y) / R;
    if (depth >= o.top_margin && y - s.floor_y >= support) rows.push_back(k);
  }
  std::reverse(rows.begin(), rows.end());  // top down: increasing depth
  if (rows.size() < 3)
    throw std::runtime_error("K field: fewer than 3 interior rows (depth >= " + std::to_string(o.top_margin) +
                             " R and a kernel support above the floor); use a smaller grid spacing or kernel width");
  auto K = [&](std::size_t j, std::size_t k) {
    const Eigen::Matrix2d sg = g.at(j, k).stress();
    return sg(0, 0) / sg(1, 1);
  };
  const std::size_t nx = g.nx, nr = rows.size();
  std::vector<double> all;
  std::size_t nonpositive = 0;
  std::vector<std::vector<double>> col(nx, std::vector<double>(nr));
  for (std::size_t j = 0; j < nx; ++j)
    for (std::size_t r = 0; r < nr; ++r) {
      const std::size_t k = rows[r];
      if (!(g.at(j, k).stress()(1, 1) > 0))
        throw std::runtime_error("K field: syy <= 0 at an interior node (X = " + std::to_string((g.x0 + double(j) * g.dx - f.origin_x) / R) + ")");
      col[j][r] = K(j, k);
      all.push_back(col[j][r]);
      if (!(col[j][r] > 0)) ++nonpositive;
    }
  // Deviations from the column means (the systematic profile across the width).
  std::vector<double> cmean(nx);
  std::vector<std::vector<double>> dev_depth(nx), dev_width(nr, std::vector<double>(nx));
  for (std::size_t j = 0; j < nx; ++j) {
    cmean[j] = mean_of(col[j]);
    for (std::size_t r = 0; r < nr; ++r) dev_depth[j].push_back(col[j][r] - cmean[j]), dev_width[r][j] = col[j][r] - cmean[j];
  }
  const std::size_t lag_depth = std::min<std::size_t>(nr - 1, std::size_t(std::ceil(2.0 / dx)));
  const std::size_t lag_width = nx - 1;
  const std::vector<double> rho_d = autocorrelation(dev_depth, lag_depth), rho_w = autocorrelation(dev_width, lag_width);
  const auto [int_d, e_d] = lengths(rho_d, dx);
  const auto [int_w, e_w] = lengths(rho_w, dX);

  json out;
  out["interior"] = {{"depth_min", (H - (g.y0 + double(rows.front()) * g.dy)) / R},
                     {"depth_max", (H - (g.y0 + double(rows.back()) * g.dy)) / R},
                     {"rows", nr},
                     {"columns", nx},
                     {"nodes", all.size()}};
  out["kernel"] = f.options.kernel == silo::CgKernel::gaussian ? "gaussian" : "lucy";
  out["width_over_R"] = f.options.width / R;
  out["width_over_d"] = f.options.width / o.particle_size;
  out["particle_size_over_R"] = o.particle_size / R;
  out["K_mean"] = mean_of(all);
  out["K_sd"] = std::sqrt(var_of(all));
  out["K_nonpositive"] = nonpositive;
  std::vector<double> positive;
  for (double v : all)
    if (v > 0) positive.push_back(v);
  const estimation::GammaFit gf = estimation::fit_gamma(positive);
  out["gamma_fit_all_nodes"] = {{"shape", gf.shape}, {"rate", gf.rate}, {"mean", gf.mean()}, {"n", gf.n}};
  // Goodness of fit on a subsample thinned to about one node per two integral scales in each
  // direction (nodes closer than that are strongly correlated, which the bootstrap p-values ignore).
  const std::size_t step_d = std::max<std::size_t>(1, std::size_t(std::ceil(2 * int_d / dx)));
  const std::size_t step_w = std::max<std::size_t>(1, std::size_t(std::ceil(2 * int_w / dX)));
  std::vector<double> thin;
  for (std::size_t r = 0; r < nr; r += step_d)
    for (std::size_t j = 0; j < nx; j += step_w)
      if (col[j][r] > 0) thin.push_back(col[j][r]);
  json gof_json = {{"n", thin.size()}, {"step_depth", double(step_d) * dx}, {"step_width", double(step_w) * dX}};
  if (thin.size() >= 8) {
    estimation::GoodnessOfFitOptions go;
    go.bootstrap_samples = o.bootstrap_samples;
    const estimation::GoodnessOfFit gof = estimation::goodness_of_fit(thin, go);
    gof_json["shape"] = gof.gamma.shape;
    gof_json["rate"] = gof.gamma.rate;
    gof_json["ks"] = gof.ks;
    gof_json["ks_p_value"] = gof.ks_p_value;
    gof_json["ad"] = gof.ad;
    gof_json["ad_p_value"] = gof.ad_p_value;
    gof_json["aic_gamma"] = gof.gamma_aic.aic;
    gof_json["aic_exponential"] = gof.exponential.aic;
    gof_json["aic_lognormal"] = gof.lognormal.aic;
    gof_json["best_by_aic"] = gof.best_by_aic;
  }
  out["goodness_of_fit_thinned"] = gof_json;
  json cd = json::array(), cw = json::array();
  for (std::size_t l = 0; l < rho_d.size(); ++l) cd.push_back({{"lag", double(l) * dx}, {"rho", rho_d[l]}});
  for (std::size_t l = 0; l < rho_w.size(); ++l) cw.push_back({{"lag", double(l) * dX}, {"rho", rho_w[l]}});
  out["correlation_depth"] = cd;
  out["correlation_width"] = cw;
  const double dR = o.particle_size / R;
  out["correlation_length_depth"] = {{"integral_R", int_d}, {"efold_R", e_d}, {"integral_d", int_d / dR}, {"efold_d", e_d / dR}};
  out["correlation_length_width"] = {{"integral_R", int_w}, {"efold_R", e_w}, {"integral_d", int_w / dR}, {"efold_d", e_w / dR}};
  // Intensity in depth (white-noise reading, Var(K_h) ~ I / h): I = var int_{-l0}^{l0} rho = 2 var L_int.
  json cols = json::array();
  for (std::size_t j = 0; j < (nx + 1) / 2; ++j) {
    const std::size_t jm = nx - 1 - j;
    std::vector<double> both = col[j];
    if (jm != j) both.insert(both.end(), col[jm].begin(), col[jm].end());
    const double v = var_of(both);
    cols.push_back({{"abs_X", std::abs((g.x0 + double(j) * g.dx - f.origin_x) / R)},
                    {"mean", mean_of(both)},
                    {"sd", std::sqrt(v)},
                    {"intensity", 2 * v * int_d}});
  }
  std::reverse(cols.begin(), cols.end());  // centre first
  out["columns"] = cols;
  out["intensity_all"] = 2 * var_of(all) * int_d;

  // The wall columns against the wall K(x): traction t_n(y) = sum_c N_c phi_y(y - y_c) (+ the floor
  // image) over the width-mean syy at the same row, both per side.
  json wall = json::array();
  double sum_field[2] = {0, 0}, sum_wall[2] = {0, 0};
  for (std::size_t r = 0; r < nr; ++r) {
    const std::size_t k = rows[r];
    const double y = g.y0 + double(k) * g.dy;
    double avg = 0;
    for (std::size_t j = 0; j < nx; ++j) avg += (j == 0 || j + 1 == nx ? 0.5 : 1.0) * g.at(j, k).stress()(1, 1);
    avg /= double(nx - 1);
    double t[2] = {0, 0};
    for (const auto& c : s.walls) {
      if (c.wall == silo::Boundary::floor) continue;
      const int side = c.wall == silo::Boundary::right_wall ? 1 : 0;
      const double N = side ? -c.force_on_particle.x() : c.force_on_particle.x();
      t[side] += N * (silo::kernel_marginal(f.options, y - c.point.y()) +
                      (f.options.reflect ? silo::kernel_marginal(f.options, y + c.point.y() - 2 * s.floor_y) : 0.0));
    }
    const double kf[2] = {K(0, k), K(nx - 1, k)}, kw[2] = {t[0] / avg, t[1] / avg};
    for (int sd = 0; sd < 2; ++sd) sum_field[sd] += kf[sd], sum_wall[sd] += kw[sd];
    wall.push_back({{"x", (H - y) / R}, {"K_field_left", kf[0]}, {"K_field_right", kf[1]}, {"K_wall_left", kw[0]}, {"K_wall_right", kw[1]}});
  }
  out["wall"] = {{"curve", wall},
                 {"K_field_mean", 0.5 * (sum_field[0] + sum_field[1]) / double(nr)},
                 {"K_wall_mean", 0.5 * (sum_wall[0] + sum_wall[1]) / double(nr)}};
  (void)m;
  return out;
}

}  // namespace janssen::cli
