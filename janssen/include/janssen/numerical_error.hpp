#pragma once
// The one type of numerical failure (a solver or an iteration that stopped without a result, as
// opposed to bad input, which is std::invalid_argument / std::domain_error from janssen/check.hpp):
// a std::runtime_error carrying the failing routine's flag name, e.g. "CV_TOO_MUCH_WORK",
// "GSL_EMAXITER", "kappa_profile".
#include <stdexcept>
#include <string>
#include <utility>

namespace janssen {

class NumericalError : public std::runtime_error {
 public:
  NumericalError(std::string flag, const std::string& what) : std::runtime_error(what), flag_(std::move(flag)) {}
  const std::string& flag() const { return flag_; }

 private:
  std::string flag_;
};

}  // namespace janssen
