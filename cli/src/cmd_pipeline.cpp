// `janssen pipeline --scene NAME|file.toml|LIST|paper-all --out DIR [--threads T] [--force]`
// Fill -> measure -> estimate -> predict -> report (docs/pipeline.md). Every stage is resumable:
// it is skipped when its outputs exist and its fingerprint (program version, parameters, input file
// contents) matches the record in DIR/stages.json. The fill and measure stages run this program's own
// `janssen fill` and `janssen measure` subcommands as child processes (so an interrupted fill resumes
// from its checkpoint with `--resume`); the other stages run in process.
#include <cmath>
#include <cstdlib>
#include <functional>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "commands.hpp"
#include "estimate_csv.hpp"
#include "janssen/estimation/moving_average.hpp"
#include "janssen/estimation/predictions.hpp"
#include "janssen/silo/measure.hpp"
#include "janssen/silo/state_io.hpp"
#include "janssen/moments.hpp"
#include "janssen/noise_parameters.hpp"
#include "janssen_version.hpp"
#include "pipeline_stages.hpp"
#include "progress.hpp"
#include "scene.hpp"
#include "stages.hpp"

namespace janssen::cli {

namespace {

namespace fs = std::filesystem;

struct PipelineArgs {
  std::string scene, out;
  std::vector<std::string> sets;  // --set KEY=VALUE
  int threads = 1;
  bool force = false, quiet = false;
  double checkpoint_every = 30;
};

// Stages of one scene (fill, measure, estimate, predict, report), for the progress line.
constexpr int kStagesPerScene = 5;

void write_text(const fs::path& path, const std::function<void(std::ostream&)>& body) {
  write_file_atomically(path, true, body);
}

// Plot-ready files of the filling: particles.csv, forces.csv (lengths / R, forces / (R^2 gamma)),
// filling.json (the scalars of the report).
void export_filling(const fs::path& dir, const Scene& scene, const std::string& command) {
  const silo::FillingRecord rec = silo::read_filling((dir / "filling.h5").string());
  const silo::ProfilesRecord prof = silo::read_profiles((dir / "profiles.h5").string());
  const silo::Measurement& m = prof.measurement;
  const double R = m.half_width, force_scale = R * R * m.gamma;
  const auto& p = rec.state.particles;
  write_text(dir / "particles.csv", [&](std::ostream& os) {
    os << "x,y,a,b,angle\n";
    for (std::size_t i = 0; i < p.size(); ++i)
      os << format_double(p.x[i] / R) << ',' << format_double(p.y[i] / R) << ',' << format_double(p.a[i] / R) << ','
         << format_double(p.b[i] / R) << ',' << format_double(p.angle[i]) << '\n';
  });

  const md::System sys = silo::system_at_state(rec, scene.engine);
  write_text(dir / "forces.csv", [&](std::ostream& os) {
    os << "x1,y1,x2,y2,force,kind\n";
    for (const md::Contact& c : sys.contacts()) {
      const double f = std::hypot(c.fx, c.fy) / force_scale;
      const double x2 = c.kind == md::ContactKind::particle_particle ? p.x[c.j] : c.cx;
      const double y2 = c.kind == md::ContactKind::particle_particle ? p.y[c.j] : c.cy;
      os << format_double(p.x[c.i] / R) << ',' << format_double(p.y[c.i] / R) << ',' << format_double(x2 / R) << ','
         << format_double(y2 / R) << ',' << format_double(f) << ','
         << (c.kind == md::ContactKind::particle_particle ? "pair" : "wall") << '\n';
    }
  });

  nlohmann::json j;
  j["scene"] = scene.name;
  j["description"] = scene.description;
  j["particles"] = m.particles;
  j["aspect_ratio"] = rec.fill.aspect;
  j["half_width_m"] = R;
  j["fill_height_over_R"] = m.top_height / R;
  j["packing_fraction"] = m.packing_fraction;
  j["weight_density"] = m.gamma;
  j["coordination_number"] = m.coordination_number;
  j["wall_share"] = (m.wall_shear_left + m.wall_shear_right) / m.total_weight;
  j["floor_share"] = m.floor_load / m.total_weight;
  j["balance_error"] = m.balance_relative;
  j["kinetic_energy_J"] = m.kinetic_energy;
  j["relaxed"] = rec.progress.relaxed;
  j["simulated_time_s"] = rec.progress.time;
  j["seed"] = rec.provenance.seed;
  j["threads"] = rec.provenance.threads;
  j["fill_wall_time_s"] = rec.provenance.wall_time_seconds;
  j["program_version"] = rec.provenance.program_version;
  j["created_utc"] = rec.provenance.created_utc;
  j["command"] = command;
  j["scene_text"] = rec.scene_text;  // the effective scene (after --set), as stored in filling.h5
  j["provenance_keys"] = {"scene", "description", "program_version", "created_utc", "seed", "threads",
                          "fill_wall_time_s", "simulated_time_s", "relaxed", "command"};
  write_text(dir / "filling.json", [&](std::ostream& os) { os << j.dump(2) << "\n"; });
}


// The estimation's input from profiles.h5 (already dimensionless).
void load_profiles(const fs::path& dir, estimation::WallContacts& wall, estimation::CrossSections& sections) {
  EstimationInput in = read_profiles_input(dir / "profiles.h5");
  wall = std::move(in.wall);
  sections = std::move(in.sections);
}

// Moving averages for the figures: windows.csv (non-overlapping windows, h = 0.2, 0.5, 0.8: the
// independent samples of Fig 2) and curves.csv (h = 0.5, windows every h/20: Figs 3-7).
void export_moving_averages(const fs::path& dir) {
  estimation::WallContacts wall;
  estimation::CrossSections sections;
  load_profiles(dir, wall, sections);
  auto write_series = [](std::ostream& os, const estimation::WindowSeries& w) {
    for (std::size_t i = 0; i < w.size(); ++i)
      os << format_double(w.h) << ',' << format_double(w.x_center(i)) << ',' << format_double(w.normal[i]) << ','
         << format_double(w.shear[i]) << ',' << format_double(w.S[i]) << ',' << format_double(w.K[i]) << ','
         << (w.mu_defined[i] ? format_double(w.mu[i]) : std::string("nan")) << '\n';
  };
  const char* header = "h,x,normal,shear,S,K,mu\n";
  write_text(dir / "windows.csv", [&](std::ostream& os) {
    os << header;
    for (double h : {0.2, 0.5, 0.8}) write_series(os, estimation::moving_averages(wall, sections, h));
  });
  estimation::MovingAverageOptions smooth;
  smooth.step_fraction = 0.05;
  write_text(dir / "curves.csv", [&](std::ostream& os) {
    os << header;
    write_series(os, estimation::moving_averages(wall, sections, 0.5, smooth));
  });
}


// The report script (PREFIX/share/janssen/make_report.py or the source tree's).
fs::path report_script() { return cli::report_script("JANSSEN_REPORT_SCRIPT", "make_report.py"); }

nlohmann::json read_json(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  try {
    return nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    throw std::runtime_error(path.string() + ": not valid JSON: " + e.what());
  }
}

double json_number(const nlohmann::json& j, const std::string& key, const fs::path& path) {
  if (!j.contains(key) || !j[key].is_number())
    throw std::runtime_error(path.string() + ": key " + key + " is missing or not a number");
  return j[key].get<double>();
}

// The model's mean and mean +- sd functions at the four estimates (paper Figs 4-7): the
// estimation's own predictions (estimation::Summary::predictions, in estimates.json: 200 depths up
// to the deepest section less h, by estimation::predict, formulas in predictions.hpp). KS_x is the
// centre of the window [x, x + h) of the normal-stress prediction, to plot beside curves.csv.
void write_predictions(const fs::path& dir) {
  const fs::path path = dir / "estimates.json";
  const nlohmann::json est = read_json(path);
  if (est.contains("mu_m_undefined")) {  // a runaway Janssen fit: no model to predict from
    write_text(dir / "predictions.csv", [&](std::ostream& os) { os << "x,S_mean,S_sd,KS_x,KS_mean,KS_sd,K_mean,K_sd,mu_mean\n"; });
    return;
  }
  if (!est.contains("predictions") || !est["predictions"].is_object())
    throw std::runtime_error(path.string() + ": key predictions is missing");
  const nlohmann::json& p = est["predictions"];
  const double h = json_number(p, "h", path);
  std::vector<std::vector<double>> cols;
  for (const char* key : {"x", "S_mean", "S_sd", "normal_mean", "normal_sd", "K_mean", "K_sd"}) {
    if (!p.contains(key) || !p[key].is_array())
      throw std::runtime_error(path.string() + ": key predictions." + key + " is missing or not an array");
    std::vector<double> v;
    for (const auto& x : p[key]) v.push_back(x.is_number() ? x.get<double>() : std::nan(""));
    if (!cols.empty() && v.size() != cols[0].size())
      throw std::runtime_error(path.string() + ": predictions." + key + " differs in length from predictions.x");
    cols.push_back(std::move(v));
  }
  if (cols[0].empty())
    throw std::runtime_error(path.string() + ": no predictions (the estimation gave no model parameters)");
  const double mu_m = json_number(p, "mu_m", path);
  write_text(dir / "predictions.csv", [&](std::ostream& os) {
    os << "x,S_mean,S_sd,KS_x,KS_mean,KS_sd,K_mean,K_sd,mu_mean\n";
    for (std::size_t i = 0; i < cols[0].size(); ++i)
      os << format_double(cols[0][i]) << ',' << format_double(cols[1][i]) << ',' << format_double(cols[2][i]) << ','
         << format_double(cols[0][i] + h / 2) << ',' << format_double(cols[3][i]) << ',' << format_double(cols[4][i])
         << ',' << format_double(cols[5][i]) << ',' << format_double(cols[6][i]) << ',' << format_double(mu_m) << '\n';
  });
}

// `progress` counts stages over every scene of the run; stages_before = stages of earlier scenes.
void run_one(const PipelineArgs& args, const fs::path& dir, const std::string& scene_arg, ProgressReporter& progress,
             int stages_before) {
  const std::vector<SceneOverride> overrides = parse_overrides(args.sets);
  const Scene scene = load_scene(scene_arg, overrides);
  fs::create_directories(dir);
  const std::string version = std::string("janssen ") + JANSSEN_VERSION;
  std::string command = "janssen pipeline --scene " + shell_quote(scene_arg) + " --out " + shell_quote(dir.string()) +
                        " --threads " + std::to_string(args.threads);
  for (const auto& o : overrides) command += " --set " + shell_quote(o.text());
  StageRunner stages(dir, args.force, [&](const std::string& line) {
    progress.suspend();
    std::cout << "[" << scene.name << "] " << line << "\n" << std::flush;
  });
  stages.set_command(command);
  int stages_done = 0;
  stages.set_on_stage([&](const std::string& name, bool finished) {
    stages_done += finished ? 1 : 0;
    if (!finished && name == "fill") return;  // the child `janssen fill` draws its own progress line
    progress.update(stages_before + stages_done,
                    "[" + scene.name + "] " + (finished ? "stage " + name + " finished" : "stage " + name + " running"));
  });
  const fs::path estimates = dir / "estimates.json";
  InterruptGuard guard;  // a signal reaches the running stage (which checkpoints), then this run stops

  FillingStageOptions fo;
  fo.dir = dir;
  fo.scene_text = scene.text;
  fo.scene_args = {"--scene", scene_arg};
  for (const auto& o : overrides) fo.scene_args.insert(fo.scene_args.end(), {"--set", o.text()});
  fo.threads = args.threads;
  fo.checkpoint_every = args.checkpoint_every;
  fo.force = args.force;
  fo.quiet = args.quiet;
  fo.measure_outputs = {dir / "particles.csv", dir / "forces.csv", dir / "filling.json"};
  if (scene.measure_stress_field) fo.measure_outputs.push_back(dir / "stress_field.csv");  // [measure] stress_field = true
  fo.half_width = scene.fill.half_width;
  fo.ab = scene.fill.ab_product;
  fo.after_measure = [&] { export_filling(dir, scene, command); };
  fo.estimate_outputs = {dir / "windows.csv", dir / "curves.csv"};
  fo.after_estimate = [&] { export_moving_averages(dir); };
  run_filling_stages(stages, fo, [&](const std::string& line) {
    progress.suspend();
    std::cout << "[" << scene.name << "] " << line << "\n";
  });

  stages.run("predict", Fingerprint().add(version).add_file(estimates).add_file(dir / "section.csv").hex(),
             {dir / "predictions.csv"}, [&] { write_predictions(dir); });

  stages.run("report",
             [&] {
               Fingerprint fp;
               fp.add(version).add_file(estimates).add_file(dir / "filling.json").add_file(dir / "predictions.csv")
                   .add_file(dir / "curves.csv").add_file(report_script());
               if (scene.measure_stress_field) fp.add_file(dir / "stress_field.csv");
               return fp.hex();
             }(),
             {dir / "report.md", dir / "report.html"},
             [&] { run_child({"/usr/bin/python3", report_script().string(), dir.string()}); });
  if (interrupted()) throw std::runtime_error("interrupted by signal " + std::to_string(interrupt_signal()));
  progress.suspend();
  std::cout << "[" << scene.name << "] report: " << (dir / "report.md").string() << "\n";
}

// The paper's Tables 2 and 3 by eccentricity e = a/b: kappa_K, I_K, mu_m, mu_I.
struct PaperEstimates {
  double e, kappa_K, I_K, mu_m, mu_I;
};
constexpr PaperEstimates kPaperTables[] = {
    {1.21, 0.90, 0.25, 0.330, 0.425}, {2.25, 0.70, 0.15, 0.412, 0.528},
    {3.00, 0.80, 0.18, 0.458, 0.534}, {4.00, 0.86, 0.71, 0.521, 0.625}};

// Several scenes, each into DIR/<scene name or file stem>/, then DIR/comparison.md: the estimates
// of every scene beside the paper's values for its eccentricity where the paper has them.
void run_scene_list(const PipelineArgs& args, const std::vector<std::string>& scenes) {
  std::vector<fs::path> dirs;
  for (const auto& name : scenes) {
    const fs::path dir = fs::path(args.out) / fs::path(name).stem();
    for (const auto& d : dirs)
      if (d == dir) throw std::runtime_error("--scene: two scenes would share the output folder " + dir.string());
    dirs.push_back(dir);
  }
  for (const auto& name : scenes) load_scene(name, parse_overrides(args.sets));  // every scene valid before any output
  ProgressReporter progress("janssen pipeline", "stages", double(kStagesPerScene * scenes.size()),
                            progress_settings(args.quiet));
  progress.set_unequal_steps();
  for (std::size_t i = 0; i < scenes.size(); ++i) run_one(args, dirs[i], scenes[i], progress, kStagesPerScene * int(i));
  progress.finish();
  const double na = std::nan("");
  auto cell = [](double v, double se) {
    if (!std::isfinite(v)) return std::string("-");
    return std::isfinite(se) ? fmt::format("{:.4g} ± {:.2g}", v, se) : fmt::format("{:.4g}", v);
  };
  write_text(fs::path(args.out) / "comparison.md", [&](std::ostream& os) {
    os << "# Estimates across scenes, beside the paper's Tables 2 and 3\n\n"
       << "Each cell: ours (± standard error) / the paper's value for the same eccentricity (\"-\": the paper "
       << "reports e = 1.21, 2.25, 3.00, 4.00 only). Produced by `janssen pipeline --scene " << args.scene
       << " --out " << args.out << "`.\n\n| scene | e | particles | kappa_K | I_K | mu_m | mu_I | alpha |\n"
       << "|---|---|---|---|---|---|---|---|\n";
    for (std::size_t i = 0; i < scenes.size(); ++i) {
      const fs::path est_path = dirs[i] / "estimates.json", fill_path = dirs[i] / "filling.json";
      const nlohmann::json est = read_json(est_path), fill = read_json(fill_path);
      const double e = json_number(fill, "aspect_ratio", fill_path);
      PaperEstimates paper{e, na, na, na, na};
      for (const auto& row : kPaperTables)
        if (std::abs(row.e - e) < 5e-3) paper = row;
      auto ours = [&](const char* key) {
        const std::string se = std::string(key) + "_se";
        if (est.contains(std::string(key) + "_undefined")) return std::string("undefined (runaway fit)");
        return cell(json_number(est, key, est_path),
                    est.contains(se) && est[se].is_number() ? est[se].get<double>() : na);
      };
      const double paper_alpha = std::isfinite(paper.kappa_K)
                                     ? mean_inf(NoiseParameters::from_paper(paper.kappa_K, paper.I_K, paper.mu_m, paper.mu_I))
                                     : na;
      os << fmt::format("| {} | {:.2f} | {} | {} / {} | {} / {} | {} / {} | {} / {} | {} / {} |\n",
                        dirs[i].filename().string(), e, json_number(fill, "particles", fill_path), ours("kappa_K"),
                        cell(paper.kappa_K, na), ours("I_K"), cell(paper.I_K, na), ours("mu_m"), cell(paper.mu_m, na),
                        ours("mu_I"), cell(paper.mu_I, na), ours("alpha"), cell(paper_alpha, na));
    }
  });
  std::cout << "comparison: " << (fs::path(args.out) / "comparison.md").string() << "\n";
}

}  // namespace

void add_pipeline_command(CLI::App& app) {
  auto args = std::make_shared<PipelineArgs>();
  CLI::App* cmd = app.add_subcommand("pipeline", "fill a silo, measure it, estimate the model and write a report");
  cmd->add_option("--scene", args->scene,
                  "built-in scene, TOML file, a comma list of these (each into DIR/<name>/, plus DIR/comparison.md), "
                  "or paper-all (the six paper scenes)")
      ->required();
  cmd->add_option("--out", args->out, "output folder")->required();
  cmd->add_option("--threads", args->threads, "OpenMP threads of the DEM force loop (default 1)")->check(check_option::integer_at_least(1));
  cmd->add_option("--checkpoint-every", args->checkpoint_every, "wall seconds between fill checkpoints (default 30)")
      ->check(check_option::nonnegative());
  cmd->add_flag("--force", args->force, "redo every stage even when its outputs are up to date");
  cmd->add_option("--set", args->sets,
                  "KEY=VALUE: override a scene key by its dotted TOML path (e.g. time_step.fill=1e-4; repeatable; "
                  "docs/cli.md lists the keys)");
  add_quiet_flag(cmd, args->quiet);
  cmd->callback([args] {
    if (args->scene == "paper-all") {
      run_scene_list(*args, {"paper-e1.00", "paper-e1.04", "paper-e1.21", "paper-e2.25", "paper-e3.00", "paper-e4.00"});
    } else if (args->scene.find(',') != std::string::npos) {
      std::vector<std::string> scenes;
      std::stringstream list(args->scene);
      for (std::string item; std::getline(list, item, ',');) {
        if (item.empty()) throw std::runtime_error("--scene " + args->scene + ": an empty name in the list");
        scenes.push_back(item);
      }
      run_scene_list(*args, scenes);
    } else {
      ProgressReporter progress("janssen pipeline", "stages", kStagesPerScene, progress_settings(args->quiet));
      progress.set_unequal_steps();
      run_one(*args, args->out, args->scene, progress, 0);
      progress.finish();
    }
  });
}

}  // namespace janssen::cli
