#include "janssen/estimation/procedure.hpp"

#include <algorithm>
#include <cmath>
#include <array>
#include <cstdarg>
#include <cstdio>
#include <functional>

#include <boost/math/distributions/students_t.hpp>

#include "janssen/check.hpp"
#include "janssen/estimation/friction.hpp"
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

Summary estimate(const WallContacts& wall, const CrossSections& sections, const Options& options) {
  options.validate();
  wall.validate();
  sections.validate();
  Summary s;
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
      const double kK = s.kappa_K.value, IK = s.I_K.value, muI = s.mu_I.value;
      double mu_m = solve_mu_m(s.fit.alpha, kK, IK, muI);
      std::function<double(double)> weight;
      if (options.weighting == JanssenWeighting::inverse_model_variance) {
        const NoiseParameters p0 = NoiseParameters::from_paper(kK, IK, mu_m, muI);
        const double floor = 1e-3 * variance_inf(p0);
        weight = [p0, floor](double x) { return 1 / std::max(x > 0 ? variance(p0, x) : 0.0, floor); };
        s.fit = fit_janssen(sections, options.fit, weight);
        mu_m = solve_mu_m(s.fit.alpha, kK, IK, muI);
      }
      const NoiseParameters p = NoiseParameters::from_paper(kK, IK, mu_m, muI);
      const double alpha_se = janssen_fit_model_se(s.fit, sections, p, weight);
      s.alpha = log_interval(s.fit.alpha, alpha_se);
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) s.covariance[i][j] = s.plateau.cov[i][j];
      s.covariance[3][3] = alpha_se * alpha_se;
      // Derived quantities f(theta), theta = (kappa_K, I_K, mu_I, alpha); delta method by central differences.
      const double theta[4] = {kK, IK, muI, s.fit.alpha};
      auto derived = [](const double* t) {
        const double m = solve_mu_m(t[3], t[0], t[1], t[2]);
        const double kappa = t[0] * m, I = t[1] * t[2] * t[2];
        return std::array<double, 4>{m, kappa, I, kappa / I};
      };
      const auto f0 = derived(theta);
      double grad[4][4];  // grad[q][i] = d f_q / d theta_i
      for (int i = 0; i < 4; ++i) {
        double tp[4], tm[4];
        std::copy(theta, theta + 4, tp);
        std::copy(theta, theta + 4, tm);
        const double step = 1e-5 * theta[i];
        tp[i] += step;
        tm[i] -= step;
        const auto fp = derived(tp), fm = derived(tm);
        for (int q = 0; q < 4; ++q) grad[q][i] = (fp[q] - fm[q]) / (2 * step);
      }
      double se[4];
      for (int q = 0; q < 4; ++q) {
        double v = 0;
        for (int i = 0; i < 4; ++i)
          for (int j = 0; j < 4; ++j) v += grad[q][i] * s.covariance[i][j] * grad[q][j];
        se[q] = std::sqrt(std::max(v, 0.0));
      }
      // Derived quantities depend on the jackknife covariance (B - 1 degrees of freedom): t quantile.
      const double t = boost::math::quantile(boost::math::students_t(s.plateau.blocks - 1), 0.975);
      s.mu_m = log_interval(f0[0], se[0], t);
      s.kappa = log_interval(f0[1], se[1], t);
      s.intensity = log_interval(f0[2], se[2], t);
      s.lambda = log_interval(f0[3], se[3], t);
      s.mu_m_deterministic = 1 / (s.fit.alpha * kK);
      s.have_parameters = true;
      std::vector<double> xs;
      const double x_hi = sections.x.back() - options.prediction_h;
      if (x_hi > 0)
        for (int i = 1; i <= options.prediction_points; ++i) xs.push_back(x_hi * i / options.prediction_points);
      s.predictions = predict(kK, IK, mu_m, muI, xs, options.prediction_h);
    } catch (const std::exception& e) {
      note(s, "friction coefficients", e);
    }
  }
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
    } catch (const std::exception& e) {
      g.message = e.what();
      note(s, "goodness of fit at h = " + check::format_value(h), e);
    }
    s.goodness_of_fit.push_back(g);
  }
  for (const ScanRow& r : s.scan)
    if (!r.ok || !r.mu_I_ok) {
      if (!s.message.empty()) s.message += "\n";
      s.message += "window scan at h = " + check::format_value(r.h) + (r.ok ? " (mu_I)" : "") + ": " + r.message;
    }
  s.termination = !s.have_parameters ? Termination::failure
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
  row("intensity", intensity, have_parameters);
  row("lambda", lambda, have_parameters);
  if (have_fit) {
    r += line("\nJanssen fit over x in [%.4g, %.4g], %zu sections: alpha = %.6g, GSL %s (%s, %d iterations),",
              fit.x_begin, fit.x_end, fit.points, fit.alpha, fit.gsl_status.c_str(), fit.stop_reason.c_str(),
              fit.iterations);
    r += line("  residual sd %.4g, lsq se %.3g (independent residuals), model se %.3g",
              fit.residual_sd, fit.alpha_se_lsq, have_parameters ? alpha.se : 0.0);
    r += line("  deterministic Janssen: kappa = 1/alpha = %.5g, mu = 1/(alpha kappa_K) = %.5g", fit.kappa_deterministic,
              have_parameters ? mu_m_deterministic : 0.0);
  }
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
