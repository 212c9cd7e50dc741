// The laws of a material (make_contact_laws) and the Tsuji damping ratio of the hertz law.
#include "janssen/md/contact_laws.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include <boost/math/tools/toms748_solve.hpp>
#include <boost/numeric/odeint/stepper/runge_kutta4.hpp>

#include "check.hpp"

namespace janssen::md {

namespace {

using Vec2 = std::array<double, 2>;  // (x, x')

// The scaled impact x'' = -x^(3/2) - a x^(1/4) x' (force clamped at 0 when asked), from x = 0 with
// x' = 1, stepped by RK4 until x turns negative; returns -x' there (linear interpolation in x).
double scaled_exit_speed(double a, bool clamp) {
  const auto rhs = [a, clamp](const Vec2& s, Vec2& d, double /*t*/) {
    const double x = s[0] > 0.0 ? s[0] : 0.0, r = std::sqrt(x);
    double f = x * r + a * std::sqrt(r) * s[1];
    if (clamp && f < 0.0) f = 0.0;
    d[0] = s[1];
    d[1] = -f;
  };
  boost::numeric::odeint::runge_kutta4<Vec2> rk4;
  const double h = 1e-4;
  Vec2 s = {0.0, 1.0};
  bool returning = false;
  for (std::uint64_t n = 0; n < 10000000; ++n) {  // tau < 1000
    const Vec2 prev = s;
    rk4.do_step(rhs, s, double(n) * h, h);
    if (s[0] < 0.0) {
      const double w = prev[0] / (prev[0] - s[0]);  // fraction of the step to x = 0
      return -(prev[1] + w * (s[1] - prev[1]));
    }
    if (s[1] < 0.0) returning = true;
    if (returning && s[1] > -1e-9) return 0.0;  // creeps back to the surface: no rebound
  }
  return 0.0;
}

}  // namespace

double tsuji_restitution(double damping_ratio, bool clamp) {
  if (!(std::isfinite(damping_ratio) && damping_ratio >= 0))
    throw std::invalid_argument("janssen::md::tsuji_restitution: argument damping_ratio = " +
                                detail::format_number(damping_ratio) + " is invalid: expected a finite value >= 0");
  return scaled_exit_speed(damping_ratio, clamp);
}

double tsuji_damping_ratio(double e, bool clamp) {
  if (!(std::isfinite(e) && e > 0 && e <= 1))
    throw std::invalid_argument("janssen::md::tsuji_damping_ratio: argument restitution = " + detail::format_number(e) +
                                " is invalid: expected a value in (0, 1]");
  if (e == 1.0) return 0.0;
  double hi = 1.0;
  while (scaled_exit_speed(hi, clamp) > e) {
    hi *= 2;
    if (hi > 1e6)
      throw std::invalid_argument("janssen::md::tsuji_damping_ratio: argument restitution = " +
                                  detail::format_number(e) + " is too small to be reached by Tsuji damping");
  }
  std::uintmax_t iterations = 200;
  const auto bracket = boost::math::tools::toms748_solve([&](double a) { return scaled_exit_speed(a, clamp) - e; },
                                                         0.0, hi, 1.0 - e, scaled_exit_speed(hi, clamp) - e,
                                                         boost::math::tools::eps_tolerance<double>(40), iterations);
  return 0.5 * (bracket.first + bracket.second);
}

const char* normal_law_name(NormalLaw law) {
  switch (law) {
    case NormalLaw::linear: return "linear";
    case NormalLaw::hertz: return "hertz";
    case NormalLaw::walton_braun: return "walton_braun";
  }
  return "?";
}

ContactLaws make_contact_laws(const Material& m, const Options& o) {
  ContactLaws L;
  L.normal_law = o.normal_law;
  const double kt = m.tangential_ratio * m.normal_stiffness;
  L.linear = {m.normal_stiffness, m.normal_damping, o.clamp_attractive_normal_force, kt};
  if (o.normal_law == NormalLaw::hertz) {
    const double a = tsuji_damping_ratio(m.restitution, o.clamp_attractive_normal_force);
    const double kh = m.hertz_stiffness;
    L.hertz_pair = {kh, a * std::sqrt(0.5 * m.mass * kh), o.clamp_attractive_normal_force, m.tangential_ratio};
    L.hertz_wall = {kh, a * std::sqrt(m.mass * kh), o.clamp_attractive_normal_force, m.tangential_ratio};
  }
  L.walton_braun = {m.normal_stiffness, m.normal_stiffness / (m.restitution * m.restitution), kt};
  L.pair_tangential = {kt, m.pair_tangential_damping, m.friction, o.tangential_slip};
  L.wall_tangential = {kt, m.wall_tangential_damping, m.wall_friction_coefficient(), o.tangential_slip};
  return L;
}

}  // namespace janssen::md
