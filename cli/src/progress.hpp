#pragma once
// The one progress reporter of the long commands (fill, pipeline, ensemble, simulate with a target
// SE, validate_moments). Progress goes to stderr only, never to stdout, so machine output (JSON,
// CSV, tables) is unchanged:
//   - stderr a terminal: one line redrawn in place (at most every 0.5 s, and every 1 s while the
//     work is silent), cut to the terminal's width;
//   - otherwise (a log file, nohup, CI): a plain line at the first report, then at least every
//     `interval` seconds of wall time (default 10; $JANSSEN_PROGRESS_INTERVAL overrides it), even
//     when the work reports nothing new (a heartbeat thread repeats the last state), and at the end;
//   - quiet (`--quiet`): nothing.
// A line reads "<label>: <done>/<total> <what> (<pct>%), <rate>/s, elapsed <t>, ETA <t>; <detail>".
// The ETA is the caller's (a model of the remaining cost) or else linear in the rate, shown once at
// least 2% of the work and 2 s have passed.
#include <chrono>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

namespace CLI {
class App;
}

namespace janssen::cli {

struct ProgressSettings {
  bool quiet = false;
  double interval = 10;  // seconds between plain lines when stderr is not a terminal
  bool terminal = false;  // stderr is a terminal (isatty)
};

// quiet as given; terminal from isatty(2); interval from $JANSSEN_PROGRESS_INTERVAL (seconds > 0)
// when set, else 10. Throws std::invalid_argument for a variable that is not a number > 0.
ProgressSettings progress_settings(bool quiet);

// Adds `--quiet` ("no progress on stderr") to a subcommand, storing into `quiet`.
void add_quiet_flag(CLI::App* cmd, bool& quiet);

// "42s", "3m07s", "2h05m".
std::string duration_text(double seconds);

class ProgressReporter {
 public:
  // total <= 0: unknown (no percentage, no linear ETA). `what` names the unit ("particles dropped").
  ProgressReporter(std::string label, std::string what, double total, const ProgressSettings& settings);
  ~ProgressReporter();
  ProgressReporter(const ProgressReporter&) = delete;
  ProgressReporter& operator=(const ProgressReporter&) = delete;

  // Thread-safe. eta: seconds left by the caller's model; a negative value = no ETA; empty = linear.
  void update(double done, const std::string& detail = "", std::optional<double> eta = std::nullopt);
  void set_total(double total);
  // Unequal steps (the pipeline's stages): no rate and no linear ETA.
  void set_unequal_steps() { unequal_steps_ = true; }
  // Terminal: erases the line until the next update (call before printing to stdout, or while a
  // child process draws its own line). Elsewhere: nothing (the heartbeat keeps going).
  void suspend();
  // The last line (plain, or redrawn and ended by a newline on a terminal); no more lines after it.
  void finish(const std::string& detail = "");
  double elapsed() const;

 private:
  std::string line_locked(double now) const;
  void emit_locked(double now);
  void heartbeat();

  std::string label_, what_;
  double total_ = 0;
  ProgressSettings settings_;
  std::chrono::steady_clock::time_point t0_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  double done_ = 0, done0_ = 0, last_emit_ = -1e300;
  bool unequal_steps_ = false;
  bool have_update_ = false, suspended_ = false, shown_ = false, finished_ = false;
  std::string detail_;
  std::optional<double> eta_;
  double eta_at_ = 0;  // elapsed() when eta_ was given (the heartbeat counts it down)
  std::thread thread_;
};

// Tasks run by worker threads (ensemble, study realizations): stage(who, name) when task `who`
// enters a stage, stage(who, "") when it ended; the reporter shows the tasks ended and the running
// ones with their stage ("running r0001 fill, r0002 measure"). Thread-safe.
class TaskBoard {
 public:
  explicit TaskBoard(ProgressReporter& reporter) : reporter_(reporter) {}
  void stage(const std::string& who, const std::string& name);

 private:
  ProgressReporter& reporter_;
  std::mutex mutex_;
  std::map<std::string, std::string> running_;
  int ended_ = 0;
};

}  // namespace janssen::cli
