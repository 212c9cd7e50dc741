#include "stages.hpp"

#include <cstring>
#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "janssen/silo/state_io.hpp"
#include "janssen_version.hpp"

extern char** environ;

namespace janssen::cli {

namespace fs = std::filesystem;

namespace {

std::atomic<int> g_signal{0};
constexpr int kMaxChildren = 512;
std::atomic<pid_t> g_children[kMaxChildren];
std::atomic<int> g_guards{0};
struct sigaction g_old_int {}, g_old_term {};

extern "C" void forward_signal(int sig) {
  g_signal = sig;
  for (auto& c : g_children) {
    const pid_t pid = c.load();
    if (pid > 0) ::kill(pid, sig);
  }
}

int claim_slot(pid_t pid) {
  for (int i = 0; i < kMaxChildren; ++i) {
    pid_t expected = 0;
    if (g_children[i].compare_exchange_strong(expected, pid)) return i;
  }
  return -1;  // more children than slots: this one is not forwarded signals
}

}  // namespace

std::string self_executable() {
  std::error_code ec;
  const auto p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot locate the janssen executable (/proc/self/exe): " + ec.message());
  return p.string();
}

fs::path report_script(const char* env_var, const std::string& name) {
  if (const char* env = std::getenv(env_var)) return env;
  std::error_code ec;
  const fs::path installed = fs::path(self_executable()).parent_path() / ".." / "share" / "janssen" / name;
  if (fs::exists(installed, ec)) return installed;
  return fs::path(JANSSEN_SOURCE_DIR) / "cli" / "report" / name;
}

std::string figures_note(const fs::path& dir) {
  std::ifstream in(dir / "figures_note.txt");
  std::ostringstream os;
  os << in.rdbuf();
  return os.str().empty() ? "No figures were drawn." : os.str();
}

std::string shell_quote(const std::string& s) {
  if (!s.empty() &&
      s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789-_./=:,") == std::string::npos)
    return s;
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

void run_child(const std::vector<std::string>& argv, const fs::path& log, double* cpu_seconds) {
  std::vector<char*> cargv;
  for (const auto& a : argv) cargv.push_back(const_cast<char*>(a.c_str()));
  cargv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  if (!log.empty()) {
    posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
  }
  pid_t pid = 0;
  // This executable is started as /proc/self/exe (the running file, even when it has been replaced
  // on disk since); argv[0] keeps its name.
  const std::string path = argv[0] == self_executable() ? std::string("/proc/self/exe") : argv[0];
  const int rc = posix_spawn(&pid, path.c_str(), &fa, nullptr, cargv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0)
    throw ChildStartError("cannot start " + argv[0] + ": " + std::strerror(rc) +
                          " (replaced or removed while this command ran? rerun the command to resume)");
  const int slot = claim_slot(pid);
  if (g_signal != 0) ::kill(pid, g_signal.load());  // a signal that came just before the registration
  int status = 0;
  struct rusage usage {};
  pid_t w;
  do {
    w = wait4(pid, &status, 0, &usage);
  } while (w < 0 && errno == EINTR);
  if (slot >= 0) g_children[slot] = 0;
  if (w < 0) throw std::runtime_error("waiting for " + argv[0] + " failed");
  if (cpu_seconds)
    *cpu_seconds = double(usage.ru_utime.tv_sec) + 1e-6 * double(usage.ru_utime.tv_usec) +
                   double(usage.ru_stime.tv_sec) + 1e-6 * double(usage.ru_stime.tv_usec);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::string cmd;
    for (const auto& a : argv) cmd += (cmd.empty() ? "" : " ") + shell_quote(a);
    const std::string how =
        WIFEXITED(status) ? "exit code " + std::to_string(WEXITSTATUS(status)) : "signal " + std::to_string(WTERMSIG(status));
    throw std::runtime_error(log.empty() ? fmt::format("stage command failed ({}): {}", how, cmd)
                                         : fmt::format("{} ({}; output in {})", cmd, how, log.string()));
  }
}

InterruptGuard::InterruptGuard() {
  if (g_guards++ > 0) return;
  g_signal = 0;
  struct sigaction sa {};
  sa.sa_handler = forward_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, &g_old_int);
  sigaction(SIGTERM, &sa, &g_old_term);
}

InterruptGuard::~InterruptGuard() {
  if (--g_guards > 0) return;
  sigaction(SIGINT, &g_old_int, nullptr);
  sigaction(SIGTERM, &g_old_term, nullptr);
}

bool interrupted() { return g_signal != 0; }
int interrupt_signal() { return g_signal.load(); }

std::mutex& hdf5_mutex() {
  static std::mutex m;
  return m;
}

void run_filling_stages(StageRunner& stages, const FillingStageOptions& o,
                        const std::function<void(const std::string&)>& say) {
  const std::string exe = self_executable();
  const std::string version = std::string("janssen ") + JANSSEN_VERSION;
  const fs::path filling = o.dir / "filling.h5", profiles = o.dir / "profiles.h5";
  const fs::path wall = o.dir / "wall.csv", section = o.dir / "section.csv", estimates = o.dir / "estimates.json";

  // fill: the thread count changes only the rounding of the force sums, so it is not part of the
  // fingerprint; an interrupted fill leaves DIR/filling.h5.checkpoint and is resumed from it.
  stages.run("fill", Fingerprint().add(version).add(o.scene_text).hex(), {filling}, [&] {
    const fs::path checkpoint = filling.string() + ".checkpoint";
    bool resume = false;
    if (fs::exists(checkpoint) && !o.force) {
      try {
        std::lock_guard<std::mutex> lock(hdf5_mutex());
        resume = silo::read_filling(checkpoint.string()).scene_text == o.scene_text;
      } catch (const std::exception&) {
        resume = false;  // unreadable checkpoint: start over
      }
    }
    if (resume) say("stage fill: resuming from " + checkpoint.string());
    std::vector<std::string> argv = {exe, "fill"};
    argv.insert(argv.end(), o.scene_args.begin(), o.scene_args.end());
    for (const std::string& a : {std::string("--out"), filling.string(), std::string("--threads"),
                                 std::to_string(o.threads), std::string("--checkpoint-every"),
                                 format_double(o.checkpoint_every), std::string("--force")})
      argv.push_back(a);
    if (resume) argv.push_back("--resume");
    if (o.quiet) argv.push_back("--quiet");
    double cpu = 0;
    try {
      run_child(argv, o.log, &cpu);
    } catch (...) {
      stages.charge_cpu(cpu);  // an interrupted fill resumes: its CPU time so far counts
      throw;
    }
    stages.charge_cpu(cpu);
  });

  std::vector<fs::path> measured = {profiles, wall, section};
  measured.insert(measured.end(), o.measure_outputs.begin(), o.measure_outputs.end());
  stages.run("measure", Fingerprint().add(version).add_file(filling).hex(), measured, [&] {
    run_child({exe, "measure", filling.string(), "--out", profiles.string(), "--csv-dir", o.dir.string(), "--force"},
              o.log);
    if (o.after_measure) o.after_measure();
  });

  // mu_I by the estimate command's automatic choice: the gamma-intensity ratio when every wall shear
  // is >= 0, else the paper's sd ratio (a DEM wall can pull the material down locally).
  std::vector<fs::path> estimated = {estimates};
  estimated.insert(estimated.end(), o.estimate_outputs.begin(), o.estimate_outputs.end());
  // R and a b for the width-free intensities I_K_grain = I_K R / sqrt(a b).
  std::vector<std::string> grain;
  if (o.half_width > 0 && o.ab > 0) grain = {"--half-width", format_double(o.half_width), "--ab", format_double(o.ab)};
  Fingerprint efp;
  efp.add(version);
  for (const auto& g : grain) efp.add(g);
  stages.run("estimate", efp.add_file(wall).add_file(section).hex(), estimated, [&] {
    try {
      std::vector<std::string> argv = {exe, "estimate", "--wall-csv", wall.string(), "--section-csv", section.string(),
                                       "--json", estimates.string(), "--force"};
      argv.insert(argv.end(), grain.begin(), grain.end());
      run_child(argv, o.log);
    } catch (const std::exception& e) {
      if (!o.estimate_failure_is_result || interrupted()) throw;
      nlohmann::json j;
      j["termination"] = "failure";
      std::string reason;  // the child's last error line, else the failed command
      std::ifstream in(o.log);
      for (std::string line; std::getline(in, line);)
        if (line.rfind("janssen: error: ", 0) == 0) reason = line.substr(16);
      j["message"] = "janssen estimate failed: " + (reason.empty() ? std::string(e.what()) : reason);
      write_file_atomically(estimates, true, [&](std::ostream& out) { out << j.dump(2) << "\n"; });
      say("estimation failed (recorded in estimates.json; see log.txt)");
    }
    if (o.after_estimate) o.after_estimate();
  });
}

}  // namespace janssen::cli
