// `janssen estimate`: the section-4 procedure on wall-contact and cross-section CSV files.
#include <cmath>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>

#include "cli_common.hpp"
#include "commands.hpp"
#include "estimate_csv.hpp"
#include "estimate_json.hpp"
#include "estimate_options.hpp"
#include "janssen/estimation/procedure.hpp"

namespace janssen::cli {
namespace {

struct EstimateArgs {
  std::string wall_csv, section_csv, profiles, json;
  bool force = false;
  EstimateSettings settings;  // the procedure's options (estimate_options.hpp)
};

void run_estimate(const EstimateArgs& a) {
  {  // the options are checked before any file is read (R and a b may still come from --profiles)
    EstimateSettings s = a.settings;
    s.half_width = s.ab = 0;
    (void)estimation_options(s);
  }
  // Read the input completely before computing or writing anything.
  if (a.profiles.empty() && (a.wall_csv.empty() || a.section_csv.empty()))
    throw std::runtime_error("janssen estimate: give --profiles FILE, or both --wall-csv and --section-csv");
  EstimationInput in;
  if (a.profiles.empty()) {
    in.wall = read_wall_csv(a.wall_csv);
    in.sections = read_section_csv(a.section_csv);
  } else {
    in = read_profiles_input(a.profiles);
  }
  // R and a b: the options win over the profiles file's values.
  EstimateSettings settings = a.settings;
  if (!(settings.half_width > 0)) settings.half_width = in.half_width;
  if (!(settings.ab > 0)) settings.ab = in.ab;
  const janssen::estimation::Options o = estimation_options(settings);
  const auto& wall = in.wall;
  const auto& sections = in.sections;
  const auto summary = janssen::estimation::estimate(wall, sections, o);
  std::cout << "janssen estimate: " << wall.size() << " wall contacts, " << sections.size() << " cross-sections ("
            << (a.profiles.empty() ? a.wall_csv + ", " + a.section_csv : a.profiles) << ")\n"
            << summary.full_report();
  if (summary.termination == janssen::estimation::Termination::failure)
    throw std::runtime_error("estimation failed, no output written:\n" + summary.message);
  if (summary.termination == janssen::estimation::Termination::partial)
    std::cerr << "janssen estimate: warning: some stages failed (see message above)\n";
  if (!a.json.empty()) {
    write_file_atomically(a.json, a.force, [&](std::ostream& out) { write_summary_json(out, summary); });
    std::cout << "wrote " << a.json << "\n";
  }
}

}  // namespace

void register_estimate(CLI::App& app) {
  auto args = std::make_shared<EstimateArgs>();
  CLI::App* cmd = app.add_subcommand("estimate", "estimate kappa_K, I_K, mu_m, mu_I, alpha from wall forces and S(x) (paper section 4)");
  auto* wall = cmd->add_option("--wall-csv", args->wall_csv, "wall contacts: header x,side,normal,shear")->check(check_option::existing_file());
  auto* section = cmd->add_option("--section-csv", args->section_csv, "cross-sections: header x,S")->check(check_option::existing_file());
  cmd->add_option("--profiles", args->profiles, "instead of the two CSV files: a profiles.h5 from janssen measure")
      ->check(check_option::existing_file())
      ->excludes(wall)
      ->excludes(section);
  cmd->add_option("--h-grid", args->settings.h_grid, "window lengths, start:stop:step or a comma list")->capture_default_str();
  cmd->add_option("--plateau", args->settings.plateau, "plateau range lo,hi of h")->capture_default_str();
  cmd->add_option("--json", args->json, "write the summary as JSON to this file");
  cmd->add_flag("--force", args->force, "overwrite an existing JSON file");
  cmd->add_option("--bottom-layer", args->settings.bottom_layer, "depth excluded above the deepest section in the Janssen fit")
      ->capture_default_str()->check(check_option::nonnegative());
  cmd->add_option("--top-layer", args->settings.top_layer, "depth below the first section left out of the scan and the fit (units of R)")
      ->capture_default_str()->check(check_option::nonnegative());
  cmd->add_option("--x-min", args->settings.x_min, "start of the scan and the fit (units of R; replaces --top-layer)")
      ->check(check_option::nonnegative());
  cmd->add_option("--x-max", args->settings.x_max, "end of the scan and the fit (units of R; replaces --bottom-layer)")
      ->check(check_option::nonnegative());
  cmd->add_option("--half-width", args->settings.half_width, "R [m] for I_K_grain = I_K R / sqrt(a b) (default: from --profiles)")
      ->check(check_option::positive());
  cmd->add_option("--ab", args->settings.ab, "grain area a b [m^2] for I_K_grain (default: from the scene text in --profiles)")
      ->check(check_option::positive());
  cmd->add_option("--verdict-samples", args->settings.verdict_samples,
                  "bootstrap profiles of the Janssen-fit verdict (0: no verdict)")->capture_default_str()
      ->check(check_option::integer_at_least(0));
  cmd->add_option("--jackknife-blocks", args->settings.jackknife_blocks, "depth blocks of the jackknife (0: automatic)")
      ->capture_default_str()->check(check_option::integer_at_least(0));
  cmd->add_option("--bootstrap-samples", args->settings.bootstrap_samples, "parametric bootstrap samples of the goodness-of-fit p-values")
      ->capture_default_str();
  cmd->add_option("--seed", args->settings.seed, "seed of the goodness-of-fit bootstrap")->capture_default_str();
  cmd->add_option("--interval-method", args->settings.interval_method,
                  "95% intervals: bootstrap (studentized parametric bootstrap from the fitted model) or jackknife (t_{B-1})")
      ->capture_default_str()
      ->check(check_option::one_of({"bootstrap", "jackknife"}));
  cmd->add_option("--interval-samples", args->settings.interval_samples, "silos drawn by the interval bootstrap")
      ->capture_default_str()
      ->check(check_option::integer_range(19, 1000000));
  cmd->add_option("--interval-seed", args->settings.interval_seed, "seed of the interval bootstrap")->capture_default_str();
  cmd->add_option("--mu-I-method", args->settings.mu_I_method,
                  "mle: sqrt(I_G/I_K) from gamma fits; sd: sd(G)/sd(K) as in the paper; auto: mle unless a shear force is < 0")
      ->capture_default_str()->check(check_option::one_of({"auto", "mle", "sd"}));
  cmd->add_option("--weighting", args->settings.weighting, "Janssen fit weights: uniform or model-variance")
      ->capture_default_str()->check(check_option::one_of({"uniform", "model-variance"}));
  cmd->callback([args] { run_estimate(*args); });
}

}  // namespace janssen::cli
