// `janssen study --scene S --vary KEY=v1,v2[,...] [--vary ...] [--design factorial|oat] [--set KEY=VALUE ...]
//               --realizations R --out DIR [--jobs J] [--threads T] [--checkpoint-every S] [--force]
//               [--retry-failed]`
// One ensemble per level of the design (study.hpp, docs/studies.md) in DIR/levels/<level>/, all on
// the same realization seeds; the realizations of every level are run J at a time (realization 0 of
// every level first, then 1, ...: an interrupted study has paired data early). Resumable: a rerun
// skips finished realizations and resumes interrupted fills; a realization that failed (a blow-up
// of the engine, a failed measurement) is recorded and reported as failed, not redone unless
// --retry-failed. Under `mpirun -np P` the tasks are spread over the ranks and rank 0 writes
// DIR/study.json, study.md and the figures.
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

#include "cli_common.hpp"
#include "progress.hpp"
#include "commands.hpp"
#include "ensemble.hpp"
#include "ensemble_mpi.hpp"
#include "scene.hpp"
#include "stages.hpp"
#include "study.hpp"

namespace janssen::cli {

namespace {

namespace fs = std::filesystem;

struct StudyArgs {
  std::string scene, out, design = "factorial";
  std::vector<std::string> vary, sets;
  int realizations = 0, jobs = 1, threads = 1;
  double checkpoint_every = 30;
  bool force = false, retry_failed = false, quiet = false;
};

// Runs the figure script; the PNG files it listed in DIR/study_figures.txt, or a note why there are none.
std::vector<std::string> draw_figures(const fs::path& out, std::string& note) {
  std::error_code ec;
  fs::remove(out / "study_figures.txt", ec);
  fs::remove(out / "figures_note.txt", ec);
  if (!fs::exists("/usr/bin/python3", ec)) {
    note = "No figures: /usr/bin/python3 (Debian's python3 with python3-matplotlib) was not found.";
    return {};
  }
  try {
    run_child({"/usr/bin/python3", report_script("JANSSEN_STUDY_SCRIPT", "study_figures.py").string(), out.string()});
  } catch (const std::exception& e) {
    note = std::string("No figures: the figure script failed: ") + e.what();
    return {};
  }
  std::vector<std::string> present;
  std::ifstream list(out / "study_figures.txt");
  for (std::string line; std::getline(list, line);)
    if (!line.empty() && fs::exists(out / line, ec)) present.push_back(line);
  if (present.empty()) note = figures_note(out);
  return present;
}

// Over 80 lines: check every level's scene, run the task list over ranks, then rank 0's analysis and files; one
// sequence that shares the levels, the folders and the progress reporter.
void run_study(const StudyArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  if (a.design != "factorial" && a.design != "oat")
    throw std::runtime_error("--design " + a.design + ": expected factorial or oat");
  StudyInput in;
  in.out = a.out;
  in.realizations = a.realizations;
  in.design = a.design == "oat" ? StudyDesign::oat : StudyDesign::factorial;
  for (const auto& v : a.vary) in.factors.push_back(parse_vary(v));
  const std::vector<SceneOverride> sets = parse_overrides(a.sets);
  for (const auto& f : in.factors)
    for (const auto& o : sets)
      if (o.key == f.key) throw std::runtime_error("--vary " + f.key + ": the key is also given to --set");
  in.levels = study_levels(in.factors, in.design);
  // Every level's scene is checked before anything is written.
  for (const auto& level : in.levels) {
    std::vector<SceneOverride> all = sets;
    all.insert(all.end(), level.settings.begin(), level.settings.end());
    try {
      in.scenes.push_back(load_scene(a.scene, all));
    } catch (const std::exception& e) {
      throw std::runtime_error("--vary: level " + level.name + ": " + e.what());
    }
  }
  in.scene_name = in.scenes.front().name;
  for (const auto& o : in.levels.front().settings)
    if (o.key == "name") throw std::runtime_error("--vary name: the scene name cannot be a factor");

  MpiSession mpi(mpi_wanted());
  const fs::path out(a.out);
  std::vector<fs::path> folders;
  for (const auto& level : in.levels) folders.push_back(out / "levels" / level.folder / "realizations");
  create_folders_on_rank_0(mpi, folders, "--out " + a.out);
  std::size_t mine = 0;  // tasks of this rank
  for (std::size_t k = 0; k < std::size_t(a.realizations) * in.levels.size(); ++k) mine += int(k) % mpi.size() == mpi.rank();
  ProgressReporter progress(mpi.size() > 1 ? fmt::format("janssen study [rank {}]", mpi.rank()) : "janssen study",
                            "realizations", double(mine), progress_settings(a.quiet));
  const auto stdout_log = serialised_stdout_log();
  const auto log = [&](const std::string& line) {
    progress.suspend();
    stdout_log(line);
  };
  // Realization-major order: r0 of every level, then r1, ...; task k runs on rank k mod P.
  std::vector<RealizationTask> tasks;
  std::vector<std::string> task_levels;
  std::vector<std::size_t> all_index;
  for (int i = 0; i < a.realizations; ++i)
    for (std::size_t l = 0; l < in.levels.size(); ++l) {
      if (int(all_index.size()) % mpi.size() == mpi.rank()) {
        tasks.push_back({&in.scenes[l], out / "levels" / in.levels[l].folder, i, "[" + in.levels[l].name + "] "});
        task_levels.push_back(in.levels[l].name);
      }
      all_index.push_back(l);
    }
  EnsembleRunOptions opt;
  opt.jobs = a.jobs;
  opt.threads = a.threads;
  opt.checkpoint_every = a.checkpoint_every;
  opt.force = a.force;
  opt.keep_failures = true;
  opt.retry_failed = a.retry_failed;
  if (mpi.size() > 1) opt.log_prefix = fmt::format("[rank {}] ", mpi.rank());
  if (mpi.rank() == 0)
    log(fmt::format("janssen study: scene {}, {} levels ({}), {} realizations each, {} at a time{}, into {}",
                    in.scene_name, in.levels.size(), a.design, a.realizations, a.jobs,
                    mpi.size() > 1 ? fmt::format(" on each of {} MPI ranks", mpi.size()) : "", out.string()));
  TaskBoard board(progress);  // realizations ended out of this rank's, and the running ones' stages
  opt.on_progress = [&board](const std::string& who, const std::string& stage) { board.stage(who, stage); };
  const std::vector<RealizationOutcome> outcomes = run_realization_tasks(tasks, opt, log);
  progress.finish();
  long long failed = 0;
  for (const auto& o : outcomes) failed += o.ok ? 0 : 1;
  const long long interrupted_ranks = mpi.sum(ensemble_interrupted() ? 1 : 0);
  const long long total_failed = mpi.sum(failed);
  const double wall = mpi.max(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  // Rank 0 needs every outcome's message: the others' failures are re-read from their failed.json.
  if (mpi.rank() != 0) return;
  if (interrupted_ranks > 0)
    throw std::runtime_error("interrupted; rerun the same command to resume (finished realizations are kept, "
                             "interrupted fills resume from their checkpoints)");
  in.outcomes = outcomes;
  in.outcome_levels = task_levels;
  if (mpi.size() > 1)
    for (std::size_t k = 0; k < all_index.size(); ++k) {
      if (int(k) % mpi.size() == 0) continue;
      const std::size_t l = all_index[k];
      const int i = int(k / in.levels.size());
      const fs::path failed_file = realization_dir(out / "levels" / in.levels[l].folder, i) / "failed.json";
      if (fs::exists(failed_file)) {
        RealizationOutcome o;
        o.index = i;
        std::ifstream fin(failed_file);
        try {
          o.message = nlohmann::json::parse(fin).at("message").get<std::string>();
        } catch (const std::exception&) {
          o.message = "failed (see its log.txt)";
        }
        in.outcomes.push_back(o);
        in.outcome_levels.push_back(in.levels[l].name);
      }
    }
  in.command = "janssen study --scene " + shell_quote(a.scene);
  for (const auto& v : a.vary) in.command += " --vary " + shell_quote(v);
  if (a.design != "factorial") in.command += " --design " + a.design;
  for (const auto& o : sets) in.command += " --set " + shell_quote(o.text());
  in.command += " --realizations " + std::to_string(a.realizations) + " --out " + shell_quote(a.out) + " --jobs " +
                std::to_string(a.jobs);
  if (a.threads != 1) in.command += " --threads " + std::to_string(a.threads);
  if (mpi.size() > 1) in.command = fmt::format("mpirun -np {} ", mpi.size()) + in.command;
  const nlohmann::json study = analyse_study(in);
  std::string note;
  const auto figures = draw_figures(out, note);
  write_study_markdown(in, study, figures, note);
  log(fmt::format("janssen study: {} levels, {} realization(s) failed, {:.1f} s wall; report {}", in.levels.size(),
                  total_failed, wall, (out / "study.md").string()));
}

}  // namespace

void register_study(CLI::App& app) {
  auto args = std::make_shared<StudyArgs>();
  CLI::App* cmd = app.add_subcommand(
      "study", "one ensemble per level of scene keys on common seeds: pooled estimates, paired differences, Holm p-values");
  cmd->add_option("--scene", args->scene, "built-in scene name or a TOML scene file")->required();
  cmd->add_option("--vary", args->vary, "KEY=v1,v2,...: a scene key (dotted TOML path) and its levels; repeatable")
      ->required();
  cmd->add_option("--design", args->design,
                  "factorial (every combination) or oat (one factor at a time around the first value of each)")
      ->capture_default_str();
  cmd->add_option("--set", args->sets, "KEY=VALUE: a scene override applied at every level (repeatable)");
  cmd->add_option("--realizations", args->realizations, "realizations R per level (the same seeds at every level)")
      ->required()
      ->check(check_option::integer_range(1, 9999));
  cmd->add_option("--out", args->out, "output folder (on a file system every MPI rank sees)")->required();
  cmd->add_option("--jobs", args->jobs, "fillings run at a time (per MPI rank; default 1)")->check(check_option::integer_range(1, 256));
  cmd->add_option("--threads", args->threads, "OpenMP threads of each filling (default 1)")->check(check_option::integer_at_least(1));
  cmd->add_option("--checkpoint-every", args->checkpoint_every, "wall seconds between fill checkpoints (default 30)")
      ->check(check_option::nonnegative());
  cmd->add_flag("--force", args->force, "redo every realization even when it is up to date");
  add_quiet_flag(cmd, args->quiet);
  cmd->add_flag("--retry-failed", args->retry_failed, "redo the realizations that failed in an earlier run");
  cmd->callback([args] { run_study(*args); });
}

}  // namespace janssen::cli
