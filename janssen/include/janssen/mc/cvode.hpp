#pragma once
// CVODE solver (SUNDIALS 6.4, BDF, dense linear solver) for dS/dx = f(x, S, G(x)), S(0) = 0,
// with a piecewise-constant noise field on the grid of GridSolver: in cell k (length L_k,
// increment Y_k ~ Gamma(a L_k, lambda) of the base noise (kappa, lambda)),
//   G(x) = kappa(x) / kappa * Y_k / L_k        (mean kappa(x); kappa(x) = kappa when no profile).
// Default f = 1 - G S (analytic Jacobian -G). CVODE is re-initialised at every cell boundary and
// the stop time is set to the boundary before every CVode call; S >= 0 is imposed as a CVODE
// constraint. Every negative SUNDIALS flag throws SolverError with the flag name
// (CVodeGetReturnFlagName) and the depth. With the default f and no profile it reproduces the
// exact cell update of GridSolver to about rtol.
#include <cstdint>
#include <functional>
#include <memory>

#include "janssen/mc/grid.hpp"
#include "janssen/mc/solver.hpp"
#include "janssen/noise_parameters.hpp"
#include "janssen/random_streams.hpp"

namespace janssen::mc {

struct CvodeOptions {
  double cell = 0.05;                 // noise cell size d, finite > 0
  double surface_grading = 0;         // GridOptions::surface_grading
  double rtol = 1e-8;                 // CVODE relative tolerance, in [1e-14, 1e-2]
  double atol = 1e-12;                // CVODE absolute tolerance on S, finite > 0
  long max_steps = 50000;             // CVodeSetMaxNumSteps per cell, >= 1
  std::uint64_t stream_id = streams::kCvode;  // set to streams::kGrid to share GridSolver's paths
  // Depth-dependent mean kappa(x) > 0 of the noise (empty: constant kappa). A non-finite or
  // non-positive value throws SolverError("kappa_profile", x).
  std::function<double(double x)> kappa_profile;
  // General right-hand side f(x, S, G) and optional df/dS; empty f: 1 - G S. Without df/dS a
  // custom f uses CVODE's difference-quotient Jacobian.
  std::function<double(double x, double S, double G)> rhs;
  std::function<double(double x, double S, double G)> rhs_dS;
  void validate() const;
};

class CvodeSolver : public PathSolver {
 public:
  CvodeSolver(const NoiseParameters& params, std::vector<double> depths, const CvodeOptions& options = {});
  ~CvodeSolver() override;
  std::string name() const override { return "cvode"; }
  std::unique_ptr<PathWorkspace> make_workspace() const override;  // SUNDIALS objects (RAII)
  void solve_path(PathWorkspace& workspace, std::uint64_t seed, std::uint64_t path,
                  double* out) const override;
  // The same with given cell increments (one per cell of grid().boundaries()).
  void solve_with_increments(PathWorkspace& workspace, const double* increments, double* out) const;
  const GridSolver& grid() const { return grid_; }
  // CVODE statistics of the last solve in `workspace`: steps summed over its cells.
  static long steps(const PathWorkspace& workspace);

 private:
  NoiseParameters params_;
  CvodeOptions options_;
  GridSolver grid_;
};

}  // namespace janssen::mc
