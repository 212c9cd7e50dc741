#include "janssen/estimation/data.hpp"

#include <cmath>

#include "janssen/check.hpp"

namespace janssen::estimation {
namespace {

[[noreturn]] void bad_entry(const char* function, const char* what, std::size_t index, double value,
                            const char* expected) {
  throw std::invalid_argument(std::string(function) + ": " + what + "[" + std::to_string(index) +
                              "] = " + check::format_value(value) + " is invalid: expected " + expected);
}

}  // namespace

void WallContacts::add(double x_, Side side_, double normal_, double shear_) {
  x.push_back(x_);
  side.push_back(side_);
  normal.push_back(normal_);
  shear.push_back(shear_);
}

void WallContacts::validate() const {
  const char* fn = "janssen::estimation::WallContacts::validate";
  if (side.size() != x.size() || normal.size() != x.size() || shear.size() != x.size())
    throw std::invalid_argument(std::string(fn) + ": vectors x, side, normal, shear have unequal lengths (" +
                                std::to_string(x.size()) + ", " + std::to_string(side.size()) + ", " +
                                std::to_string(normal.size()) + ", " + std::to_string(shear.size()) + ")");
  bool left = false, right = false;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i])) bad_entry(fn, "x", i, x[i], "a finite depth");
    if (!(std::isfinite(normal[i]) && normal[i] >= 0)) bad_entry(fn, "normal", i, normal[i], "a finite force >= 0");
    if (!std::isfinite(shear[i])) bad_entry(fn, "shear", i, shear[i], "a finite force");
    (side[i] == Side::left ? left : right) = true;
  }
  if (!left || !right)
    throw std::invalid_argument(std::string(fn) + ": the " + (left ? "right" : "left") +
                                " wall has no contact; the procedure averages over both walls");
}

void CrossSections::add(double x_, double S_) {
  x.push_back(x_);
  S.push_back(S_);
}

void CrossSections::validate() const {
  const char* fn = "janssen::estimation::CrossSections::validate";
  if (S.size() != x.size())
    throw std::invalid_argument(std::string(fn) + ": vectors x and S have unequal lengths (" +
                                std::to_string(x.size()) + ", " + std::to_string(S.size()) + ")");
  if (x.size() < 2)
    throw std::invalid_argument(std::string(fn) + ": " + std::to_string(x.size()) +
                                " cross-sections given, at least 2 are needed");
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i]) || x[i] < 0) bad_entry(fn, "x", i, x[i], "a finite depth >= 0");
    if (i > 0 && !(x[i] > x[i - 1])) bad_entry(fn, "x", i, x[i], "depths strictly increasing");
    // S may be slightly negative at the top surface (a measured average over few contacts).
    if (!std::isfinite(S[i])) bad_entry(fn, "S", i, S[i], "a finite stress");
  }
}

}  // namespace janssen::estimation
