#pragma once
// Helpers shared by the subcommands: atomic output files, number formatting, option checks.
#include <filesystem>
#include <functional>
#include <initializer_list>
#include <ostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace janssen::cli {

// Writes a file atomically: `write` fills a temporary file beside `path`, which is renamed onto
// `path` only when `write` returns normally. On an exception the temporary is removed and nothing
// is left at `path`. Refuses to replace an existing file unless `force` (std::runtime_error naming it).
void write_file_atomically(const std::filesystem::path& path, bool force,
                           const std::function<void(std::ostream&)>& write);

// Throws std::runtime_error naming `path` when its folder does not exist or is not writable by this
// process (access(2) W_OK|X_OK): lets a long run fail before it starts rather than at its end.
void require_writable_folder(const std::filesystem::path& path);

// 17 significant digits, "inf"/"-inf"/"nan" for the specials (round-trips every double).
std::string format_double(double value);

// Option checks of every subcommand (instead of CLI11's Range, PositiveNumber, IsMember, ExistingFile,
// whose messages print the largest double in 309 digits). A bad value gives, after CLI11's
// "--option: " prefix, "value V is invalid: expected ...", e.g.
//   --kappa: value 0 is invalid: expected a value > 0
//   --jobs: value 300 is invalid: expected an integer in 1..256
//   --solver: value euler is invalid: expected one of series, grid, mlmc, cvode
//   --wall-csv: file w.csv does not exist
namespace check_option {
CLI::Validator positive();                             // finite number > 0
CLI::Validator nonnegative();                          // finite number >= 0
CLI::Validator range(double lo, double hi);            // finite number in [lo, hi]
CLI::Validator integer_at_least(long long lo);         // integer >= lo
CLI::Validator integer_range(long long lo, long long hi);  // integer in lo..hi
CLI::Validator one_of(std::vector<std::string> names);
CLI::Validator existing_file();
}  // namespace check_option

}  // namespace janssen::cli
