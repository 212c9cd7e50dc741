#pragma once
// Input checks of janssen::silo (private).
#include <cstdio>
#include <stdexcept>
#include <string>

namespace janssen::silo::detail {

// 17 significant digits.
inline std::string format_number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// Throws std::invalid_argument "<function>: <what> = <value> is invalid: expected <constraint>".
[[noreturn]] inline void bad(const char* function, const std::string& what, double value, const char* constraint) {
  throw std::invalid_argument(std::string(function) + ": " + what + " = " + format_number(value) +
                              " is invalid: expected " + constraint);
}

// Throws "janssen::silo::<owner>: field <field> = <value> is invalid: expected <constraint>" unless ok.
inline void require_field(const char* owner, bool ok, const char* field, double value, const char* constraint) {
  if (!ok) bad((std::string("janssen::silo::") + owner).c_str(), std::string("field ") + field, value, constraint);
}

}  // namespace janssen::silo::detail
