#include "janssen/estimation/janssen_fit.hpp"

#include <cmath>
#include <vector>

#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_matrix.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <gsl/gsl_vector.h>

#include "janssen/check.hpp"

namespace janssen::estimation {

void JanssenFitOptions::validate() const {
  const char* fn = "janssen::estimation::JanssenFitOptions::validate";
  check::nonnegative(fn, "bottom_layer", bottom_layer);
  if (!std::isfinite(x_begin)) check::fail(fn, "x_begin", x_begin, "a finite depth (negative: first section)");
  if (max_iterations < 1) check::fail(fn, "max_iterations", max_iterations, "an integer >= 1");
  if (!(xtol > 0 && xtol < 1)) check::fail(fn, "xtol", xtol, "a value in (0, 1)");
  if (!(gtol > 0 && gtol < 1)) check::fail(fn, "gtol", gtol, "a value in (0, 1)");
  if (!(ftol >= 0 && ftol < 1)) check::fail(fn, "ftol", ftol, "a value in [0, 1)");
}

double janssen_mean(double alpha, double x) { return -alpha * std::expm1(-x / alpha); }

double janssen_mean_dalpha(double alpha, double x) {
  // d/dalpha alpha (1 - e^-u), u = x / alpha: 1 - e^-u - u e^-u.
  const double u = x / alpha;
  return -std::expm1(-u) - u * std::exp(-u);
}

namespace {

struct FitData {
  const std::vector<double>* x;
  const std::vector<double>* S;
};

int residuals(const gsl_vector* p, void* data, gsl_vector* f) {
  const auto* d = static_cast<const FitData*>(data);
  const double alpha = gsl_vector_get(p, 0);
  if (!(alpha > 0)) return GSL_EDOM;
  for (std::size_t i = 0; i < d->x->size(); ++i) gsl_vector_set(f, i, janssen_mean(alpha, (*d->x)[i]) - (*d->S)[i]);
  return GSL_SUCCESS;
}

int jacobian(const gsl_vector* p, void* data, gsl_matrix* J) {
  const auto* d = static_cast<const FitData*>(data);
  const double alpha = gsl_vector_get(p, 0);
  if (!(alpha > 0)) return GSL_EDOM;
  for (std::size_t i = 0; i < d->x->size(); ++i) gsl_matrix_set(J, i, 0, janssen_mean_dalpha(alpha, (*d->x)[i]));
  return GSL_SUCCESS;
}

std::string gsl_flag_name(int status) {
  switch (status) {
    case GSL_EMAXITER: return "GSL_EMAXITER";
    case GSL_ENOPROG: return "GSL_ENOPROG";
    case GSL_EDOM: return "GSL_EDOM";
    case GSL_EBADFUNC: return "GSL_EBADFUNC";
    case GSL_ESING: return "GSL_ESING";
    default: return "GSL_status_" + std::to_string(status);
  }
}

struct HandlerGuard {
  gsl_error_handler_t* old = gsl_set_error_handler_off();
  ~HandlerGuard() { gsl_set_error_handler(old); }
};

}  // namespace

JanssenFit fit_janssen(const CrossSections& sections, const JanssenFitOptions& options,
                       const std::function<double(double)>& weight) {
  const char* fn = "janssen::estimation::fit_janssen";
  sections.validate();
  options.validate();
  JanssenFit out;
  out.x_begin = options.x_begin < 0 ? sections.x.front() : options.x_begin;
  out.x_end = sections.x.back() - options.bottom_layer;
  std::vector<double> x, S, w;
  double s_max = 0;
  for (std::size_t j = 0; j < sections.size(); ++j) {
    if (sections.x[j] < out.x_begin || sections.x[j] > out.x_end) continue;
    x.push_back(sections.x[j]);
    S.push_back(sections.S[j]);
    s_max = std::max(s_max, sections.S[j]);
    const double wj = weight ? weight(sections.x[j]) : 1.0;
    if (!(std::isfinite(wj) && wj > 0)) check::fail(fn, "weight(x)", wj, "a finite weight > 0");
    w.push_back(wj);
  }
  if (x.size() < 3)
    throw std::invalid_argument(std::string(fn) + ": only " + std::to_string(x.size()) + " sections lie in [" +
                                check::format_value(out.x_begin) + ", " + check::format_value(out.x_end) +
                                "] (after excluding the bottom layer " + check::format_value(options.bottom_layer) +
                                "): expected at least 3");
  if (!(s_max > 0)) throw std::invalid_argument(std::string(fn) + ": S is 0 at every section in the fitted range");
  out.points = x.size();

  HandlerGuard guard;
  FitData data{&x, &S};
  gsl_multifit_nlinear_fdf fdf;
  fdf.f = residuals;
  fdf.df = jacobian;
  fdf.fvv = nullptr;
  fdf.n = x.size();
  fdf.p = 1;
  fdf.params = &data;
  gsl_multifit_nlinear_parameters params = gsl_multifit_nlinear_default_parameters();
  gsl_multifit_nlinear_workspace* work = gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &params, x.size(), 1);
  if (!work) throw EstimationError("GSL_ENOMEM", std::string(fn) + ": gsl_multifit_nlinear_alloc failed");
  gsl_vector* p0 = gsl_vector_alloc(1);
  gsl_matrix* covar = gsl_matrix_alloc(1, 1);
  gsl_vector_view wv = gsl_vector_view_array(w.data(), w.size());
  // Start: 1.1 x the largest S in the range (the mean curve rises towards alpha from below).
  gsl_vector_set(p0, 0, 1.1 * s_max);
  int info = 0;
  int status = gsl_multifit_nlinear_winit(p0, &wv.vector, &fdf, work);
  if (status == GSL_SUCCESS)
    status = gsl_multifit_nlinear_driver(static_cast<std::size_t>(options.max_iterations), options.xtol, options.gtol,
                                         options.ftol, nullptr, nullptr, &info, work);
  double alpha = 0, chisq = 0;
  if (status == GSL_SUCCESS) {
    alpha = gsl_vector_get(gsl_multifit_nlinear_position(work), 0);
    gsl_blas_ddot(gsl_multifit_nlinear_residual(work), gsl_multifit_nlinear_residual(work), &chisq);
    status = gsl_multifit_nlinear_covar(gsl_multifit_nlinear_jac(work), 0.0, covar);
  }
  const double c00 = gsl_matrix_get(covar, 0, 0);
  out.iterations = static_cast<int>(gsl_multifit_nlinear_niter(work));
  out.gsl_status = gsl_strerror(status);
  gsl_vector_free(p0);
  gsl_matrix_free(covar);
  gsl_multifit_nlinear_free(work);
  if (status != GSL_SUCCESS)
    throw EstimationError(gsl_flag_name(status), std::string(fn) + ": GSL nonlinear least squares failed: " + out.gsl_status);
  if (!(alpha > 0 && std::isfinite(alpha)))
    throw EstimationError("GSL_EDOM", std::string(fn) + ": the fit ended at alpha = " + check::format_value(alpha));
  out.alpha = alpha;
  out.rss = chisq;
  const double dof = static_cast<double>(x.size() - 1);
  out.residual_sd = std::sqrt(chisq / dof);
  // Uniform weights: scale (J^T J)^-1 by the residual variance; given weights are taken as 1/variance.
  out.alpha_se_lsq = std::sqrt(weight ? c00 : c00 * chisq / dof);
  out.kappa_deterministic = 1 / alpha;
  out.stop_reason = info == 1 ? "small step" : info == 2 ? "small gradient" : "small cost change";
  return out;
}

std::vector<double> janssen_fit_block_refits(const CrossSections& sections, const JanssenFit& fit,
                                             const JanssenFitOptions& options,
                                             const std::function<double(double)>& weight,
                                             const std::function<int(double)>& block_of, int blocks) {
  const double alpha = fit.alpha;
  const std::size_t n = sections.size();
  std::vector<double> eps(n), decay(n);
  std::vector<int> block(n);
  for (std::size_t j = 0; j < n; ++j) {
    const double x0 = j > 0 ? sections.x[j - 1] : 0.0, S0 = j > 0 ? sections.S[j - 1] : 0.0;
    const double dx = sections.x[j] - x0;
    decay[j] = std::exp(-dx / alpha);
    eps[j] = sections.S[j] - (S0 * decay[j] - alpha * std::expm1(-dx / alpha));
    block[j] = block_of(0.5 * (x0 + sections.x[j]));
  }
  std::vector<double> out;
  CrossSections deleted = sections;
  for (int b = 0; b < blocks; ++b) {
    double removed = 0;  // sum_{j <= i, block b} e^{-(x_i - x_j)/alpha} eps_j
    for (std::size_t i = 0; i < n; ++i) {
      removed = removed * decay[i] + (block[i] == b ? eps[i] : 0.0);
      deleted.S[i] = sections.S[i] - removed;
    }
    out.push_back(fit_janssen(deleted, options, weight).alpha);
  }
  return out;
}

}  // namespace janssen::estimation
