#pragma once
// Helpers shared by the subcommands: atomic output files and number formatting.
#include <filesystem>
#include <functional>
#include <ostream>
#include <string>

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

}  // namespace janssen::cli
