#include "cli_common.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <system_error>
#include <unistd.h>

#include "janssen/check.hpp"

namespace janssen::cli {

void write_file_atomically(const std::filesystem::path& path, bool force,
                           const std::function<void(std::ostream&)>& write) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!force && fs::exists(path, ec))
    throw std::runtime_error("output file " + path.string() + " exists; pass --force to overwrite it");
  const fs::path tmp = path.string() + ".tmp." + std::to_string(::getpid());
  try {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot open " + tmp.string() + " for writing");
    write(out);
    out.flush();
    if (!out) throw std::runtime_error("writing " + path.string() + " failed (disk full or I/O error)");
    out.close();
    fs::rename(tmp, path);
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
}

void require_writable_folder(const std::filesystem::path& path) {
  namespace fs = std::filesystem;
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw std::runtime_error("output file " + path.string() + ": folder " + dir.string() + " does not exist");
  if (::access(dir.c_str(), W_OK | X_OK) != 0)
    throw std::runtime_error("output file " + path.string() + ": folder " + dir.string() + " is not writable");
}

std::string format_double(double value) { return janssen::check::format_value(value); }

namespace check_option {

namespace {

// "1e-15", "0.5", "1e+06": short forms for messages (%g keeps 6 digits, enough for a bound).
std::string bound_text(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::string invalid(const std::string& value, const std::string& expected) {
  return "value " + value + " is invalid: expected " + expected;
}

// Parses the whole text as a finite double; false otherwise.
bool parse_finite(const std::string& text, double& v) {
  if (text.empty()) return false;
  char* end = nullptr;
  errno = 0;
  v = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size() && errno != ERANGE && std::isfinite(v);
}

bool parse_integer(const std::string& text, long long& v) {
  if (text.empty()) return false;
  char* end = nullptr;
  errno = 0;
  v = std::strtoll(text.c_str(), &end, 10);
  return end == text.c_str() + text.size() && errno != ERANGE;
}

// desc: what --help shows after the type ("FLOAT:POSITIVE").
CLI::Validator number_check(std::function<bool(double)> ok, const std::string& expected, const std::string& desc) {
  return CLI::Validator(
      [ok, expected](std::string& text) -> std::string {
        double v = 0;
        if (!parse_finite(text, v) || !ok(v)) return invalid(text, expected);
        return "";
      },
      desc);
}

CLI::Validator integer_check(long long lo, long long hi, const std::string& expected, const std::string& desc) {
  return CLI::Validator(
      [lo, hi, expected](std::string& text) -> std::string {
        long long v = 0;
        if (!parse_integer(text, v) || v < lo || v > hi) return invalid(text, expected);
        return "";
      },
      desc);
}

}  // namespace

CLI::Validator positive() {
  return number_check([](double v) { return v > 0; }, "a value > 0", "POSITIVE");
}

CLI::Validator nonnegative() {
  return number_check([](double v) { return v >= 0; }, "a value >= 0", "NONNEGATIVE");
}

CLI::Validator range(double lo, double hi) {
  return number_check([lo, hi](double v) { return v >= lo && v <= hi; },
                      "a value in [" + bound_text(lo) + ", " + bound_text(hi) + "]",
                      "in [" + bound_text(lo) + ", " + bound_text(hi) + "]");
}

CLI::Validator integer_at_least(long long lo) {
  return integer_check(lo, std::numeric_limits<long long>::max(), "an integer >= " + std::to_string(lo), ">= " + std::to_string(lo));
}

CLI::Validator integer_range(long long lo, long long hi) {
  return integer_check(lo, hi, "an integer in " + std::to_string(lo) + ".." + std::to_string(hi),
                       "in " + std::to_string(lo) + ".." + std::to_string(hi));
}

CLI::Validator one_of(std::vector<std::string> names) {
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
  return CLI::Validator(
      [names, list](std::string& text) -> std::string {
        for (const auto& n : names)
          if (text == n) return "";
        return invalid(text, "one of " + list);
      },
      "{" + [&names] {
        std::string d;
        for (const auto& n : names) d += (d.empty() ? "" : ",") + n;
        return d;
      }() + "}");
}

CLI::Validator existing_file() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        std::error_code ec;
        if (!std::filesystem::exists(text, ec)) return "file " + text + " does not exist";
        if (std::filesystem::is_directory(text, ec)) return "file " + text + " is a folder: expected a file";
        return "";
      },
      "FILE");
}

}  // namespace check_option

}  // namespace janssen::cli
