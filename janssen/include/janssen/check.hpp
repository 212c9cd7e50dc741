#pragma once
// Input checks shared by the janssen and estimation modules. Each throws
// std::invalid_argument (or std::domain_error for a value outside a stated range) with a
// message naming the function, the argument, its value and the constraint, e.g.
//   "janssen::variance: argument x = -1 is invalid: expected a finite value in [1e-300, inf)".
#include <string>

namespace janssen::check {

// Formats a double with 17 significant digits ("nan", "inf", "-inf" for the specials).
std::string format_value(double value);

// Throws std::invalid_argument: "<function>: argument <name> = <value> is invalid: expected <expected>".
[[noreturn]] void fail(const char* function, const char* name, double value, const std::string& expected);

// value finite and > 0.
void positive(const char* function, const char* name, double value);
// value finite and >= 0.
void nonnegative(const char* function, const char* name, double value);
// value finite.
void finite(const char* function, const char* name, double value);
// value > 0, +inf allowed.
void positive_or_inf(const char* function, const char* name, double value);
// lo <= value <= hi (finite), std::domain_error otherwise.
void in_range(const char* function, const char* name, double value, double lo, double hi);

}  // namespace janssen::check
