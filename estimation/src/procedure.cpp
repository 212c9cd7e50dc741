#include "janssen/estimation/procedure.hpp"

#include <algorithm>
#include <cmath>
#include <array>
#include <cstdarg>
#include <cstdio>
#include <functional>
#include <limits>

#include <boost/math/distributions/students_t.hpp>

#include "janssen/check.hpp"
#include "janssen/estimation/bootstrap_intervals.hpp"
#include "janssen/estimation/friction.hpp"
#include "janssen/estimation/moving_average.hpp"
#include "janssen/moments.hpp"

namespace janssen::estimation {

void Options::validate() const {
  const char* fn = "janssen::estimation::Options::validate";
  scan.validate();
  fit.validate();
  gof.validate();
  for (double h : gof_h) check::positive(fn, "gof_h[i]", h);
  check::positive(fn, "prediction_h", prediction_h);
  if (prediction_points < 2) check::fail(fn, "prediction_points", prediction_points, "an integer >= 2");
  check::nonnegative(fn, "top_layer", top_layer);
  check::finite(fn, "x_min", x_min);
  check::finite(fn, "x_max", x_max);
  if (x_min >= 0 && x_max >= 0 && !(x_max > x_min)) check::fail(fn, "x_max", x_max, "a depth > x_min");
  check::nonnegative(fn, "grain_scale", grain_scale);
  verdict.validate();
  intervals.validate();
}

void IntervalOptions::validate() const {
  const char* fn = "janssen::estimation::IntervalOptions::validate";
  if (bootstrap_samples < 19) check::fail(fn, "bootstrap_samples", bootstrap_samples, "an integer >= 19");
  check::positive(fn, "cell", cell);
}

const char* to_string(IntervalMethod m) {
  return m == IntervalMethod::bootstrap_t ? "bootstrap_t" : "jackknife";
}

const char* to_string(Termination t) {
  switch (t) {
    case Termination::success: return "success";
    case Termination::partial: return "partial";
    case Termination::failure: return "failure";
  }
  return "failure";
}

namespace {

constexpr double kZ = 1.959963984540054;  // normal 97.5% quantile

// value x exp(-/+ q se / value): the interval of log(value) +- q se_log mapped back.
Estimate log_interval(double v, double se, double q = kZ) { return {v, se, v * std::exp(-q * se / v), v * std::exp(q * se / v)}; }

void note(Summary& s, const std::string& stage, const std::exception& e) {
  if (!s.message.empty()) s.message += "\n";
  s.message += stage + ": " + e.what();
}

}  // namespace

namespace {

// theta = (kappa_K, I_K, mu_I, alpha) -> (mu_m, kappa, I, lambda).
std::array<double, 4> derived(const double* t) {
  const double m = solve_mu_m(t[3], t[0], t[1], t[2]);
  const double kappa = t[0] * m, I = t[1] * t[2] * t[2];
  return {m, kappa, I, kappa / I};
}

// Joint delete-a-block jackknife covariance of log theta: the plateau's replicates of the wall
// group and alpha refitted without the same blocks' innovations. Influences of block b:
// wall -((B-1)/B)(L_b - mean L) (a block deleted from an average over B blocks), alpha
// -(log alpha_b - mean log alpha_b) (the block's contribution removed outright); covariance
// B/(B-1) sum_b I_b I_b', whose wall block is the plateau's own jackknife covariance.
void joint_covariance(const Plateau& p, const std::vector<double>& alpha_reps, double cov_log[4][4]) {
  const int B = p.blocks;
  std::vector<std::array<double, 4>> infl(static_cast<std::size_t>(B));
  double mean[4] = {0, 0, 0, 0};
  for (int b = 0; b < B; ++b) {
    for (int i = 0; i < 3; ++i) mean[i] += p.replicate_logs[b][i] / B;
    mean[3] += std::log(alpha_reps[b]) / B;
  }
  for (int b = 0; b < B; ++b) {
    for (int i = 0; i < 3; ++i) infl[b][i] = -(B - 1.0) / B * (p.replicate_logs[b][i] - mean[i]);
    infl[b][3] = -(std::log(alpha_reps[b]) - mean[3]);
  }
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      double c = 0;
      for (int b = 0; b < B; ++b) c += infl[b][i] * infl[b][j];
      cov_log[i][j] = B / (B - 1.0) * c;
    }
}

// The weights of the fit (empty: uniform); inverse_model_variance refits at the first estimate.
std::function<double(double)> fit_weight(const Options& o, const NoiseParameters& p0) {
  if (o.weighting != JanssenWeighting::inverse_model_variance) return {};
  const double floor = 1e-3 * variance_inf(p0);
  return [p0, floor](double x) { return 1 / std::max(x > 0 ? variance(p0, x) : 0.0, floor); };
}

// The options with the depth range applied to the scan and the fit.
Options resolved_range(const Options& o, const CrossSections& sections) {
  Options r = o;
  const double top = o.x_min >= 0 ? o.x_min : sections.x.front() + o.top_layer;
  double start = top;
  try {
    start = std::max(top, nonnegative_stress_depth(sections));
  } catch (const std::domain_error&) {
    // the deepest section has S < 0: moving_averages reports it
  }
  r.scan.x_begin = start;
  r.fit.x_begin = top;
  if (o.x_max >= 0) {
    r.scan.x_end = o.x_max;
    r.fit.bottom_layer = std::max(0.0, sections.x.back() - o.x_max);
  }
  return r;
}

// "" or why the fit ran away: alpha beyond 10 x the deepest fitted depth (S does not saturate over
// the data), or S above the hydrostatic line S = x on average over the fitted range.
std::string runaway_reason(const JanssenFit& fit, const CrossSections& sections) {
  if (!(fit.alpha <= 10 * fit.x_end))
    return "alpha = " + check::format_value(fit.alpha) + " exceeds 10 x the deepest fitted depth " +
           check::format_value(fit.x_end) + ": S(x) does not saturate over the data";
  double excess = 0;
  int n = 0;
  for (std::size_t j = 0; j < sections.size(); ++j)
    if (sections.x[j] >= fit.x_begin && sections.x[j] <= fit.x_end) {
      excess += sections.S[j] - sections.x[j];
      ++n;
    }
  if (n > 0 && excess / n > 0)
    return "S(x) lies above the hydrostatic line S = x by " + check::format_value(excess / n) +
           " on average over the fitted range: the walls pull the material down";
  return "";
}

Estimate scaled(const Estimate& e, double c) { return {e.value * c, e.se * c, e.lower * c, e.upper * c}; }

// The joint estimate from the plateau and a first (uniform-weight) fit: the weighted refit, mu_m,
// the joint jackknife covariance of log theta and the log-scale se of the eight quantities
// (order of bootstrap_intervals.hpp: kappa_K, I_K, mu_m, mu_I, alpha, kappa, intensity, lambda).
struct Joint {
  JanssenFit fit;
  std::function<double(double)> weight;
  double cov_log[4][4] = {};
  std::array<double, kQuantities> value{}, se_log{};
};

Joint joint_estimate(const Plateau& pl, const JanssenFit& fit0, const CrossSections& sections, const Options& options) {
  const double kK = pl.kappa_K.value, IK = pl.I_K.value, muI = pl.mu_I.value;
  Joint J;
  J.fit = fit0;
  J.weight = fit_weight(options, NoiseParameters::from_paper(kK, IK, solve_mu_m(fit0.alpha, kK, IK, muI), muI));
  if (J.weight) J.fit = fit_janssen(sections, options.fit, J.weight);
  const std::vector<double> alpha_reps = janssen_fit_block_refits(
      sections, J.fit, options.fit, J.weight, [&pl](double x) { return jackknife_block(pl, x); }, pl.blocks);
  joint_covariance(pl, alpha_reps, J.cov_log);
  const double theta[4] = {kK, IK, muI, J.fit.alpha};
  // Derived f(theta): delta method on the log scale, d log f / d log theta_i by central differences.
  const auto f0 = derived(theta);
  double grad[4][4];  // grad[q][i] = d log f_q / d log theta_i
  const double step = 1e-5;
  for (int i = 0; i < 4; ++i) {
    double tp[4], tm[4];
    std::copy(theta, theta + 4, tp);
    std::copy(theta, theta + 4, tm);
    tp[i] *= std::exp(step);
    tm[i] *= std::exp(-step);
    const auto fp = derived(tp), fm = derived(tm);
    for (int q = 0; q < 4; ++q) grad[q][i] = (std::log(fp[q]) - std::log(fm[q])) / (2 * step);
  }
  double se_f[4];
  for (int q = 0; q < 4; ++q) {
    double v = 0;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) v += grad[q][i] * J.cov_log[i][j] * grad[q][j];
    se_f[q] = std::sqrt(std::max(v, 0.0));
  }
  J.value = {kK, IK, f0[0], muI, J.fit.alpha, f0[1], f0[2], f0[3]};
  J.se_log = {std::sqrt(J.cov_log[0][0]), std::sqrt(J.cov_log[1][1]), se_f[0], std::sqrt(J.cov_log[2][2]),
              std::sqrt(J.cov_log[3][3]), se_f[1], se_f[2], se_f[3]};
  return J;
}

// log se of I = I_K mu_I^2 from the plateau's jackknife alone (it needs no alpha).
double intensity_se_log(const Plateau& pl) {
  const double IK = pl.I_K.value, muI = pl.mu_I.value;
  const double v = pl.cov[1][1] / (IK * IK) + 4 * pl.cov[2][2] / (muI * muI) + 4 * pl.cov[1][2] / (IK * muI);
  return std::sqrt(std::max(v, 0.0));
}

// The wall group of a replicate (kappa_K, I_K, mu_I, intensity) from its plateau.
void wall_group(const Plateau& pl, BootstrapReplicate& r) {
  const int wall_q[4] = {0, 1, 3, 6};
  const double wall_v[4] = {pl.kappa_K.value, pl.I_K.value, pl.mu_I.value,
                            pl.I_K.value * pl.mu_I.value * pl.mu_I.value};
  const double wall_se[4] = {pl.kappa_K.se / pl.kappa_K.value, pl.I_K.se / pl.I_K.value, pl.mu_I.se / pl.mu_I.value,
                             intensity_se_log(pl)};
  for (int i = 0; i < 4; ++i) {
    r.ok[wall_q[i]] = true;
    r.log_value[wall_q[i]] = std::log(wall_v[i]);
    r.se_log[wall_q[i]] = wall_se[i];
  }
}

// A replicate of the shear world: the plateau only (the wall group; alpha and the derived
// quantities left out).
BootstrapReplicate replicate_wall_group(const SyntheticSilo& silo, const Options& options) {
  BootstrapReplicate r;
  try {
    wall_group(plateau_estimate(silo.wall, silo.sections, options.scan), r);
  } catch (const std::exception&) {
    // every quantity left out
  }
  return r;
}

// One bootstrap replicate: the same estimate (resolved options, mu_I method fixed) on a drawn silo.
BootstrapReplicate replicate_estimate(const SyntheticSilo& silo, const Options& options) {
  BootstrapReplicate r;
  Plateau pl;
  try {
    pl = plateau_estimate(silo.wall, silo.sections, options.scan);
  } catch (const std::exception&) {
    return r;  // every quantity left out
  }
  wall_group(pl, r);
  bool runaway = false;
  try {
    const JanssenFit fit = fit_janssen(silo.sections, options.fit);
    runaway = !runaway_reason(fit, silo.sections).empty();
    // A runaway fit enters with its own alpha* and joint-jackknife se like any other replicate
    // (docs/estimation.md, "Runaway replicates"). A value or se that is not finite leaves out
    // alpha and the derived quantities (a runaway replicate then enters as alpha* = +inf).
    const Joint J = joint_estimate(pl, fit, silo.sections, options);
    for (int q = 0; q < kQuantities; ++q)
      if (!(J.value[q] > 0) || !std::isfinite(J.value[q]) || !std::isfinite(J.se_log[q]))
        throw std::domain_error("replicate: a quantity or its se is not finite");
    for (int q = 0; q < kQuantities; ++q) {
      r.ok[q] = true;
      r.log_value[q] = std::log(J.value[q]);
      r.se_log[q] = J.se_log[q];
    }
  } catch (const std::exception&) {
    if (runaway) {
      // no finite alpha* or se: log alpha* = +inf; mu_m, kappa, lambda fall with alpha (friction.hpp).
      const double inf = std::numeric_limits<double>::infinity();
      for (int q : {2, 4, 5, 7}) {
        r.ok[q] = true;
        r.log_value[q] = q == 4 ? inf : -inf;
        r.se_log[q] = 1;
      }
    }
    // otherwise the fit or mu_m failed: alpha and the derived quantities left out
  }
  return r;
}

// Steps 3-5 once plateau and fit exist: mu_m, the joint covariance, alpha and the derived
// quantities with their intervals (options.intervals), the predictions.
void parameters(Summary& s, const CrossSections& sections, const Options& options) {
  const double kK = s.kappa_K.value, IK = s.I_K.value, muI = s.mu_I.value;
  const double t = boost::math::quantile(boost::math::students_t(s.plateau.blocks - 1), 0.975);
  s.intensity = log_interval(IK * muI * muI, IK * muI * muI * intensity_se_log(s.plateau), t);
  s.have_intensity = true;
  s.runaway_reason = runaway_reason(s.fit, sections);
  if (!s.runaway_reason.empty()) {
    s.runaway = true;
    s.verdict.verdict = "runaway";
    s.verdict.reason = s.runaway_reason;
    throw EstimationError("runaway_fit", "runaway: " + s.runaway_reason + "; mu_m, kappa, lambda are undefined");
  }
  const Joint J = joint_estimate(s.plateau, s.fit, sections, options);
  s.fit = J.fit;
  const std::function<double(double)>& weight = J.weight;
  const double mu_m = J.value[2];
  s.alpha_se_model = janssen_fit_model_se(s.fit, sections, NoiseParameters::from_paper(kK, IK, mu_m, muI), weight);
  const double theta[4] = {kK, IK, muI, s.fit.alpha};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) s.covariance[i][j] = theta[i] * theta[j] * J.cov_log[i][j];
  Estimate* out[kQuantities] = {&s.kappa_K, &s.I_K, &s.mu_m, &s.mu_I, &s.alpha, &s.kappa, &s.intensity, &s.lambda};
  for (int q : {2, 4, 5, 6, 7}) *out[q] = log_interval(J.value[q], J.value[q] * J.se_log[q], t);  // wall group: the plateau's
  s.interval_method = IntervalMethod::jackknife;
  if (options.intervals.method == IntervalMethod::bootstrap_t) try {
    const SyntheticSiloOptions silo = bootstrap_silo_options(sections, kK, IK, mu_m, muI, options.intervals.cell);
    Options rep = options;
    rep.scan.friction_ratio = s.plateau.mu_I_method;
    std::array<double, kQuantities> logv{};
    for (int q = 0; q < kQuantities; ++q) logv[q] = std::log(J.value[q]);
    const BootstrapTResult b = bootstrap_t(silo, options.intervals.bootstrap_samples, options.intervals.seed, logv,
                                           [&rep](const SyntheticSilo& x) { return replicate_estimate(x, rep); });
    // The intensity's t* from the shear world: the same model with mu_m = mean(G_h) / kappa_K, G's
    // law from G's own windows instead of alpha (docs/estimation.md, "Shear world").
    BootstrapTResult shear = b;
    if (options.intervals.shear_world) try {
      const double mu_m_shear = s.plateau.G_mean / kK;
      const SyntheticSiloOptions silo_shear =
          bootstrap_silo_options(sections, kK, IK, mu_m_shear, muI, options.intervals.cell);
      shear = bootstrap_t(silo_shear, options.intervals.bootstrap_samples, options.intervals.seed, logv,
                          [&rep](const SyntheticSilo& x) { return replicate_wall_group(x, rep); });
      s.interval_shear_mu_m = mu_m_shear;
    } catch (const std::invalid_argument& e) {
      s.notes.push_back(std::string("interval bootstrap, shear world: ") + e.what() +
                        "; the intensity's interval is drawn at the fitted mu_m");
    }
    for (int q = 0; q < kQuantities; ++q) {
      const BootstrapTResult& bq = q == 6 ? shear : b;
      const std::array<double, 2> ends = bootstrap_t_interval(J.value[q], J.se_log[q], bq.t_lo[q], bq.t_hi[q]);
      out[q]->lower = ends[0];
      out[q]->upper = ends[1];
    }
    s.interval_method = IntervalMethod::bootstrap_t;
    s.interval_bootstrap_samples = b.samples;
  } catch (const std::exception& e) {
    // the jackknife intervals stay; the estimate is not degraded
    s.notes.push_back(std::string("interval bootstrap: ") + e.what() + "; the intervals are the jackknife's");
  }
  s.mu_m_deterministic = 1 / (s.fit.alpha * kK);
  s.have_parameters = true;
  s.verdict = janssen_fit_verdict(sections, s.fit, options.fit, weight, kK, IK, muI, options.verdict);
  std::vector<double> xs;
  const double x_hi = sections.x.back() - options.prediction_h;
  if (x_hi > 0)
    for (int i = 1; i <= options.prediction_points; ++i) xs.push_back(x_hi * i / options.prediction_points);
  s.predictions = predict(kK, IK, mu_m, muI, xs, options.prediction_h);
}

void goodness_of_fit_stage(Summary& s, const WallContacts& wall, const CrossSections& sections, const Options& options) {
  for (double h : options.gof_h) {
    GoodnessOfFitAtH g;
    g.h = h;
    try {
      MovingAverageOptions mo;
      mo.x_begin = options.scan.x_begin;
      mo.x_end = options.scan.x_end;
      const WindowSeries w = moving_averages(wall, sections, h, mo);
      g.result = goodness_of_fit(w.K, options.gof);
      g.ok = true;
      for (const std::string& n : g.result.notes) s.notes.push_back("goodness of fit at h = " + check::format_value(h) + ": " + n);
    } catch (const std::exception& e) {
      g.message = e.what();
      note(s, "goodness of fit at h = " + check::format_value(h), e);
    }
    s.goodness_of_fit.push_back(g);
  }
}

}  // namespace

Summary estimate(const WallContacts& wall, const CrossSections& sections, const Options& requested) {
  requested.validate();
  wall.validate();
  sections.validate();
  const Options options = resolved_range(requested, sections);
  Summary s;
  s.x_min = options.scan.x_begin;
  s.x_max = options.scan.x_end < 0 ? sections.x.back() : options.scan.x_end;
  s.scan = window_scan(wall, sections, options.scan);
  try {
    s.plateau = plateau_estimate(wall, sections, options.scan);
    s.have_plateau = true;
    s.kappa_K = s.plateau.kappa_K;
    s.I_K = s.plateau.I_K;
    s.mu_I = s.plateau.mu_I;
  } catch (const std::exception& e) {
    note(s, "plateau", e);
  }
  try {
    s.fit = fit_janssen(sections, options.fit);
    s.have_fit = true;
  } catch (const std::exception& e) {
    note(s, "janssen fit", e);
  }
  if (s.have_plateau && s.have_fit) {
    try {
      parameters(s, sections, options);
    } catch (const std::exception& e) {
      note(s, s.runaway ? "janssen fit" : "friction coefficients", e);
    }
  }
  if (s.have_intensity && options.grain_scale > 0) {
    s.grain_scale = options.grain_scale;
    s.I_K_grain = scaled(s.I_K, options.grain_scale);
    s.intensity_grain = scaled(s.intensity, options.grain_scale);
    s.have_grain = true;
  }
  goodness_of_fit_stage(s, wall, sections, options);
  for (const ScanRow& r : s.scan)
    if (!r.ok || !r.mu_I_ok) {
      if (!s.message.empty()) s.message += "\n";
      s.message += "window scan at h = " + check::format_value(r.h) + (r.ok ? " (mu_I)" : "") + ": " + r.message;
    }
  s.termination = !s.have_parameters && !(s.runaway && s.have_plateau) ? Termination::failure
                  : s.message.empty() ? Termination::success
                                      : Termination::partial;
  return s;
}

namespace {

std::string line(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
std::string line(const char* fmt, ...) {
  char buf[512];
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  return std::string(buf) + "\n";
}

}  // namespace

std::string Summary::brief_report() const {
  char buf[512];
  if (!have_parameters) {
    std::snprintf(buf, sizeof buf, "estimation %s: %s", to_string(termination), message.c_str());
  } else {
    std::snprintf(buf, sizeof buf,
                  "estimation %s: kappa_K = %.4g +- %.2g, I_K = %.4g +- %.2g, mu_m = %.4g +- %.2g, "
                  "mu_I = %.4g +- %.2g, alpha = %.4g +- %.2g",
                  to_string(termination), kappa_K.value, kappa_K.se, I_K.value, I_K.se, mu_m.value, mu_m.se,
                  mu_I.value, mu_I.se, alpha.value, alpha.se);
  }
  return buf;
}

std::string Summary::full_report() const {
  std::string r = line("termination: %s", to_string(termination));
  if (!message.empty()) r += "message:\n" + message + "\n";
  r += line("\nparameter        estimate     std.err    95%% interval");
  auto row = [&](const char* name, const Estimate& e, bool have) {
    if (have) r += line("%-14s %10.5g %11.3g    [%.5g, %.5g]", name, e.value, e.se, e.lower, e.upper);
    else r += line("%-14s %10s", name, "--");
  };
  row("kappa_K", kappa_K, have_plateau);
  row("I_K", I_K, have_plateau);
  row("mu_I", mu_I, have_plateau);
  row("alpha", alpha, have_parameters);
  row("mu_m", mu_m, have_parameters);
  row("kappa", kappa, have_parameters);
  row("intensity", intensity, have_intensity);
  if (have_grain) {
    r += line("(grain units: x R / sqrt(a b) = %.5g)", grain_scale);
    row("I_K_grain", I_K_grain, true);
    row("intensity_grain", intensity_grain, true);
  }
  row("lambda", lambda, have_parameters);
  if (have_fit) {
    r += line("\nJanssen fit over x in [%.4g, %.4g], %zu sections: alpha = %.6g, GSL %s (%s, %d iterations),",
              fit.x_begin, fit.x_end, fit.points, fit.alpha, fit.gsl_status.c_str(), fit.stop_reason.c_str(),
              fit.iterations);
    r += line("  residual sd %.4g, lsq se %.3g (independent residuals), model se %.3g",
              fit.residual_sd, fit.alpha_se_lsq, have_parameters ? alpha_se_model : 0.0);
    r += line("  deterministic Janssen: kappa = 1/alpha = %.5g, mu = 1/(alpha kappa_K) = %.5g", fit.kappa_deterministic,
              have_parameters ? mu_m_deterministic : 0.0);
    if (verdict.tested)
      r += line("  verdict: %s (cusum of the whitened innovations T = %.4g, bootstrap p = %.3g over %d profiles)",
                verdict.verdict.c_str(), verdict.statistic, verdict.p_value, verdict.bootstrap_samples);
    else
      r += line("  verdict: %s%s%s", verdict.verdict.c_str(), verdict.reason.empty() ? "" : ": ", verdict.reason.c_str());
  }
  r += line("depth range: scan x in [%.4g, %.4g]", x_min, x_max);
  for (const std::string& n : notes) r += line("note: %s", n.c_str());
  r += line("\nwindow scan (non-overlapping windows; plateau h in [%.3g, %.3g], %d jackknife blocks; mu_I by %s)",
            plateau.h_lo, plateau.h_hi, plateau.blocks, to_string(scan.empty() ? plateau.mu_I_method : scan.front().mu_I_method));
  r += line("%6s %7s %5s %10s %10s %9s %8s %9s %8s %9s %8s", "h", "windows", "zeros", "k", "lambda", "kappa_K", "se",
            "I_K", "se", "mu_I", "se");
  for (const ScanRow& s : scan) {
    if (s.ok && s.mu_I_ok)
      r += line("%6.3g %7zu %5zu %10.5g %10.5g %9.5g %8.3g %9.5g %8.3g %9.5g %8.3g", s.h, s.windows, s.zeros,
                s.fit.shape, s.fit.rate, s.kappa_K.value, s.kappa_K.se, s.I_K.value, s.I_K.se, s.mu_I.value, s.mu_I.se);
    else if (s.ok)
      r += line("%6.3g %7zu %5zu %10.5g %10.5g %9.5g %8.3g %9.5g %8.3g %9s %8s", s.h, s.windows, s.zeros,
                s.fit.shape, s.fit.rate, s.kappa_K.value, s.kappa_K.se, s.I_K.value, s.I_K.se, "--", "--");
    else
      r += line("%6.3g  failed: %s", s.h, s.message.c_str());
  }
  r += line("\ngoodness of fit of Gamma(k, lambda) to K_h (bootstrap p-values)");
  r += line("%6s %6s %6s %8s %7s %8s %7s %10s %10s %10s  %s", "h", "n", "zeros", "KS", "p", "AD", "p", "AIC gamma",
            "AIC exp", "AIC lnorm", "best");
  for (const GoodnessOfFitAtH& g : goodness_of_fit) {
    if (g.ok) {
      const GoodnessOfFit& q = g.result;
      r += line("%6.3g %6zu %6zu %8.4f %7.3f %8.4f %7.3f %10.2f %10.2f %10.2f  %s", g.h, q.n, q.n_censored, q.ks,
                q.ks_p_value, q.ad, q.ad_p_value, q.gamma_aic.aic, q.exponential.aic, q.lognormal.aic,
                q.best_by_aic.c_str());
    } else {
      r += line("%6.3g  failed: %s", g.h, g.message.c_str());
    }
  }
  return r;
}

}  // namespace janssen::estimation
