#include "janssen/mc/solver.hpp"

#include <algorithm>
#include <cmath>

#include "janssen/check.hpp"

namespace janssen::mc {

PathSolver::PathSolver(const char* caller, std::vector<double> depths) : depths_(std::move(depths)) {
  if (depths_.empty())
    throw std::invalid_argument(std::string(caller) + ": argument depths is empty: expected at least one depth");
  for (double x : depths_) check::positive(caller, "depths[i]", x);
  std::sort(depths_.begin(), depths_.end());
  depths_.erase(std::unique(depths_.begin(), depths_.end()), depths_.end());
}

std::unique_ptr<PathWorkspace> PathSolver::make_workspace() const { return std::make_unique<PathWorkspace>(); }

std::vector<double> observation_depths(const std::vector<double>& depths, double h) {
  check::nonnegative("janssen::mc::observation_depths", "h", h);
  std::vector<double> out;
  for (double x : depths) {
    check::positive("janssen::mc::observation_depths", "depths[i]", x);
    out.push_back(x);
    if (h > 0) out.push_back(x + h);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace janssen::mc
