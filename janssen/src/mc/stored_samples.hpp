#pragma once
// Stored path samples (internal to janssen::core): row-major, n_obs values per path.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace janssen::mc::detail {

struct Samples {
  std::size_t n_obs = 0;
  std::vector<double> fine, coarse;  // coarse: the coupled coarser path (Richardson, multilevel)
  std::uint64_t paths() const { return n_obs ? fine.size() / n_obs : 0; }
  // Column j of `data` (one of fine, coarse).
  std::vector<double> column(const std::vector<double>& data, std::size_t j) const;
};

// M_h per path from columns a (S(x)) and b (S(x + h)) of data: 1 - (S(x + h) - S(x)) / h.
std::vector<double> window_values(const Samples& s, const std::vector<double>& data, std::size_t a, std::size_t b,
                                  double h);

}  // namespace janssen::mc::detail
