#include "estimate_csv.hpp"

#include "janssen/silo/state_io.hpp"
#include "scene.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <stdexcept>

namespace janssen::cli {
namespace {

using janssen::estimation::Side;

std::string trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    out.push_back(trim(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

// A CSV table: header columns located by name.
class Table {
 public:
  Table(const std::filesystem::path& path, const std::vector<std::string>& required) : name_(path.string()) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error(name_ + ": cannot open the file for reading");
    std::string line;
    bool have_header = false;
    int number = 0;
    while (std::getline(in, line)) {
      ++number;
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (trim(line).empty() || trim(line)[0] == '#') continue;
      if (!have_header) {
        header_ = split(line);
        for (const std::string& r : required) {
          const auto it = std::find(header_.begin(), header_.end(), r);
          if (it == header_.end())
            throw std::runtime_error(name_ + ":" + std::to_string(number) + ":1: header lacks the column '" + r +
                                     "' (expected the columns " + join(required) + ")");
          index_[r] = static_cast<std::size_t>(it - header_.begin());
        }
        have_header = true;
        continue;
      }
      std::vector<std::string> fields = split(line);
      if (fields.size() != header_.size())
        throw std::runtime_error(name_ + ":" + std::to_string(number) + ":" +
                                 std::to_string(std::min(fields.size(), header_.size()) + 1) + ": row has " +
                                 std::to_string(fields.size()) + " fields, the header " +
                                 std::to_string(header_.size()));
      rows_.push_back(std::move(fields));
      lines_.push_back(number);
    }
    if (!have_header) throw std::runtime_error(name_ + ":1:1: the file is empty (expected a header " + join(required) + ")");
    if (rows_.empty()) throw std::runtime_error(name_ + ":" + std::to_string(number) + ":1: no data rows after the header");
  }

  std::size_t rows() const { return rows_.size(); }
  const std::string& text(std::size_t row, const std::string& column) const { return rows_[row][index_.at(column)]; }

  [[noreturn]] void fail(std::size_t row, const std::string& column, const std::string& what) const {
    throw std::runtime_error(name_ + ":" + std::to_string(lines_[row]) + ":" + std::to_string(index_.at(column) + 1) +
                             " (" + column + "): " + what);
  }

  double number(std::size_t row, const std::string& column) const {
    const std::string& s = text(row, column);
    if (s.empty()) fail(row, column, "empty cell: expected a number");
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (end != s.c_str() + s.size()) fail(row, column, "'" + s + "' is not a number");
    if (!std::isfinite(v)) fail(row, column, "'" + s + "' is not a finite number");  // underflow to a subnormal or 0 is fine
    return v;
  }

 private:
  static std::string join(const std::vector<std::string>& v) {
    std::string s;
    for (const auto& x : v) s += (s.empty() ? "" : ",") + x;
    return s;
  }
  std::string name_;
  std::vector<std::string> header_;
  std::map<std::string, std::size_t> index_;
  std::vector<std::vector<std::string>> rows_;
  std::vector<int> lines_;
};

}  // namespace

janssen::estimation::WallContacts read_wall_csv(const std::filesystem::path& path) {
  const Table t(path, {"x", "side", "normal", "shear"});
  janssen::estimation::WallContacts w;
  for (std::size_t r = 0; r < t.rows(); ++r) {
    // A contact may lie slightly above the mean top surface (x < 0); it falls outside every window.
    const double x = t.number(r, "x");
    std::string side = t.text(r, "side");
    std::transform(side.begin(), side.end(), side.begin(), [](unsigned char c) { return std::tolower(c); });
    if (side != "left" && side != "right") t.fail(r, "side", "unknown side '" + t.text(r, "side") + "': expected left or right");
    const double normal = t.number(r, "normal");
    if (normal < 0) t.fail(r, "normal", t.text(r, "normal") + " is negative: a normal force must be >= 0");
    const double shear = t.number(r, "shear");
    w.add(x, side == "left" ? Side::left : Side::right, normal, shear);
  }
  const bool left = std::find(w.side.begin(), w.side.end(), Side::left) != w.side.end();
  const bool right = std::find(w.side.begin(), w.side.end(), Side::right) != w.side.end();
  if (!left || !right)
    throw std::runtime_error(path.string() + ": no contact on the " + (left ? "right" : "left") +
                             " wall (the procedure averages over both walls)");
  return w;
}

janssen::estimation::CrossSections read_section_csv(const std::filesystem::path& path) {
  const Table t(path, {"x", "S"});
  janssen::estimation::CrossSections s;
  for (std::size_t r = 0; r < t.rows(); ++r) {
    const double x = t.number(r, "x");
    if (x < 0) t.fail(r, "x", t.text(r, "x") + " is negative: a depth below the top surface must be >= 0");
    if (r > 0 && !(x > s.x.back())) t.fail(r, "x", t.text(r, "x") + " does not increase: depths must be strictly increasing");
    const double S = t.number(r, "S");
    s.add(x, S);
  }
  if (s.size() < 2) throw std::runtime_error(path.string() + ": only one cross-section; at least 2 are needed");
  return s;
}

// parse_h_grid and parse_pair are defined in estimate_options.cpp (no HDF5 there).

EstimationInput read_profiles_input(const std::filesystem::path& path) {
  const janssen::silo::ProfilesRecord prof = janssen::silo::read_profiles(path.string());
  EstimationInput in;
  for (const auto& w : prof.dimensionless.wall)
    in.wall.add(w.x, w.right ? janssen::estimation::Side::right : janssen::estimation::Side::left, w.normal, w.shear);
  for (const auto& s : prof.dimensionless.sections) in.sections.add(s.x, s.S);
  in.half_width = prof.measurement.half_width;
  if (!prof.scene_text.empty()) in.ab = parse_scene(prof.scene_text, path.string() + ":/scene", "scene").fill.ab_product;
  return in;
}

}  // namespace janssen::cli
