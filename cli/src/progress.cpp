#include "progress.hpp"

#include <sys/ioctl.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

namespace janssen::cli {

ProgressSettings progress_settings(bool quiet) {
  ProgressSettings s;
  s.quiet = quiet;
  s.terminal = ::isatty(STDERR_FILENO) != 0;
  if (const char* env = std::getenv("JANSSEN_PROGRESS_INTERVAL")) {
    char* end = nullptr;
    const double v = std::strtod(env, &end);
    if (end == env || *end != '\0' || !(v > 0) || !std::isfinite(v))
      throw std::invalid_argument(std::string("JANSSEN_PROGRESS_INTERVAL = '") + env +
                                  "' is invalid: expected seconds > 0 between progress lines");
    s.interval = v;
  }
  return s;
}

void add_quiet_flag(CLI::App* cmd, bool& quiet) {
  cmd->add_flag("--quiet", quiet, "no progress lines on stderr (errors and results are still printed)");
}

std::string duration_text(double seconds) {
  if (!(seconds >= 0) || seconds > 1e8) return "?";
  const long s = long(seconds + 0.5);
  if (s < 60) return fmt::format("{}s", s);
  if (s < 3600) return fmt::format("{}m{:02d}s", s / 60, s % 60);
  return fmt::format("{}h{:02d}m", s / 3600, (s / 60) % 60);
}

namespace {

std::string number_text(double v) {
  if (v == std::floor(v) && std::abs(v) < 1e15) return fmt::format("{}", static_cast<long long>(v));
  return fmt::format("{:.3g}", v);
}

int terminal_width() {
  winsize w{};
  if (::ioctl(STDERR_FILENO, TIOCGWINSZ, &w) == 0 && w.ws_col > 0) return w.ws_col;
  return 120;
}

}  // namespace

ProgressReporter::ProgressReporter(std::string label, std::string what, double total, const ProgressSettings& settings)
    : label_(std::move(label)), what_(std::move(what)), total_(total), settings_(settings),
      t0_(std::chrono::steady_clock::now()) {
  if (!settings_.quiet) thread_ = std::thread([this] { heartbeat(); });
}

ProgressReporter::~ProgressReporter() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (shown_ && settings_.terminal) std::fputs("\r\033[K", stderr);  // an unfinished line is erased
    shown_ = false;
    finished_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

double ProgressReporter::elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
}

void ProgressReporter::set_total(double total) {
  std::lock_guard<std::mutex> lock(mutex_);
  total_ = total;
}

std::string ProgressReporter::line_locked(double now) const {
  std::string s = label_ + ": " + number_text(done_);
  if (total_ > 0) s += "/" + number_text(total_);
  s += " " + what_;
  if (total_ > 0) s += fmt::format(" ({:.1f}%)", 100 * done_ / total_);
  const double rate = now > 0 ? (done_ - done0_) / now : 0;
  if (done_ > done0_ && !unequal_steps_) s += ", " + (rate >= 100 ? fmt::format("{:.0f}", rate) : fmt::format("{:.3g}", rate)) + "/s";
  s += ", elapsed " + duration_text(now);
  double eta = -1;
  if (eta_) {
    eta = *eta_ < 0 ? -1 : std::max(0.0, *eta_ - (now - eta_at_));
  } else if (!unequal_steps_ && total_ > 0 && done_ > done0_ && now >= 2 && (done_ - done0_) >= 0.02 * (total_ - done0_)) {
    eta = std::max(0.0, (total_ - done_) / rate);
  }
  if (eta >= 0) s += ", ETA " + duration_text(eta);
  if (!detail_.empty()) s += "; " + detail_;
  return s;
}

void ProgressReporter::emit_locked(double now) {
  if (settings_.quiet || !have_update_) return;
  std::string s = line_locked(now);
  if (settings_.terminal) {
    const std::size_t width = static_cast<std::size_t>(std::max(20, terminal_width() - 1));
    if (s.size() > width) s.resize(width);
    std::fprintf(stderr, "\r%s\033[K", s.c_str());
    shown_ = true;
  } else {
    std::fprintf(stderr, "%s\n", s.c_str());
  }
  std::fflush(stderr);
  last_emit_ = now;
}

void ProgressReporter::update(double done, const std::string& detail, std::optional<double> eta) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  const double now = elapsed();
  if (!have_update_) done0_ = done;
  done_ = done;
  detail_ = detail;
  eta_ = eta;
  eta_at_ = now;
  const bool first = !have_update_;
  have_update_ = true;
  const bool was_suspended = suspended_;
  suspended_ = false;
  const double gap = settings_.terminal ? 0.5 : settings_.interval;
  if (first || was_suspended || now - last_emit_ >= gap || (total_ > 0 && done >= total_ && settings_.terminal))
    emit_locked(now);
}

void ProgressReporter::suspend() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!settings_.terminal || finished_) return;
  suspended_ = true;
  if (shown_) {
    std::fputs("\r\033[K", stderr);
    std::fflush(stderr);
    shown_ = false;
  }
}

void ProgressReporter::finish(const std::string& detail) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (finished_) return;
    if (!detail.empty()) detail_ = detail;
    eta_ = -1.0;
    suspended_ = false;
    emit_locked(elapsed());
    if (settings_.terminal && shown_) std::fputs("\n", stderr);
    shown_ = false;
    finished_ = true;
  }
  wake_.notify_all();
}

// Repeats the last state: on a terminal every second (elapsed and ETA move), elsewhere whenever
// `interval` seconds passed without a line.
void ProgressReporter::heartbeat() {
  std::unique_lock<std::mutex> lock(mutex_);
  const double tick = std::min(0.25, settings_.interval / 4);
  while (!finished_) {
    wake_.wait_for(lock, std::chrono::duration<double>(tick));
    if (finished_) break;
    const double now = elapsed();
    const double gap = settings_.terminal ? 1.0 : settings_.interval;
    if (have_update_ && !suspended_ && now - last_emit_ >= gap) emit_locked(now);
  }
}

void TaskBoard::stage(const std::string& who, const std::string& name) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (name.empty()) {
    running_.erase(who);
    ++ended_;
  } else {
    running_[who] = name;
  }
  std::string detail;
  for (const auto& [w, st] : running_) detail += (detail.empty() ? "running " : ", ") + w + " " + st;
  reporter_.update(ended_, detail);
}

}  // namespace janssen::cli
