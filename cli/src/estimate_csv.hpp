#pragma once
// Readers for the inputs of `janssen estimate` (the md silo exporter writes them):
//   wall.csv     header x,side,normal,shear   side "left" or "right"; normal >= 0, all finite (x < 0:
//                a contact above the mean top surface, allowed, outside every window)
//   section.csv  header x,S                   x >= 0 strictly increasing, S >= 0, all finite
// Columns may come in any order; extra columns are ignored; empty lines and lines starting with '#'
// are skipped. Any problem throws std::runtime_error "<file>:<line>:<column>: <what>" where column is
// the 1-based field number followed by its header name, e.g.
//   "wall.csv:7:3 (normal): -0.5 is negative: a normal force must be >= 0".
#include <filesystem>
#include <string>
#include <vector>

#include "janssen/estimation/data.hpp"

namespace janssen::cli {

janssen::estimation::WallContacts read_wall_csv(const std::filesystem::path& path);
janssen::estimation::CrossSections read_section_csv(const std::filesystem::path& path);

// The same data from the dimensionless tables of a profiles.h5 (`janssen measure`, docs/hdf5.md),
// with the half-width R (/scalars) and the grain area a b (the `[particles] ab` key of the filling's
// scene text, /scene) for the width-free intensities. Throws std::runtime_error naming the file and
// the object when it cannot be read.
struct EstimationInput {
  janssen::estimation::WallContacts wall;
  janssen::estimation::CrossSections sections;
  double half_width = 0;  // R [m]; 0: unknown
  double ab = 0;          // a b [m^2]; 0: unknown
};
EstimationInput read_profiles_input(const std::filesystem::path& path);

// "start:stop:step" (stop included to 1e-9 relative) or a comma list "0.2,0.5,0.8".
// Throws std::invalid_argument naming the option and the text.
std::vector<double> parse_h_grid(const std::string& text, const std::string& option = "--h-grid");
// "lo,hi" -> {lo, hi}.
std::vector<double> parse_pair(const std::string& text, const std::string& option);

}  // namespace janssen::cli
