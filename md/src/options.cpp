#include "janssen/md/options.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "check.hpp"

namespace janssen::md {

namespace {
void require(bool ok, const char* field, double value, const char* constraint) {
  detail::require_field("Options", ok, field, value, constraint);
}
}  // namespace

void Options::validate() const {
  require(std::isfinite(time_step) && time_step > 0, "time_step", time_step, "a finite value > 0");
  require(threads >= 1 && threads <= 1024, "threads", threads, "an integer in [1, 1024]");
  require(std::isfinite(neighbour_skin) && neighbour_skin > 0, "neighbour_skin", neighbour_skin,
          "a finite value > 0 [m]");
  require(std::isfinite(max_time_step_fraction) && max_time_step_fraction > 0, "max_time_step_fraction",
          max_time_step_fraction, "a finite value > 0");
  require(pw_max_iterations >= 1 && pw_max_iterations <= 10000, "pw_max_iterations", pw_max_iterations,
          "an integer in [1, 10000]");
  require(std::isfinite(pw_tolerance) && pw_tolerance > 0 && pw_tolerance < 0.5, "pw_tolerance", pw_tolerance,
          "a finite value in (0, 0.5)");
  require(std::isfinite(wake_force_ratio) && wake_force_ratio >= 0, "wake_force_ratio", wake_force_ratio,
          "a finite value >= 0 (0: off)");
  require(std::isfinite(wake_speed) && wake_speed >= 0, "wake_speed", wake_speed, "a finite value >= 0 [m/s] (0: off)");
  const auto integ = static_cast<int>(integrator);
  require(integ >= 0 && integ <= 2, "integrator", integ, "velocity_verlet, symplectic_euler or explicit_euler");
  const auto law = static_cast<int>(normal_law);
  require(law >= 0 && law <= 2, "normal_law", law, "linear, hertz or walton_braun");
  const auto slip = static_cast<int>(tangential_slip);
  require(slip >= 0 && slip <= 1, "tangential_slip", slip, "reset_to_cap or no_reset");
  const auto ef = static_cast<int>(ellipse_force);
  require(ef >= 0 && ef <= 1, "ellipse_force", ef, "contact_normal or line_of_centres");
}

}  // namespace janssen::md
