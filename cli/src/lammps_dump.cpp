#include "lammps_dump.hpp"

#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace janssen::cli {

bool DumpFrame::has(const std::string& name) const {
  for (const auto& c : columns)
    if (c == name) return true;
  return false;
}

const std::vector<double>& DumpFrame::column(const std::string& name) const {
  for (std::size_t k = 0; k < columns.size(); ++k)
    if (columns[k] == name) return values[k];
  std::string list;
  for (const auto& c : columns) list += (list.empty() ? "" : " ") + c;
  throw std::runtime_error(path + ": no column " + name + " (columns: " + list + ")");
}

namespace {

double number(const std::string& text, const std::string& path, std::size_t line) {
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0' || errno == ERANGE)
    throw std::runtime_error(path + ":" + std::to_string(line) + ": '" + text + "' is not a number");
  return v;
}

}  // namespace

DumpFrame read_dump(const std::string& path, const std::string& section) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open LAMMPS dump " + path);
  DumpFrame last;
  bool any = false;
  std::string line;
  std::size_t ln = 0;
  auto next = [&](const char* expected) {
    if (!std::getline(in, line))
      throw std::runtime_error(path + ":" + std::to_string(ln + 1) + ": end of file, expected " + expected);
    ++ln;
    return line;
  };
  while (std::getline(in, line)) {
    ++ln;
    if (line.empty()) continue;
    if (line.rfind("ITEM: TIMESTEP", 0) != 0)
      throw std::runtime_error(path + ":" + std::to_string(ln) + ": expected 'ITEM: TIMESTEP', found '" + line + "'");
    DumpFrame f;
    f.path = path;
    f.timestep = std::uint64_t(number(next("the timestep"), path, ln));
    const std::string count_item = section == "ATOMS" ? "ITEM: NUMBER OF ATOMS" : "ITEM: NUMBER OF ENTRIES";
    if (next(count_item.c_str()).rfind(count_item, 0) != 0)
      throw std::runtime_error(path + ":" + std::to_string(ln) + ": expected '" + count_item + "', found '" + line + "'");
    const double count = number(next("the count"), path, ln);
    if (!(count >= 0 && count < 1e9 && count == double(std::uint64_t(count))))
      throw std::runtime_error(path + ":" + std::to_string(ln) + ": count '" + line + "' is not an integer in [0, 1e9)");
    if (next("ITEM: BOX BOUNDS").rfind("ITEM: BOX BOUNDS", 0) != 0)
      throw std::runtime_error(path + ":" + std::to_string(ln) + ": expected 'ITEM: BOX BOUNDS', found '" + line + "'");
    for (auto& b : f.box) {
      std::istringstream s(next("box bounds"));
      std::string lo, hi;
      s >> lo >> hi;
      b[0] = number(lo, path, ln);
      b[1] = number(hi, path, ln);
    }
    const std::string item = "ITEM: " + section;
    if (next(item.c_str()).rfind(item, 0) != 0)
      throw std::runtime_error(path + ":" + std::to_string(ln) + ": expected '" + item + " ...', found '" + line + "'");
    {
      std::istringstream s(line.substr(item.size()));
      std::string c;
      while (s >> c) f.columns.push_back(c);
    }
    if (f.columns.empty()) throw std::runtime_error(path + ":" + std::to_string(ln) + ": no column names after " + item);
    f.values.assign(f.columns.size(), std::vector<double>(std::size_t(count)));
    for (std::size_t r = 0; r < std::size_t(count); ++r) {
      std::istringstream s(next("a data row"));
      std::string v;
      std::size_t k = 0;
      while (s >> v) {
        if (k == f.columns.size())
          throw std::runtime_error(path + ":" + std::to_string(ln) + ": more than " + std::to_string(f.columns.size()) +
                                   " values (one per column)");
        f.values[k++][r] = number(v, path, ln);
      }
      if (k != f.columns.size())
        throw std::runtime_error(path + ":" + std::to_string(ln) + ": " + std::to_string(k) + " values, expected " +
                                 std::to_string(f.columns.size()) + " (one per column)");
    }
    last = std::move(f);
    any = true;
  }
  if (!any) throw std::runtime_error(path + ": no dump frame (expected 'ITEM: TIMESTEP')");
  return last;
}

}  // namespace janssen::cli
