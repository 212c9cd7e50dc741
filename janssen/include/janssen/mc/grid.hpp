#pragma once
// Grid solver: exact Gamma(a L, lambda) increments Y over each cell of length L and the exact
// cell update S <- S exp(-Y) + L (1 - exp(-Y)) / Y (expm1; Y == 0 gives S + L). Weak order 1 in
// the cell size d: at every point of a uniform grid E S_N = beta(d) E S(x) with
//   beta(d) = P1 d B(d) / (1 - exp(-P1 d)),  B(d) = int_0^1 (1 + s / lambda)^{-a d} ds,
//   beta - 1 = -a [(lambda + 1/2) log1p(1/lambda) - 1] d + O(d^2).
// Cells: multiples of `cell` (optionally graded near the surface) merged with the observation
// depths (so each is a grid point). beta(d) holds for uniform cells.
#include <cstdint>

#include "janssen/mc/random.hpp"
#include "janssen/mc/solver.hpp"
#include "janssen/noise_parameters.hpp"
#include "janssen/random_streams.hpp"

namespace janssen::mc {

struct GridOptions {
  double cell = 0.05;                          // cell size d, finite > 0. Default 0.05.
  // g in [0, 1]: 0 = uniform cells. g > 0: below X = d ceil(1/g) the cells are graded, cell
  // [b / (1 + g), b] for b = X (1 + g)^-k down to 1e-4 d, so a cell near depth x is about g x
  // long (the scheme's relative bias at small x and h is then O(g) instead of O(d / x)).
  double surface_grading = 0;
  int bisections = 0;                          // halve every cell this many times (0..20)
  std::uint64_t stream_id = streams::kGrid;    // Philox stream of the increments
  void validate() const;
};

class GridSolver : public PathSolver {
 public:
  GridSolver(const NoiseParameters& params, std::vector<double> depths, const GridOptions& options = {});
  std::string name() const override { return "grid"; }
  void solve_path(PathWorkspace& workspace, std::uint64_t seed, std::uint64_t path,
                  double* out) const override;
  // Coupled pair for Richardson and multilevel: every cell is split in two halves with
  // independent increments Y1, Y2; `fine` is the solution on the halves, `coarse` on the cells
  // with increments Y1 + Y2. Substream separates the levels of a multilevel run.
  void solve_path_coupled(std::uint64_t seed, std::uint64_t path, std::uint64_t substream,
                          double* fine, double* coarse) const;

  // Cell boundaries 0 = b_0 < b_1 < ... (observation depths included) and the increments
  // of one path (used by the CVODE solver, which shares this grid).
  const std::vector<double>& boundaries() const { return bounds_; }
  const std::vector<int>& depth_cells() const { return observed_; }
  void draw_increments(RandomStream& rng, double* increments) const;

  // beta(d) of the header comment and its first-order coefficient -a[(lambda+1/2)log1p(1/lambda)-1].
  static double mean_bias_factor(const NoiseParameters& params, double d);
  static double mean_bias_coefficient(const NoiseParameters& params);

 private:
  NoiseParameters params_;
  GridOptions options_;
  std::vector<double> bounds_;
  std::vector<int> observed_;          // observed_[j] = index of the cell ending at depth j
  std::vector<GammaSampler> cell_, half_;
};

// Exact cell update S exp(-Y) + L (1 - exp(-Y)) / Y, Y >= 0 (Y == 0: S + L).
inline double exact_cell_update(double S, double L, double Y);

}  // namespace janssen::mc

#include <cmath>
inline double janssen::mc::exact_cell_update(double S, double L, double Y) {
  // Y < 1e-8: exp(-Y) = 1 - Y and (1 - exp(-Y))/Y = 1 - Y/2 to 1e-16 (also avoids the
  // precision loss of subnormal Y).
  if (Y < 1e-8) return S * (1 - Y) + L * (1 - 0.5 * Y);
  const double em1 = std::expm1(-Y);  // exp(-Y) - 1
  return S * (1 + em1) - L * em1 / Y;
}
