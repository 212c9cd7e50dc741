// `janssen ensemble --scene NAME|file.toml --realizations R --out DIR [--set KEY=VALUE ...] [--jobs J]
//                   [--threads T] [--checkpoint-every S] [--force]`
// R independent fillings of one scene (seeds in ensemble.hpp), J at a time, each through the
// resumable fill -> measure -> estimate stages in DIR/realizations/rNNNN/; then the pooled
// estimation (ensemble_analysis.hpp) and DIR/ensemble.md with figures. Under `mpirun -np P` the
// realizations are spread over the ranks (rank r runs i = r, r + P, ...; DIR must be on a file
// system every rank sees) and rank 0 writes the pooled results after all ranks finished: the same
// files as a local run. docs/ensemble.md.
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "commands.hpp"
#include "ensemble.hpp"
#include "ensemble_analysis.hpp"
#include "ensemble_mpi.hpp"
#include "janssen_version.hpp"
#include "progress.hpp"
#include "scene.hpp"
#include "stages.hpp"

namespace janssen::cli {

namespace {

namespace fs = std::filesystem;

struct EnsembleArgs {
  std::string scene, out;
  std::vector<std::string> sets;  // --set KEY=VALUE
  int realizations = 0;
  int jobs = 1;
  int threads = 1;
  double checkpoint_every = 30;
  bool force = false, quiet = false;
};

// Draws the figures with Debian's python; returns the PNG names present, or sets `note`.
std::vector<std::string> draw_figures(const fs::path& out, std::string& note) {
  const std::vector<std::string> names = {"fig_ensemble_S.png", "fig_ensemble_KS.png", "fig_ensemble_K.png",
                                          "fig_ensemble_estimates.png"};
  std::error_code ec;
  for (const auto& n : names) fs::remove(out / n, ec);
  fs::remove(out / "figures_note.txt", ec);
  const std::string python = "/usr/bin/python3";
  const std::string script = report_script("JANSSEN_ENSEMBLE_SCRIPT", "ensemble_figures.py").string();
  if (!fs::exists(python, ec)) {
    note = "No figures: /usr/bin/python3 (Debian's python3 with python3-matplotlib) was not found.";
    return {};
  }
  try {
    run_child({python, script, out.string()});
  } catch (const std::exception&) {
    note = "No figures: the figure script " + script + " failed (its messages are above in the output).";
    return {};
  }
  std::vector<std::string> present;
  for (const auto& n : names)
    if (fs::exists(out / n, ec)) present.push_back(n);
  if (present.empty()) note = figures_note(out);
  return present;
}

// Per-realization stage times from their stages.json, and the totals of this run.
void write_timings(const fs::path& out, const EnsembleArgs& a, int ranks, double wall_seconds) {
  nlohmann::json j;
  j["jobs"] = a.jobs;
  j["ranks"] = ranks;
  j["threads_per_filling"] = a.threads;
  j["wall_seconds"] = wall_seconds;
  j["realizations"] = nlohmann::json::array();
  for (int i = 0; i < a.realizations; ++i) {
    nlohmann::json r;
    r["index"] = i;
    std::ifstream in(realization_dir(out, i) / "stages.json");
    try {
      const auto s = nlohmann::json::parse(in);
      for (const auto& [name, rec] : s.at("stages").items()) {
        r[name + "_seconds"] = rec.at("seconds");
        r[name + "_status"] = rec.at("status");
      }
    } catch (const std::exception&) {
      r["status"] = "no stages.json";
    }
    j["realizations"].push_back(r);
  }
  write_file_atomically(out / "timings.json", true, [&](std::ostream& os) { os << j.dump(2) << "\n"; });
}

void run_ensemble(const EnsembleArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<SceneOverride> overrides = parse_overrides(a.sets);
  const Scene base = load_scene(a.scene, overrides);
  MpiSession mpi(mpi_wanted());
  const fs::path out(a.out);
  create_folders_on_rank_0(mpi, {out / "realizations"}, "--out " + a.out);
  const std::vector<int> mine = realizations_of_rank(a.realizations, mpi.rank(), mpi.size());
  ProgressReporter progress(mpi.size() > 1 ? fmt::format("janssen ensemble [rank {}]", mpi.rank()) : "janssen ensemble",
                            "realizations", double(mine.size()), progress_settings(a.quiet));
  const auto stdout_log = serialised_stdout_log();
  const auto log = [&](const std::string& line) {
    progress.suspend();
    stdout_log(line);
  };
  EnsembleRunOptions opt;
  opt.out = out;
  opt.jobs = a.jobs;
  opt.threads = a.threads;
  opt.checkpoint_every = a.checkpoint_every;
  opt.force = a.force;
  if (mpi.size() > 1) opt.log_prefix = fmt::format("[rank {}] ", mpi.rank());
  TaskBoard board(progress);  // realizations ended out of this rank's, and the running ones' stages
  opt.on_progress = [&board](const std::string& who, const std::string& stage) { board.stage(who, stage); };
  if (mpi.rank() == 0)
    log(fmt::format("janssen ensemble: scene {}, {} realizations, {} at a time{}, into {}", base.name, a.realizations, a.jobs,
                    mpi.size() > 1 ? fmt::format(" on each of {} MPI ranks ({})", mpi.size(), mpi.library_version()) : "",
                    out.string()));
  const auto outcomes = run_realizations(base, mine, opt, log);
  progress.finish();
  long long failed = 0;
  for (const auto& o : outcomes) failed += o.ok ? 0 : 1;
  const long long total_failed = mpi.sum(failed);
  const long long interrupted = mpi.sum(ensemble_interrupted() ? 1 : 0);
  const double wall = mpi.max(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  if (mpi.rank() != 0) return;  // its failures are logged above; rank 0 exits non-zero for them
  if (interrupted > 0)
    throw std::runtime_error(fmt::format("interrupted; {} realization(s) not finished (their fills checkpointed); "
                                         "rerun the same command to resume",
                                         total_failed));
  std::string command = "janssen ensemble --scene " + a.scene + " --realizations " + std::to_string(a.realizations) +
                        " --out " + a.out + " --jobs " + std::to_string(a.jobs);
  if (!overrides.empty()) command += " " + overrides_text(overrides);
  if (a.threads != 1) command += " --threads " + std::to_string(a.threads);
  if (mpi.size() > 1) command = fmt::format("mpirun -np {} ", mpi.size()) + command;
  const EnsembleAnalysisOptions analysis;
  const EnsembleSummary summary = analyse_ensemble(out, base, a.realizations, analysis);
  std::string note;
  const auto figures = draw_figures(out, note);
  write_ensemble_markdown(out, base, a.realizations, summary, analysis, command, figures, note);
  write_timings(out, a, mpi.size(), wall);
  log(fmt::format("janssen ensemble: {} of {} realizations complete ({} estimated), {:.1f} s wall; consistency with the "
                  "model: {}; report {}",
                  summary.realizations, a.realizations, summary.estimated, wall,
                  summary.tested ? (summary.consistent ? "consistent" : "NOT consistent") : "not tested",
                  (out / "ensemble.md").string()));
  if (total_failed > 0)
    throw std::runtime_error(fmt::format("{} realization(s) failed (messages above; output in their log.txt); the "
                                         "report covers the complete ones",
                                         total_failed));
}

}  // namespace

void register_ensemble(CLI::App& app) {
  auto args = std::make_shared<EnsembleArgs>();
  CLI::App* cmd = app.add_subcommand(
      "ensemble", "R independent fillings of one scene (J at a time, or over MPI ranks), pooled estimates and a report");
  cmd->add_option("--scene", args->scene, "built-in scene name or a TOML scene file")->required();
  cmd->add_option("--realizations", args->realizations, "number R of fillings (realization i has a seed derived from "
                                                        "the scene's seed and i)")
      ->required()
      ->check(check_option::integer_range(1, 9999));
  cmd->add_option("--out", args->out, "output folder (on a file system every MPI rank sees)")->required();
  cmd->add_option("--jobs", args->jobs, "fillings run at a time on this machine (per MPI rank; default 1)")
      ->check(check_option::integer_range(1, 256));
  cmd->add_option("--threads", args->threads, "OpenMP threads of each filling (default 1)")->check(check_option::integer_at_least(1));
  cmd->add_option("--checkpoint-every", args->checkpoint_every, "wall seconds between fill checkpoints (default 30)")
      ->check(check_option::nonnegative());
  cmd->add_flag("--force", args->force, "redo every realization even when it is up to date");
  cmd->add_option("--set", args->sets,
                  "KEY=VALUE: override a scene key by its dotted TOML path (repeatable; checked as a scene file is)");
  add_quiet_flag(cmd, args->quiet);
  cmd->callback([args] { run_ensemble(*args); });
}

}  // namespace janssen::cli
