#pragma once
// `janssen ensemble`: R independent fillings of one scene (docs/ensemble.md).
//
// Realization i of a scene with seed s has the seed
//   seed_i = Philox4x64-10(key = {s, kEnsembleSeedStream}, counter = {i, 0, 0, 0})[0] >> 1
// (63 bits, so it fits a TOML integer), so realization i is the same whoever runs it, with any
// --jobs and any number of MPI ranks. Its scene is the base scene's text with the top-level `seed`
// and `name` lines replaced (every other line, comments included, kept as written).
//
// Each realization lives in DIR/realizations/rNNNN/ and runs three resumable stages of the pipeline
// (fill, measure, estimate) as child processes of this executable, recorded in its stages.json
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
};

struct RealizationOutcome {
  int index = 0;
  bool ok = false;                 // every stage done or up to date
  bool estimated = false;          // estimates.json holds estimates (the estimation did not fail)
  std::string message;             // why it failed
};

std::filesystem::path realization_dir(const std::filesystem::path& out, int index);

// Runs the given realizations `jobs` at a time (worker threads, each starting child processes).
// SIGINT/SIGTERM are forwarded to the running children (which checkpoint) and no new realization
// is started; the outcomes then say "interrupted". Never throws for a failing realization: its
// outcome carries the message. `log` is called from several threads, serialised by the caller's lock.
std::vector<RealizationOutcome> run_realizations(const Scene& base, const std::vector<int>& indices,
                                                 const EnsembleRunOptions& options,
                                                 const std::function<void(const std::string&)>& log);

// True once SIGINT/SIGTERM arrived during run_realizations.
bool ensemble_interrupted();

}  // namespace janssen::cli
