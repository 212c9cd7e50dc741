// `janssen fill --scene NAME|file.toml --out filling.h5 [--set KEY=VALUE ...] [--threads T]
//               [--checkpoint-every SECONDS] [--resume] [--force]`
// Runs the drip filling of a scene. While running, checkpoints go to <out>.checkpoint (atomic
// write + rename) every --checkpoint-every wall seconds and on SIGINT/SIGTERM; --resume continues
// from that checkpoint. The complete filling is written to <out> at the end and the checkpoint removed.
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include <unistd.h>

#include <fmt/format.h>

#include "cli_common.hpp"
#include "commands.hpp"
#include "janssen/silo/state_io.hpp"
#include "janssen_version.hpp"
#include "progress.hpp"
#include "scene.hpp"

namespace janssen::cli {

namespace {

std::atomic<int> g_signal{0};
extern "C" void on_signal(int sig) { g_signal = sig; }

struct FillArgs {
  std::string scene, out;
  std::vector<std::string> sets;  // --set KEY=VALUE
  int threads = 1;
  double checkpoint_every = -1;  // < 0: the scene's output.checkpoint_every
  bool resume = false, force = false, quiet = false;
};

// Over 80 lines: the fill's setup, resume, run with checkpoints and progress, and output, sharing one SiloFill.
void run_fill(const FillArgs& args, const std::string& command_line) {
  namespace fs = std::filesystem;
  const Scene scene = load_scene(args.scene, parse_overrides(args.sets));
  const std::string checkpoint = args.out + ".checkpoint";
  std::error_code ec;
  if (fs::exists(args.out, ec) && !args.force)
    throw std::runtime_error("output file " + args.out + " exists; pass --force to overwrite it");
  require_writable_folder(args.out);  // the checkpoint and the output go there
  if (args.threads < 1) throw std::runtime_error("--threads " + std::to_string(args.threads) + ": expected >= 1");
  const double every = args.checkpoint_every >= 0 ? args.checkpoint_every : scene.checkpoint_every;

  silo::SiloFillOptions fill_opt = scene.fill;
  fill_opt.threads = args.threads;
  silo::Provenance prov;
  prov.program_version = std::string("janssen ") + JANSSEN_VERSION;
  prov.seed = fill_opt.seed;
  prov.threads = args.threads;
  prov.command_line = command_line;

  silo::SiloFill fill = [&] {
    if (!args.resume) {
      if (fs::exists(checkpoint, ec) && !args.force)
        throw std::runtime_error("a checkpoint " + checkpoint + " exists; pass --resume to continue it or --force to start over");
      return silo::SiloFill(fill_opt, scene.material, scene.engine);
    }
    if (!fs::exists(checkpoint, ec))
      throw std::runtime_error("--resume: no checkpoint " + checkpoint + " to resume");
    silo::FillingRecord rec = silo::read_filling(checkpoint);
    silo::validate_filling(rec, checkpoint);
    if (rec.scene_text != scene.text)
      throw std::runtime_error("--resume: the scene of " + checkpoint + " differs from --scene " + args.scene);
    if (rec.provenance.threads != args.threads)
      std::cerr << "janssen fill: note: the checkpoint ran with " << rec.provenance.threads << " threads, this run uses "
                << args.threads << "; the result is deterministic per thread count only\n";
    prov.wall_time_seconds = rec.provenance.wall_time_seconds;
    prov.created_utc = rec.provenance.created_utc;
    return silo::SiloFill(fill_opt, scene.material, scene.engine, rec.state, rec.progress);
  }();

  const double base_wall = prov.wall_time_seconds;
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  auto record = [&] {
    silo::FillingRecord r;
    r.state = fill.state();
    r.progress = fill.progress();
    r.fill = fill_opt;
    r.material = scene.material;
    r.engine = scene.engine;
    r.scene_text = scene.text;
    r.provenance = prov;
    r.provenance.wall_time_seconds = base_wall + elapsed();
    return r;
  };

  const bool tty = ::isatty(STDERR_FILENO) != 0;
  const std::uint64_t dropped0 = fill.progress().dropped;
  double last_checkpoint = 0;
  ProgressReporter progress("janssen fill", "particles dropped", double(fill_opt.particles), progress_settings(args.quiet));
  g_signal = 0;
  auto old_int = std::signal(SIGINT, on_signal);
  auto old_term = std::signal(SIGTERM, on_signal);
  bool done = false;
  try {
    done = fill.run([&](const silo::FillProgress& p) {
      const double now = elapsed();
      // Drop cost grows like n (steps per drop ~ const, cost per step ~ n): remaining ~ (N^2 - n^2)/(n^2 - n0^2);
      // with sleeping on the cost per step is bounded, remaining ~ (N - n)/(n - n0).
      const double n = double(p.dropped), N = double(fill_opt.particles), n0 = double(dropped0);
      const bool meaningful = n - n0 >= std::max(1.0, 0.02 * (N - n0)) && now >= 2;
      const double eta = p.phase != silo::FillPhase::dropping || !meaningful ? -1
                         : fill_opt.sleep ? now * (N - n) / (n - n0) : now * (N * N - n * n) / (n * n - n0 * n0);
      const char* phase = p.phase == silo::FillPhase::dropping ? "filling" : p.phase == silo::FillPhase::relaxing ? "relaxing" : "done";
      progress.update(n, fmt::format("{}, asleep {}, t_sim {:.3f} s, KE {:.3e} J, max KE_i {:.2e} J, mean F_i/mg {:.1e}",
                                     phase, p.sleeping, p.time, p.kinetic_energy, p.max_particle_kinetic_energy,
                                     p.mean_force_ratio),
                      eta);
      if (g_signal != 0) return false;
      if (every > 0 && now - last_checkpoint >= every) {
        silo::write_filling(checkpoint, record());
        last_checkpoint = now;
      }
      return true;
    });
  } catch (...) {
    std::signal(SIGINT, old_int);
    std::signal(SIGTERM, old_term);
    progress.finish();
    throw;
  }
  std::signal(SIGINT, old_int);
  std::signal(SIGTERM, old_term);
  progress.finish();
  if (!done) {
    silo::write_filling(checkpoint, record());
    throw std::runtime_error(fmt::format("interrupted by signal {} after {} of {} drops; checkpoint written to {}; "
                                         "continue with --resume",
                                         int(g_signal), fill.progress().dropped, fill_opt.particles, checkpoint));
  }
  silo::write_filling(args.out, record());
  fs::remove(checkpoint, ec);
  const auto& p = fill.progress();
  const double R = fill_opt.half_width;
  const std::string stop =
      p.drip_stop == silo::DripStop::target_height
          ? fmt::format("drip stopped at particles.target_height: top surface {:.3f} R >= {:g} R", p.stop_surface_height / R,
                        fill_opt.target_height)
      : fill_opt.target_height > 0
          ? fmt::format("drip stopped at particles.count = {} below particles.target_height (top surface {:.3f} R < {:g} R)",
                        fill_opt.particles, p.stop_surface_height / R, fill_opt.target_height)
          : fmt::format("drip stopped at particles.count = {}", fill_opt.particles);
  if ((tty && !args.quiet) || !p.relaxed || (fill_opt.target_height > 0 && !args.quiet))
    std::fprintf(stderr, "janssen fill: %s: %llu particles (%s), %.3f s simulated, %llu steps, %llu timeouts, KE %.3e J, %s, %.1f s wall\n",
                 args.out.c_str(), (unsigned long long)p.dropped, stop.c_str(), p.time, (unsigned long long)p.steps,
                 (unsigned long long)p.timeouts, p.kinetic_energy,
                 p.relaxed ? "relaxed" : "NOT relaxed (relax.max_time reached)", base_wall + elapsed());
}

}  // namespace

void register_fill(CLI::App& app) {
  auto args = std::make_shared<FillArgs>();
  CLI::App* cmd = app.add_subcommand("fill", "drip-fill a silo (DEM) and write the complete state to an HDF5 file");
  cmd->add_option("--scene", args->scene, "built-in scene name (" + [] {
    std::string s;
    for (const auto& n : builtin_scene_names()) s += (s.empty() ? "" : ", ") + n;
    return s;
  }() + ") or a TOML scene file")->required();
  cmd->add_option("--out", args->out, "output filling.h5")->required();
  cmd->add_option("--threads", args->threads, "OpenMP threads of the force loop (default 1)")->check(check_option::integer_at_least(1));
  cmd->add_option("--checkpoint-every", args->checkpoint_every,
                  "wall seconds between checkpoints to <out>.checkpoint (0 = none; default: the scene's output.checkpoint_every)")
      ->check(check_option::nonnegative());
  cmd->add_flag("--resume", args->resume, "continue from <out>.checkpoint");
  cmd->add_flag("--force", args->force, "overwrite an existing output (and ignore an old checkpoint)");
  cmd->add_option("--set", args->sets,
                  "KEY=VALUE: override a scene key by its dotted TOML path (e.g. engine.integrator=explicit_euler; "
                  "repeatable; checked as a scene file is; the effective scene is stored in the output)");
  add_quiet_flag(cmd, args->quiet);
  cmd->callback([args] {
    const FillArgs& a = *args;
    std::string line = "janssen fill --scene " + a.scene + " --out " + a.out + " --threads " + std::to_string(a.threads);
    for (const auto& o : parse_overrides(a.sets)) line += " --set " + o.text();
    if (a.checkpoint_every >= 0) line += " --checkpoint-every " + format_double(a.checkpoint_every);
    if (a.resume) line += " --resume";
    if (a.force) line += " --force";
    run_fill(a, line);
  });
}

}  // namespace janssen::cli
