#include "rounds.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "janssen/check.hpp"

namespace janssen::mc::detail {

namespace {

// Paths of the next round: the SE falls like N^-1/2, so aim at N (se / target)^2 with a 10 %
// margin, at least one chunk and at most doubling (no target: double).
std::uint64_t next_round(std::uint64_t done, double se, const RunOptions& opt) {
  if (!(opt.target_se > 0) || !std::isfinite(se) || se <= opt.target_se) return done;
  const double need = static_cast<double>(done) * (se / opt.target_se) * (se / opt.target_se) * 1.1;
  const double extra = std::ceil(need - static_cast<double>(done));
  if (extra >= static_cast<double>(done)) return done;
  return std::max<std::uint64_t>(opt.chunk_paths, static_cast<std::uint64_t>(extra));
}

}  // namespace

RoundsOutcome run_in_rounds(const RunOptions& opt, const std::function<void(std::uint64_t, std::uint64_t)>& simulate,
                            const std::function<double()>& largest_se) {
  RoundsOutcome out;
  out.se = std::numeric_limits<double>::infinity();
  std::uint64_t round = 8 * opt.chunk_paths;
  for (;;) {
    const std::uint64_t end = std::min(opt.max_paths, out.paths + round);
    simulate(out.paths, end);
    out.paths = end;
    if (opt.target_se > 0) out.se = largest_se();
    if (opt.progress) opt.progress(RunProgress{out.paths, opt.max_paths, opt.target_se > 0 ? out.se : 0.0, opt.target_se});
    if (opt.target_se > 0 && out.se <= opt.target_se) {
      out.reason = StopReason::target_reached;
      return out;
    }
    if (out.paths >= opt.max_paths) return out;
    round = next_round(out.paths, out.se, opt);
  }
}

std::string stop_message(const RunOptions& opt, const RoundsOutcome& outcome) {
  const char* what = opt.target == TargetQuantity::mean ? "mean" : "variance";
  if (outcome.reason == StopReason::target_reached)
    return "target reached: largest " + std::string(opt.target_relative ? "relative " : "") + "SE of the " + what +
           " " + check::format_value(outcome.se) + " <= " + check::format_value(opt.target_se) + " after " +
           std::to_string(outcome.paths) + " paths";
  if (opt.target_se > 0)
    return "path budget of " + std::to_string(opt.max_paths) + " exhausted; largest SE of the " + what + " " +
           check::format_value(outcome.se) + " > target " + check::format_value(opt.target_se);
  return "fixed path budget of " + std::to_string(opt.max_paths) + " paths done";
}

}  // namespace janssen::mc::detail
