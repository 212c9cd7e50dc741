#pragma once
// The stage sequence shared by `janssen pipeline`, `ensemble` and `study`, and the child processes
// it runs (docs/architecture.md). A filling folder DIR goes through three resumable stages
// (pipeline_stages.hpp: skipped when their fingerprint and outputs are up to date):
//   fill      `janssen fill` of the effective scene -> DIR/filling.h5 (fingerprint: version + scene
//             text; an interrupted fill resumes from DIR/filling.h5.checkpoint)
//   measure   `janssen measure` -> DIR/profiles.h5, wall.csv, section.csv (fingerprint: filling.h5)
//   estimate  `janssen estimate` -> DIR/estimates.json (fingerprint: wall.csv + section.csv)
// Each stage is a child process of this executable, so a crash or a kill of one filling never
// takes its caller down, and a signal reaches the children, which checkpoint.
#include <filesystem>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include "pipeline_stages.hpp"

namespace janssen::cli {

// The running executable (/proc/self/exe).
std::string self_executable();

// A script of cli/report/: $env_var when set, else the installed copy beside the executable
// (PREFIX/share/janssen/NAME), else the source tree's cli/report/NAME.
std::filesystem::path report_script(const char* env_var, const std::string& name);

// What a figure script wrote to DIR/figures_note.txt, or "No figures were drawn." when nothing.
std::string figures_note(const std::filesystem::path& dir);

// `s` quoted for a POSIX shell when it holds anything but [A-Za-z0-9-_./=:,].
std::string shell_quote(const std::string& s);

// The child could not be started (the executable missing or replaced while running): a fault of
// the environment, not a result of the stage, so drivers do not record it as a failed realization.
struct ChildStartError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Runs argv as a child process: stdout and stderr appended to `log` (inherited when empty). While
// it runs, SIGINT/SIGTERM caught by an InterruptGuard are forwarded to it. Sets *cpu_seconds (when
// given) to the child's CPU time, user + system [s], also when it failed. Throws std::runtime_error
// naming the command and its exit code or signal (and the log) when it does not exit with 0, and
// ChildStartError when it cannot be started.
void run_child(const std::vector<std::string>& argv, const std::filesystem::path& log = {},
               double* cpu_seconds = nullptr);

// While alive, SIGINT and SIGTERM are recorded (interrupted()) and forwarded to the running
// children instead of ending this process; the previous handlers come back at destruction.
class InterruptGuard {
 public:
  InterruptGuard();
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;
};
bool interrupted();     // a signal arrived under the current (or the last) guard
int interrupt_signal(); // its number, 0 if none

// Debian's serial HDF5 is not thread-safe: every read of an HDF5 file from a worker thread holds this.
std::mutex& hdf5_mutex();

struct FillingStageOptions {
  std::filesystem::path dir;
  std::string scene_text;                // the effective scene (fingerprint of the fill)
  std::vector<std::string> scene_args;   // the fill's scene arguments, e.g. {"--scene", "tiny", "--set", "k=v"}
  int threads = 1;                       // OpenMP threads of the fill
  double checkpoint_every = 30;          // wall seconds between fill checkpoints
  bool force = false;                    // redo every stage
  double half_width = 0, ab = 0;         // R [m] and a b [m^2] for I_K_grain = I_K R / sqrt(a b) (0: not passed)
  std::filesystem::path log;             // children's output ("" = this process's)
  bool quiet = false;                    // the fill child without progress lines (--quiet)
  // true: a failing `janssen estimate` is a result, written to estimates.json as
  // {"termination": "failure", "message": ...}; false: it fails the stage.
  bool estimate_failure_is_result = false;
  // Extra outputs and in-process steps after the measure and estimate children (the pipeline's exports).
  std::vector<std::filesystem::path> measure_outputs, estimate_outputs;
  std::function<void()> after_measure, after_estimate;
};

// Runs fill -> measure -> estimate in `stages` (a StageRunner on options.dir). The fill's CPU time
// is charged to its stage record (summed over resumed runs). Exceptions of a stage propagate.
void run_filling_stages(StageRunner& stages, const FillingStageOptions& options,
                        const std::function<void(const std::string&)>& say);

}  // namespace janssen::cli
