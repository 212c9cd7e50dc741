#include "janssen/check.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace janssen::check {

std::string format_value(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", value);
  return buf;
}

void fail(const char* function, const char* name, double value, const std::string& expected) {
  throw std::invalid_argument(std::string(function) + ": argument " + name + " = " + format_value(value) +
                              " is invalid: expected " + expected);
}

void positive(const char* function, const char* name, double value) {
  if (!(std::isfinite(value) && value > 0)) fail(function, name, value, "a finite value > 0");
}

void nonnegative(const char* function, const char* name, double value) {
  if (!(std::isfinite(value) && value >= 0)) fail(function, name, value, "a finite value >= 0");
}

void finite(const char* function, const char* name, double value) {
  if (!std::isfinite(value)) fail(function, name, value, "a finite value");
}

void positive_or_inf(const char* function, const char* name, double value) {
  if (!(value > 0)) fail(function, name, value, "a value > 0 (inf allowed)");
}

void in_range(const char* function, const char* name, double value, double lo, double hi) {
  if (!(value >= lo && value <= hi)) {
    throw std::domain_error(std::string(function) + ": argument " + name + " = " + format_value(value) +
                            " is outside the allowed range [" + format_value(lo) + ", " + format_value(hi) + "]");
  }
}

}  // namespace janssen::check
