// `janssen measure filling.h5 --out profiles.h5 [--csv-dir DIR] [--force]`
// Measures a complete filling (see janssen/silo/measure.hpp) and writes profiles.h5 and, with
// --csv-dir, DIR/wall.csv (x,side,normal,shear) and DIR/section.csv (x,S) in the dimensionless
// form of the estimation. No output is replaced without --force; all outputs are checked first.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

#include "cli_common.hpp"
#include "commands.hpp"
#include "janssen/silo/measure.hpp"
#include "janssen/silo/state_io.hpp"
#include "janssen_version.hpp"
#include "scene.hpp"

namespace janssen::cli {

namespace {

struct MeasureArgs {
  std::string filling, out, csv_dir;
  bool force = false;
};

void run_measure(const MeasureArgs& args) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path wall_csv = fs::path(args.csv_dir) / "wall.csv", section_csv = fs::path(args.csv_dir) / "section.csv";
  if (!args.force) {
    if (fs::exists(args.out, ec)) throw std::runtime_error("output file " + args.out + " exists; pass --force to overwrite it");
    if (!args.csv_dir.empty())
      for (const auto& p : {wall_csv, section_csv})
        if (fs::exists(p, ec)) throw std::runtime_error("output file " + p.string() + " exists; pass --force to overwrite it");
  }
  const silo::FillingRecord rec = silo::read_filling(args.filling);
  silo::validate_filling(rec, args.filling);
  if (rec.progress.phase != silo::FillPhase::done)
    throw std::runtime_error(fmt::format("{}: the filling is incomplete ({} of {} particles dropped); finish it with "
                                         "janssen fill --resume",
                                         args.filling, rec.progress.dropped, rec.fill.particles));
  const Scene scene = parse_scene(rec.scene_text, args.filling + ":/scene", "stored");
  const md::System sys = silo::system_at_state(rec, scene.engine);
  silo::Measurement m = silo::measure(silo::make_snapshot(sys), scene.measure);
  if (!scene.measure_wall_contacts) m.wall_contacts.clear();
  if (!scene.measure_sections) m.sections.clear();

  silo::ProfilesRecord out;
  out.measurement = m;
  out.dimensionless = silo::dimensionless(m);
  out.scene_text = rec.scene_text;
  out.provenance = rec.provenance;
  out.provenance.program_version = std::string("janssen ") + JANSSEN_VERSION;
  out.provenance.created_utc.clear();
  out.provenance.command_line = "janssen measure " + args.filling + " --out " + args.out +
                                (args.csv_dir.empty() ? "" : " --csv-dir " + args.csv_dir) + (args.force ? " --force" : "");
  out.source_filling = args.filling;
  if (!args.csv_dir.empty()) fs::create_directories(args.csv_dir);
  require_writable_folder(args.out);
  if (!args.csv_dir.empty()) require_writable_folder(wall_csv);
  silo::write_profiles(args.out, out);
  if (!args.csv_dir.empty()) try {
    write_file_atomically(wall_csv, true, [&](std::ostream& os) {
      os << "x,side,normal,shear\n";
      for (const auto& w : out.dimensionless.wall)
        os << format_double(w.x) << ',' << (w.right ? "right" : "left") << ',' << format_double(w.normal) << ','
           << format_double(w.shear) << '\n';
    });
    write_file_atomically(section_csv, true, [&](std::ostream& os) {
      os << "x,S\n";
      for (const auto& s : out.dimensionless.sections) os << format_double(s.x) << ',' << format_double(s.S) << '\n';
    });
  } catch (...) {  // no partial output: the CSV files go with the profiles they were derived from
    fs::remove(args.out, ec);
    fs::remove(wall_csv, ec);
    throw;
  }
  std::cout << fmt::format(
      "janssen measure: {} particles, R = {:.4g} m, top H = {:.4g} m ({:.3g} R), gamma = {:.6g} N/m^2, packing {:.4f}, "
      "z = {:.3f}\n  walls carry {:.4f} W (left {:.4f}, right {:.4f}), floor {:.4f} W, balance residual {:.2e} W, "
      "KE {:.3e} J\n  {} wall contacts, {} sections -> {}\n",
      m.particles, m.half_width, m.top_height, m.top_height / m.half_width, m.gamma, m.packing_fraction,
      m.coordination_number, (m.wall_shear_left + m.wall_shear_right) / m.total_weight,
      m.wall_shear_left / m.total_weight, m.wall_shear_right / m.total_weight, m.floor_load / m.total_weight,
      m.balance_relative, m.kinetic_energy, m.wall_contacts.size(), m.sections.size(), args.out);
}

}  // namespace

void register_measure(CLI::App& app) {
  auto args = std::make_shared<MeasureArgs>();
  CLI::App* cmd = app.add_subcommand("measure", "measure wall contacts and cross-section stresses of a filling.h5");
  cmd->add_option("filling", args->filling, "a complete filling.h5 from janssen fill")->required();
  cmd->add_option("--out", args->out, "output profiles.h5")->required();
  cmd->add_option("--csv-dir", args->csv_dir, "also write wall.csv and section.csv (dimensionless) into this folder");
  cmd->add_flag("--force", args->force, "overwrite existing outputs");
  cmd->callback([args] { run_measure(*args); });
}

}  // namespace janssen::cli
