#include "janssen/mc/grid.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "janssen/check.hpp"

namespace janssen::mc {

namespace {
constexpr const char* kFn = "janssen::mc::GridSolver";
}

void GridOptions::validate() const {
  check::positive("janssen::mc::GridOptions::validate", "cell", cell);
  check::in_range("janssen::mc::GridOptions::validate", "surface_grading", surface_grading, 0, 1);
  if (bisections < 0 || bisections > 20)
    check::fail("janssen::mc::GridOptions::validate", "bisections", bisections, "an integer in 0..20");
}

GridSolver::GridSolver(const NoiseParameters& params, std::vector<double> depths, const GridOptions& options)
    : PathSolver(kFn, std::move(depths)), params_(params), options_(options) {
  options_.validate();
  const std::vector<double>& z = this->depths();
  const double d = options_.cell, tiny = 1e-9 * d;
  if (z.back() / d > 1e8)
    check::fail(kFn, "options.cell", d, "a cell giving at most 1e8 cells up to the deepest depth");
  // Graded surface layer: points X (1 + g)^-k below X = d ceil(1/g), down to 1e-4 d.
  std::vector<double> graded;
  double X = 0;
  if (options_.surface_grading > 0) {
    X = d * std::ceil(1 / options_.surface_grading);
    for (double b = X; b > 1e-4 * d; b /= 1 + options_.surface_grading) graded.push_back(b);
    std::reverse(graded.begin(), graded.end());
  }
  bounds_.push_back(0);
  std::size_t j = 0;
  for (long k = 1;; ++k) {
    const std::size_t kk = static_cast<std::size_t>(k);
    const double g = kk <= graded.size() ? graded[kk - 1] : X + static_cast<double>(kk - graded.size()) * d;
    while (j < z.size() && z[j] <= g + tiny) {  // observation depth at or just past this grid point
      if (z[j] > bounds_.back() + tiny || bounds_.size() == 1) bounds_.push_back(z[j]);
      // else: within rounding of the previous boundary, recorded there
      observed_.push_back(static_cast<int>(bounds_.size()) - 2);  // cell ending at this depth
      ++j;
    }
    if (j == z.size()) break;
    if (g > bounds_.back() + tiny) bounds_.push_back(g);
  }
  for (int l = 0; l < options_.bisections; ++l) {  // halve every cell
    std::vector<double> b{0.0};
    for (std::size_t k = 1; k < bounds_.size(); ++k) {
      b.push_back(0.5 * (bounds_[k - 1] + bounds_[k]));
      b.push_back(bounds_[k]);
    }
    bounds_.swap(b);
    for (int& c : observed_) c = 2 * c + 1;
  }
  const bool det = params_.deterministic();
  for (std::size_t k = 0; k + 1 < bounds_.size(); ++k) {
    const double L = bounds_[k + 1] - bounds_[k];
    const double a = det ? 1.0 : params_.shape_rate();
    cell_.emplace_back(a * L);
    half_.emplace_back(a * L * 0.5);
  }
}

void GridSolver::draw_increments(RandomStream& rng, double* Y) const {
  const std::size_t n = cell_.size();
  if (params_.deterministic()) {
    for (std::size_t k = 0; k < n; ++k) Y[k] = params_.kappa() * (bounds_[k + 1] - bounds_[k]);
    return;
  }
  const double inv_lambda = 1 / params_.lambda();
  for (std::size_t k = 0; k < n; ++k) Y[k] = cell_[k].sample(rng) * inv_lambda;
}

void GridSolver::solve_path(PathWorkspace&, std::uint64_t seed, std::uint64_t path, double* out) const {
  RandomStream rng(seed, options_.stream_id, path);
  const bool det = params_.deterministic();
  const double inv_lambda = det ? 0 : 1 / params_.lambda();
  double S = 0;
  std::size_t j = 0;
  for (std::size_t k = 0; k < cell_.size(); ++k) {
    const double L = bounds_[k + 1] - bounds_[k];
    const double Y = det ? params_.kappa() * L : cell_[k].sample(rng) * inv_lambda;
    S = exact_cell_update(S, L, Y);
    while (j < observed_.size() && observed_[j] == static_cast<int>(k)) out[j++] = S;
  }
}

void GridSolver::solve_path_coupled(std::uint64_t seed, std::uint64_t path, std::uint64_t substream,
                                    double* fine, double* coarse) const {
  RandomStream rng(seed, options_.stream_id, path, substream);
  const bool det = params_.deterministic();
  const double inv_lambda = det ? 0 : 1 / params_.lambda();
  double Sf = 0, Sc = 0;
  std::size_t j = 0;
  for (std::size_t k = 0; k < cell_.size(); ++k) {
    const double L = bounds_[k + 1] - bounds_[k];
    const double Y1 = det ? params_.kappa() * L * 0.5 : half_[k].sample(rng) * inv_lambda;
    const double Y2 = det ? params_.kappa() * L * 0.5 : half_[k].sample(rng) * inv_lambda;
    Sf = exact_cell_update(exact_cell_update(Sf, 0.5 * L, Y1), 0.5 * L, Y2);
    Sc = exact_cell_update(Sc, L, Y1 + Y2);
    for (; j < observed_.size() && observed_[j] == static_cast<int>(k); ++j) {
      fine[j] = Sf;
      coarse[j] = Sc;
    }
  }
}

double GridSolver::mean_bias_factor(const NoiseParameters& p, double d) {
  check::positive("janssen::mc::GridSolver::mean_bias_factor", "d", d);
  if (p.deterministic()) return 1;
  // B(d) = lambda [(1 + 1/lambda)^{1 - a d} - 1] / (1 - a d); P1 d / (1 - exp(-P1 d)).
  const double L = std::log1p(1 / p.lambda()), t = 1 - p.shape_rate() * d;
  const double B = std::abs(t * L) < 1e-8 ? p.lambda() * L * (1 + 0.5 * t * L) : p.lambda() * std::expm1(t * L) / t;
  const double w = p.P1() * d;
  return B * w / -std::expm1(-w);
}

double GridSolver::mean_bias_coefficient(const NoiseParameters& p) {
  if (p.deterministic()) return 0;
  // (lambda + 1/2) log1p(1/lambda) - 1, by its series 1/(12 lambda^2) - ... for large lambda.
  const double lam = p.lambda();
  double g;
  if (lam > 1e3) {
    const double y = 1 / lam;
    g = y * y * (1.0 / 12 - y / 12 + y * y * 3.0 / 40);
  } else {
    g = (lam + 0.5) * std::log1p(1 / lam) - 1;
  }
  return -p.shape_rate() * g;
}

}  // namespace janssen::mc
