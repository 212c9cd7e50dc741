#pragma once
// Resumable stages of `janssen pipeline`. A stage is redone only when its fingerprint (a hash of
// the program version, the stage's parameters and the contents of its input files) differs from
// the one recorded in DIR/stages.json, or one of its outputs is missing, or when forced.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace janssen::cli {

// FNV-1a 64-bit hash, folded over strings and file contents.
class Fingerprint {
 public:
  Fingerprint& add(const std::string& text);
  // Throws std::runtime_error naming the file when it cannot be read.
  Fingerprint& add_file(const std::filesystem::path& file);
  std::string hex() const;

 private:
  std::uint64_t state_ = 0xcbf29ce484222325ULL;
};

struct StageRecord {
  std::string fingerprint;
  std::string status;  // "done" (ran now), "up to date" (skipped), "failed"
  double seconds = 0;  // wall time of the run that produced the outputs
  double cpu_seconds = 0;  // CPU time charged by the body (charge_cpu), summed over failed or interrupted runs
};

class StageRunner {
 public:
  // Reads DIR/stages.json when present (a corrupt file is ignored and rewritten).
  StageRunner(std::filesystem::path dir, bool force, std::function<void(const std::string&)> log);

  // Runs `body` unless the recorded fingerprint matches and every output exists.
  // The record is saved (atomically) after each stage. Exceptions from `body` propagate.
  void run(const std::string& name, const std::string& fingerprint, const std::vector<std::filesystem::path>& outputs,
           const std::function<void()>& body);

  void set_command(std::string command) { command_ = std::move(command); }
  // Called when a stage starts running (finished = false, after its "running" log line) and when it
  // is done or found up to date (finished = true): the progress reporter's hook.
  void set_on_stage(std::function<void(const std::string& name, bool finished)> f) { on_stage_ = std::move(f); }
  // Adds CPU seconds (e.g. of a child process) to the stage that is running.
  void charge_cpu(double seconds) { cpu_ += seconds; }
  const std::map<std::string, StageRecord>& records() const { return records_; }

 private:
  void save() const;
  std::filesystem::path dir_;
  bool force_;
  std::function<void(const std::string&)> log_;
  std::map<std::string, StageRecord> records_;
  std::vector<std::string> order_;
  std::string command_;
  std::function<void(const std::string&, bool)> on_stage_;
  double cpu_ = 0;
};

}  // namespace janssen::cli
