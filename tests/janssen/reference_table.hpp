#pragma once
// Reading the high-precision reference tables of tests/data/ and scoring relative errors in
// units of machine epsilon (peak and RMS), as Boost.Math's handle_test_result does.
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace janssen_test {

using Row = std::map<std::string, double>;

// Rows of a CSV with a header line; every field parsed with strtod ("inf" allowed).
inline std::vector<Row> read_table(const std::string& file_name) {
  const std::string path = std::string(JANSSEN_TEST_DATA_DIR) + "/" + file_name;
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  {
    std::stringstream ss(line);
    std::string name;
    while (std::getline(ss, name, ',')) names.push_back(name);
  }
  std::vector<Row> rows;
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    std::stringstream ss(line);
    std::string field;
    Row row;
    for (const auto& name : names) {
      if (!std::getline(ss, field, ',')) throw std::runtime_error(path + ":" + std::to_string(line_no) + ": short row");
      char* end = nullptr;
      row[name] = std::strtod(field.c_str(), &end);
      if (end == field.c_str()) throw std::runtime_error(path + ":" + std::to_string(line_no) + ": bad number " + field);
    }
    rows.push_back(row);
  }
  return rows;
}

// Relative errors |computed - exact| / |exact| in units of DBL_EPSILON.
struct ErrorStats {
  double peak = 0, sum_sq = 0;
  long count = 0;
  std::string worst;

  void add(double computed, double exact, const std::string& where) {
    const double eps = std::numeric_limits<double>::epsilon();
    double e;
    if (exact == 0)
      e = computed == 0 ? 0 : std::numeric_limits<double>::infinity();
    else
      e = std::fabs(computed - exact) / std::fabs(exact) / eps;
    if (!(e == e)) e = std::numeric_limits<double>::infinity();  // NaN counts as infinitely wrong
    if (e > peak || count == 0) {
      if (e >= peak) worst = where;
      peak = std::max(peak, e);
    }
    sum_sq += e * e;
    ++count;
  }
  double rms() const { return count ? std::sqrt(sum_sq / count) : 0; }
  // Peak as a relative error.
  double peak_relative() const { return peak * std::numeric_limits<double>::epsilon(); }
  std::string summary(const std::string& name) const {
    std::ostringstream os;
    os << name << ": " << count << " points, peak " << peak << " eps, RMS " << rms() << " eps"
       << " (worst at " << worst << ")";
    return os.str();
  }
};

inline std::string describe(const Row& r) {
  std::ostringstream os;
  os.precision(17);
  bool first = true;
  for (const auto& [k, v] : r) {
    if (k == "lambda" || k == "kappa" || k == "x" || k == "dx" || k == "h" || k == "n") {
      os << (first ? "" : " ") << k << "=" << v;
      first = false;
    }
  }
  return os.str();
}

}  // namespace janssen_test
