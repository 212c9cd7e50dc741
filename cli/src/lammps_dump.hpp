#pragma once
// Reader of LAMMPS text dumps (`dump custom` ITEM: ATOMS, `dump local` ITEM: ENTRIES): the last
// frame of the file, its columns by name.
#include <cstdint>
#include <string>
#include <vector>

namespace janssen::cli {

struct DumpFrame {
  std::string path;
  std::uint64_t timestep = 0;
  double box[3][2] = {{0, 0}, {0, 0}, {0, 0}};
  std::vector<std::string> columns;
  std::vector<std::vector<double>> values;  // values[column][row]

  std::size_t rows() const { return values.empty() ? 0 : values[0].size(); }
  bool has(const std::string& name) const;
  // The column `name`; std::runtime_error naming the file, the column and the columns present.
  const std::vector<double>& column(const std::string& name) const;
};

// `section` is "ATOMS" or "ENTRIES". Throws std::runtime_error naming the file, the line and what
// was expected (a missing ITEM, a row with the wrong number of values, a value that is not a number).
DumpFrame read_dump(const std::string& path, const std::string& section);

}  // namespace janssen::cli
