// `janssen structure filling.h5 [--json PATH] [--cutoff F] [--force]`
// Crystallisation of a filling (janssen/md/crystallinity.hpp): psi6 (local and global), the share
// of 6-coordinated particles and the mean neighbour count, printed and optionally written as JSON.
#include <filesystem>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "commands.hpp"
#include "janssen/md/crystallinity.hpp"
#include "janssen/silo/state_io.hpp"

namespace janssen::cli {

namespace {

struct StructureArgs {
  std::string filling, json;
  double cutoff = 1.2;
  bool force = false;
};

void run_structure(const StructureArgs& args) {
  if (!args.json.empty()) require_writable_folder(args.json);
  const silo::FillingRecord rec = silo::read_filling(args.filling);
  silo::validate_filling(rec, args.filling);
  const md::Particles& p = rec.state.particles;
  std::vector<Eigen::Vector2d> centre;
  for (std::size_t i = 0; i < p.size(); ++i) centre.push_back({p.x[i], p.y[i]});
  md::CrystallinityOptions opt;
  opt.cutoff_factor = args.cutoff;
  md::Crystallinity k;
  try {
    k = md::crystallinity(centre, p.a, opt);  // a: the disk radius (ellipses: the major semi-axis)
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string(e.what()) + " (--cutoff " + format_double(args.cutoff) + ")");
  }
  nlohmann::ordered_json j;
  j["filling"] = args.filling;
  j["particles"] = k.particles;
  j["cutoff_factor"] = args.cutoff;
  j["psi6_local"] = k.psi6_local;
  j["psi6_global"] = k.psi6_global;
  j["six_coordinated"] = k.six_coordinated;
  j["mean_neighbours"] = k.mean_neighbours;
  if (!args.json.empty())
    write_file_atomically(args.json, args.force, [&](std::ostream& os) { os << j.dump(2) << "\n"; });
  std::cout << fmt::format("janssen structure: {} particles, psi6 local {:.4f}, global {:.4f}, 6-coordinated {:.4f}, "
                           "mean neighbours {:.3f}{}\n",
                           k.particles, k.psi6_local, k.psi6_global, k.six_coordinated, k.mean_neighbours,
                           args.json.empty() ? "" : " -> " + args.json);
}

}  // namespace

void register_structure(CLI::App& app) {
  auto args = std::make_shared<StructureArgs>();
  CLI::App* cmd = app.add_subcommand("structure", "crystallisation of a filling: psi6 and the share of 6-coordinated particles");
  cmd->add_option("filling", args->filling, "a filling.h5")->required()->check(check_option::existing_file());
  cmd->add_option("--json", args->json, "also write the figures to this JSON file");
  cmd->add_option("--cutoff", args->cutoff, "neighbour cutoff in units of the touching distance, in (1, sqrt 2)")->capture_default_str();
  cmd->add_flag("--force", args->force, "overwrite an existing JSON file");
  cmd->callback([args] { run_structure(*args); });
}

}  // namespace janssen::cli
