#pragma once
// Step 1: moving averages of the wall stresses over a window of length h (in x units).
//
// For the window [a, a + h):
//   normal_h = (N_left + N_right) / (2 h)   mean normal wall stress of the two walls, units of S
//                                           (N_side = sum of the normal forces of that wall's contacts
//                                           with a <= x < a + h);
//   shear_h  = (T_left + T_right) / (2 h)   mean wall shear stress, likewise;
//   S_h      = (1/h) int_a^{a+h} S(x) dx    with S(x) the piecewise-linear interpolation of the
//                                           cross-sections (trapezoid rule, exact for that interpolant);
//   K_h      = normal_h / S_h               side pressure factor (paper: K(x) = S_w(x) / S(x));
//   G_h      = shear_h / S_h                shear stress factor mu K (the white noise G of the model);
//   mu_h     = shear_h / normal_h           friction coefficient; defined only where normal_h > 0.
#include <cstddef>
#include <vector>

#include "janssen/estimation/data.hpp"

namespace janssen::estimation {

// Depth of the first cross-section from which every deeper section has S >= 0 (the first section
// when none is negative). Throws std::domain_error when the deepest section has S < 0.
double nonnegative_stress_depth(const CrossSections& sections);

struct MovingAverageOptions {
  // Depth range covered by the windows; windows start at x_begin + i * step and end <= x_end.
  // A negative x_begin means nonnegative_stress_depth(sections), a negative x_end the last section
  // (the defaults): S is only known between the first and the last section, and K = normal / S
  // needs S > 0 over each window.
  double x_begin = -1.0;
  double x_end = -1.0;
  // Distance between window starts as a fraction of h. 1 (the default) gives non-overlapping,
  // hence (for white noise) independent windows, which the likelihood of step 2 needs; smaller
  // values give the smooth curves of the paper's Figs 3-7.
  double step_fraction = 1.0;

  // Throws std::invalid_argument naming the field: step_fraction in (0, 1], x_end > x_begin when
  // both are given.
  void validate() const;
};

struct WindowSeries {
  double h = 0;
  std::vector<double> x_begin;  // window start a
  std::vector<double> normal;   // normal_h
  std::vector<double> shear;    // shear_h
  std::vector<double> S;        // S_h > 0
  std::vector<double> K;        // K_h >= 0 (0 when no normal force acts in the window)
  std::vector<double> G;        // G_h
  std::vector<char> mu_defined; // 1 where normal_h > 0
  std::vector<double> mu;       // mu_h where mu_defined, 0 elsewhere (use mu_defined)

  std::size_t size() const { return x_begin.size(); }
  double x_center(std::size_t i) const { return x_begin[i] + 0.5 * h; }
};

// Validates the data and the options. Throws std::invalid_argument for h not finite > 0, a range
// outside the cross-sections or shorter than h, and std::domain_error when S_h = 0 in a window
// (K undefined there; start the range below the top surface).
WindowSeries moving_averages(const WallContacts& wall, const CrossSections& sections, double h,
                             const MovingAverageOptions& options = {});

}  // namespace janssen::estimation
