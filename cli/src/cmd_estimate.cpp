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
#include "janssen/estimation/procedure.hpp"

namespace janssen::cli {
namespace {

struct EstimateArgs {
  std::string wall_csv, section_csv, profiles, h_grid = "0.1:1.0:0.1", plateau = "0.3,0.7", json;
  bool force = false;
  double bottom_layer = 2.0;
  double top_layer = 1.0;
  double x_min = -1, x_max = -1;
  double half_width = 0, ab = 0;
  int verdict_samples = 99;
  int jackknife_blocks = 0;
  int bootstrap_samples = 199;
  std::uint64_t seed = 20260613;
  std::string mu_I_method = "auto";
  std::string weighting = "uniform";
};

void run_estimate(const EstimateArgs& a) {
  janssen::estimation::Options o;
  o.scan.h_grid = parse_h_grid(a.h_grid, "--h-grid");
  const auto plateau = parse_pair(a.plateau, "--plateau");
  o.scan.plateau_lo = plateau[0];
  o.scan.plateau_hi = plateau[1];
  o.scan.jackknife_blocks = a.jackknife_blocks;
  using janssen::estimation::FrictionRatioMethod;
  o.scan.friction_ratio = a.mu_I_method == "sd"    ? FrictionRatioMethod::sd_ratio
                          : a.mu_I_method == "mle" ? FrictionRatioMethod::gamma_intensities
                                                   : FrictionRatioMethod::automatic;
  o.fit.bottom_layer = a.bottom_layer;
  o.top_layer = a.top_layer;
  o.x_min = a.x_min;
  o.x_max = a.x_max;
  o.verdict.bootstrap_samples = a.verdict_samples;
  o.weighting = a.weighting == "model-variance" ? janssen::estimation::JanssenWeighting::inverse_model_variance
                                                : janssen::estimation::JanssenWeighting::uniform;
  o.gof.bootstrap_samples = a.bootstrap_samples;
  o.gof.seed = a.seed;
  o.validate();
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
  if (a.half_width > 0) in.half_width = a.half_width;
  if (a.ab > 0) in.ab = a.ab;
  if ((in.half_width > 0) != (in.ab > 0))
    throw std::runtime_error(std::string("janssen estimate: ") + (in.half_width > 0 ? "--ab" : "--half-width") +
                             " is missing: the width-free intensities I_K_grain = I_K R / sqrt(a b) need both R and a b");
  if (in.half_width > 0) o.grain_scale = in.half_width / std::sqrt(in.ab);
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
  auto* wall = cmd->add_option("--wall-csv", args->wall_csv, "wall contacts: header x,side,normal,shear")->check(CLI::ExistingFile);
  auto* section = cmd->add_option("--section-csv", args->section_csv, "cross-sections: header x,S")->check(CLI::ExistingFile);
  cmd->add_option("--profiles", args->profiles, "instead of the two CSV files: a profiles.h5 from janssen measure")
      ->check(CLI::ExistingFile)
      ->excludes(wall)
      ->excludes(section);
  cmd->add_option("--h-grid", args->h_grid, "window lengths, start:stop:step or a comma list")->capture_default_str();
  cmd->add_option("--plateau", args->plateau, "plateau range lo,hi of h")->capture_default_str();
  cmd->add_option("--json", args->json, "write the summary as JSON to this file");
  cmd->add_flag("--force", args->force, "overwrite an existing JSON file");
  cmd->add_option("--bottom-layer", args->bottom_layer, "depth excluded above the deepest section in the Janssen fit")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  cmd->add_option("--top-layer", args->top_layer, "depth below the first section left out of the scan and the fit (units of R)")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  cmd->add_option("--x-min", args->x_min, "start of the scan and the fit (units of R; replaces --top-layer)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--x-max", args->x_max, "end of the scan and the fit (units of R; replaces --bottom-layer)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--half-width", args->half_width, "R [m] for I_K_grain = I_K R / sqrt(a b) (default: from --profiles)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--ab", args->ab, "grain area a b [m^2] for I_K_grain (default: from the scene text in --profiles)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--verdict-samples", args->verdict_samples,
                  "bootstrap profiles of the Janssen-fit verdict (0: no verdict)")->capture_default_str();
  cmd->add_option("--jackknife-blocks", args->jackknife_blocks, "depth blocks of the jackknife (0: automatic)")->capture_default_str();
  cmd->add_option("--bootstrap-samples", args->bootstrap_samples, "parametric bootstrap samples of the goodness-of-fit p-values")
      ->capture_default_str();
  cmd->add_option("--seed", args->seed, "seed of the goodness-of-fit bootstrap")->capture_default_str();
  cmd->add_option("--mu-I-method", args->mu_I_method,
                  "mle: sqrt(I_G/I_K) from gamma fits; sd: sd(G)/sd(K) as in the paper; auto: mle unless a shear force is < 0")
      ->capture_default_str()->check(CLI::IsMember({"auto", "mle", "sd"}));
  cmd->add_option("--weighting", args->weighting, "Janssen fit weights: uniform or model-variance")
      ->capture_default_str()->check(CLI::IsMember({"uniform", "model-variance"}));
  cmd->callback([args] { run_estimate(*args); });
}

}  // namespace janssen::cli
