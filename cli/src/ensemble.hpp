#pragma once
// `janssen ensemble`: R independent fillings of one scene (docs/ensemble.md).
//
// Realization i of a scene with seed s has the seed
//   seed_i = Philox4x64-10(key = {s, kEnsembleSeedStream}, counter = {i, 0, 0, 0})[0] >> 1
// (63 bits, so it fits a TOML integer), so realization i is the same whoever runs it, with any
// --jobs and any number of MPI ranks. Its scene is the base scene's text with the top-level `seed`
// and `name` lines replaced (every other line, comments included, kept as written).
//
// Each realization lives in DIR/realizations/rNNNN/ and runs the three resumable stages of
// stages.hpp (fill, measure, estimate) as child processes of this executable, recorded in its stages.json
// (pipeline_stages.hpp): a finished realization is not redone, an interrupted fill resumes from its
// checkpoint. Children write their output to rNNNN/log.txt.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "scene.hpp"

namespace janssen::cli {

// Philox key word of the realization seeds ("ENSEMBLE" in ASCII); not used by any other stream.
constexpr std::uint64_t kEnsembleSeedStream = 0x454E53454D424C45ULL;

// seed_i as above; in [0, 2^63).
std::uint64_t realization_seed(std::uint64_t scene_seed, std::uint64_t index);

// "r0007" (at least 4 digits).
std::string realization_label(int index);

// The scene text of realization `index`: `text` with its top-level `seed = ...` line replaced by
// `seed = seed_i` and its `name = ...` line by `name = "<base name>-rNNNN"` (inserted at the top
// when absent), and a first comment line naming the base scene and the index.
// Throws std::runtime_error when `text` is not valid TOML.
std::string realization_scene_text(const Scene& base, int index);

// The realizations a rank runs: i = rank, rank + size, rank + 2 size, ... < count.
std::vector<int> realizations_of_rank(int count, int rank, int size);

struct EnsembleRunOptions {
  std::filesystem::path out;       // DIR
  int jobs = 1;                    // realizations at a time (>= 1)
  int threads = 1;                 // OpenMP threads of each filling (>= 1)
  double checkpoint_every = 30;    // wall seconds between fill checkpoints (>= 0)
  bool force = false;              // redo every stage
  std::string log_prefix;          // e.g. "[rank 1] "
  // Progress hook, called from the worker threads: (who, stage) when a stage of a realization
  // starts, (who, "") when it ended (done or failed); who = the task's log prefix and its label
  // ("r0003", "[level] r0003"). Empty: none.
  std::function<void(const std::string& who, const std::string& stage)> on_progress;
  // true: a realization that fails (not by a signal) writes rNNNN/failed.json (message and the fill
  // fingerprint), and a rerun reports it as failed without redoing it unless its scene changed or
  // `force` / `retry_failed` (janssen study: a blow-up is a result of its level)
  bool keep_failures = false;
  bool retry_failed = false;
};

struct RealizationOutcome {
  int index = 0;
  bool ok = false;                 // every stage done or up to date
  bool estimated = false;          // estimates.json holds estimates (the estimation did not fail)
  bool recorded_failure = false;   // failed in an earlier run (DIR/rNNNN/failed.json), not redone
  std::string message;             // why it failed
};

// One realization to run: realization `index` of the ensemble of `scene` in folder `out`.
struct RealizationTask {
  const Scene* scene = nullptr;
  std::filesystem::path out;
  int index = 0;
  std::string log_prefix;  // before the realization's label in its log lines, e.g. "[level] "
};

std::filesystem::path realization_dir(const std::filesystem::path& out, int index);

// Runs the given realizations `jobs` at a time (worker threads, each starting child processes).
// SIGINT/SIGTERM are forwarded to the running children (which checkpoint) and no new realization
// is started; the outcomes then say "interrupted". Never throws for a failing realization: its
// outcome carries the message. `log` is called from several threads, serialised by the caller's lock.
std::vector<RealizationOutcome> run_realizations(const Scene& base, const std::vector<int>& indices,
                                                 const EnsembleRunOptions& options,
                                                 const std::function<void(const std::string&)>& log);
// The same for tasks of several ensembles (options.out unused: each task names its folder), in
// the order given, `jobs` at a time.
std::vector<RealizationOutcome> run_realization_tasks(const std::vector<RealizationTask>& tasks,
                                                      const EnsembleRunOptions& options,
                                                      const std::function<void(const std::string&)>& log);

class MpiSession;
// Rank 0 creates the folders; a barrier, and every rank throws std::runtime_error ("WHAT: cannot
// create the folder...") if rank 0 could not.
void create_folders_on_rank_0(const MpiSession& mpi, const std::vector<std::filesystem::path>& folders,
                              const std::string& what);
// A log function writing whole lines to stdout, safe to call from several threads.
std::function<void(const std::string&)> serialised_stdout_log();

// True once SIGINT/SIGTERM arrived during run_realizations.
bool ensemble_interrupted();

}  // namespace janssen::cli
