#pragma once
// One interface for the Monte Carlo path solvers of dS/dx + G(x) S = 1, S(0) = 0 (pathwise
// solution S(x) = int_0^x exp(-(Gamma(x) - Gamma(u))) du, Gamma the gamma subordinator).
// A solver is built for a fixed, sorted list of observation depths and writes S at each of them
// for one path. Path `path` of a run keyed by `seed` always draws the same random numbers.
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "janssen/numerical_error.hpp"

namespace janssen::mc {

// Numerical failure inside a path solver: a NumericalError with the depth where it happened.
class SolverError : public NumericalError {
 public:
  SolverError(const std::string& message, std::string flag_name, double depth)
      : NumericalError(std::move(flag_name), message), depth_(depth) {}
  const std::string& flag_name() const { return flag(); }
  double depth() const { return depth_; }

 private:
  double depth_;
};

// Per-thread scratch state of a solver (the CVODE solver keeps its SUNDIALS objects here).
class PathWorkspace {
 public:
  virtual ~PathWorkspace() = default;
};

class PathSolver {
 public:
  virtual ~PathSolver() = default;
  virtual std::string name() const = 0;
  // Sorted, distinct, finite depths > 0 at which solve_path records S.
  const std::vector<double>& depths() const { return depths_; }
  virtual std::unique_ptr<PathWorkspace> make_workspace() const;
  // Writes S(depths()[j]) to out[j]. Throws SolverError on numerical failure.
  virtual void solve_path(PathWorkspace& workspace, std::uint64_t seed, std::uint64_t path,
                          double* out) const = 0;

 protected:
  // Sorts and deduplicates; throws std::invalid_argument for an empty list or a depth that is
  // not finite and > 0 (function named by `caller`).
  PathSolver(const char* caller, std::vector<double> depths);

 private:
  std::vector<double> depths_;
};

// Observation depths for moments at `depths` and windows [x, x + h] (h = 0: no windows):
// the sorted union of depths and depths + h.
std::vector<double> observation_depths(const std::vector<double>& depths, double h);

}  // namespace janssen::mc
