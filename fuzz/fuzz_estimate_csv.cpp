// libFuzzer target: the CSV readers of `janssen estimate` (cli/src/estimate_csv.cpp). The
// same bytes are read as wall.csv and as section.csv; each read must return data meeting the
// documented constraints or throw std::runtime_error naming the file.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "estimate_csv.hpp"
#include "fuzz_common.hpp"

namespace {

void require(bool ok) {
  if (!ok) std::abort();  // a reader accepted data that breaks its documented constraints
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string wall_path = janssen::fuzz::scratch_path("wall.csv");
  static const std::string section_path = janssen::fuzz::scratch_path("section.csv");
  janssen::fuzz::write_bytes(wall_path, data, size);
  janssen::fuzz::write_bytes(section_path, data, size);
  try {
    const auto w = janssen::cli::read_wall_csv(wall_path);
    require(w.x.size() == w.side.size() && w.x.size() == w.normal.size() && w.x.size() == w.shear.size());
    for (std::size_t k = 0; k < w.size(); ++k)
      require(std::isfinite(w.x[k]) && std::isfinite(w.normal[k]) && w.normal[k] >= 0 && std::isfinite(w.shear[k]));
  } catch (const std::runtime_error& e) {
    if (std::string(e.what()).find(wall_path) == std::string::npos) throw;
  }
  try {
    const auto s = janssen::cli::read_section_csv(section_path);
    require(s.x.size() == s.S.size());
    for (std::size_t k = 0; k < s.size(); ++k) {
      require(std::isfinite(s.x[k]) && s.x[k] >= 0 && std::isfinite(s.S[k]));  // S may be < 0 (data.hpp)
      if (k > 0) require(s.x[k] > s.x[k - 1]);
    }
  } catch (const std::runtime_error& e) {
    if (std::string(e.what()).find(section_path) == std::string::npos) throw;
  }
  return 0;
}
