#pragma once
// Input checks shared by md's Options-style structs (private to janssen::md).
#include <cstdio>
#include <stdexcept>
#include <string>

namespace janssen::md::detail {

// 17 significant digits.
inline std::string format_number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// Throws std::invalid_argument "janssen::md::<owner>: field <field> = <value> is invalid: expected
// <constraint>" unless ok.
inline void require_field(const char* owner, bool ok, const char* field, double value, const char* constraint) {
  if (ok) return;
  throw std::invalid_argument(std::string("janssen::md::") + owner + ": field " + field + " = " + format_number(value) +
                              " is invalid: expected " + constraint);
}

}  // namespace janssen::md::detail
