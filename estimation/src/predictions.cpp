#include "janssen/estimation/predictions.hpp"

#include <cmath>

#include "janssen/check.hpp"
#include "janssen/moments.hpp"

namespace janssen::estimation {

Predictions predict(double kappa_K, double I_K, double mu_m, double mu_I, const std::vector<double>& x, double h) {
  const char* fn = "janssen::estimation::predict";
  check::positive(fn, "h", h);
  const NoiseParameters p = NoiseParameters::from_paper(kappa_K, I_K, mu_m, mu_I);
  Predictions out;
  out.h = h;
  out.mu_m = mu_m;
  for (double xi : x) {
    check::positive(fn, "x[i]", xi);
    out.x.push_back(xi);
    out.S_mean.push_back(mean(p, xi));
    out.S_sd.push_back(std::sqrt(variance(p, xi)));
    out.normal_mean.push_back(window_mean(p, xi, h) / mu_m);
    out.normal_sd.push_back(mu_I > 0 ? std::sqrt(window_variance(p, xi, h)) / mu_I : 0.0);
    out.K_mean.push_back(kappa_K);
    out.K_sd.push_back(std::sqrt(I_K / h));
  }
  return out;
}

double janssen_fit_model_se(const JanssenFit& fit, const CrossSections& sections, const NoiseParameters& p,
                            const std::function<double(double)>& weight) {
  check::positive("janssen::estimation::janssen_fit_model_se", "fit.alpha", fit.alpha);
  const double P1 = p.P1();
  double info = 0, quad = 0, acc = 0, x_prev = 0;
  bool first = true;
  for (std::size_t j = 0; j < sections.size(); ++j) {
    const double x = sections.x[j];
    if (x < fit.x_begin || x > fit.x_end) continue;
    const double w = weight ? weight(x) : 1.0;
    const double J = janssen_mean_dalpha(fit.alpha, x);
    const double u = w * J;
    const double V = x > 0 ? variance(p, x) : 0.0;
    // acc = sum_{i<j} u_i V_i exp(-P1 (x_j - x_i)).
    if (!first) acc *= std::exp(-P1 * (x - x_prev));
    quad += u * u * V + 2 * u * acc;
    acc += u * V;
    info += w * J * J;
    x_prev = x;
    first = false;
  }
  return std::sqrt(quad) / info;
}

}  // namespace janssen::estimation
