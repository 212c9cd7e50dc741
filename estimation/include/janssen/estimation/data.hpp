#pragma once
// The procedure's input as plain arrays (section 4 of the paper), all dimensionless (see units.hpp):
//   x      depth below the top surface of the filling / R (R the half-width),
//   forces F / (R^2 gamma) (2D: per unit thickness), stresses S = sigma_v / (R gamma).
// Shear is positive when the wall holds the material up.
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace janssen::estimation {

enum class Side { left, right };

// One entry per wall contact; all vectors have the same length.
struct WallContacts {
  std::vector<double> x;       // depth, finite (a contact slightly above the mean top surface has x < 0;
                               // contacts outside the cross-sections' range fall in no window)
  std::vector<Side> side;
  std::vector<double> normal;  // normal force, finite >= 0
  std::vector<double> shear;   // wall shear force, finite (either sign)

  std::size_t size() const { return x.size(); }
  void add(double x_, Side side_, double normal_, double shear_);
  // Throws std::invalid_argument naming the first offending entry: unequal lengths, a non-finite or
  // depth, a negative normal force, a non-finite shear, or a wall with no contact.
  void validate() const;
};

// Cross-sections: depths strictly increasing, S finite. A measured S can be slightly negative near
// the top surface (few contacts cross the cut, residual motion); the window averages start below
// the last section with S < 0 (moving_average.hpp).
struct CrossSections {
  std::vector<double> x;
  std::vector<double> S;

  std::size_t size() const { return x.size(); }
  void add(double x_, double S_);
  // Throws std::invalid_argument: unequal lengths, fewer than 2 sections, depths not finite or not
  // strictly increasing, S not finite or negative.
  void validate() const;
};

// An estimate with its standard error and a 95% interval [lower, upper] (normal or Student-t
// quantile, as the producing step documents).
struct Estimate {
  double value = 0;
  double se = 0;
  double lower = 0;
  double upper = 0;
};

// Numerical failure of an estimator: carries the solver's flag name (e.g. "GSL_EMAXITER",
// "newton_max_iterations", "toms748_no_bracket").
class EstimationError : public std::runtime_error {
 public:
  EstimationError(std::string flag, const std::string& message)
      : std::runtime_error(message + " [" + flag + "]"), flag_(std::move(flag)) {}
  const std::string& flag() const { return flag_; }

 private:
  std::string flag_;
};

}  // namespace janssen::estimation
