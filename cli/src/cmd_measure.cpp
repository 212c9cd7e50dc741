// `janssen measure filling.h5 --out profiles.h5 [--csv-dir DIR] [--force]
//                 [--stress-field] [--cg-width W] [--grid-spacing G] [--kernel gaussian|lucy]`
// Measures a complete filling (see janssen/silo/measure.hpp) and writes profiles.h5 and, with
// --csv-dir, DIR/wall.csv (x,side,normal,shear) and DIR/section.csv (x,S) in the dimensionless
// form of the estimation. With --stress-field (or the scene's [measure] stress_field = true) also the
// coarse-grained field (janssen/silo/stress_field.hpp): profiles.h5 /stress_field and DIR/stress_field.csv
// (X,x,sxx,syy,sxy,K; the nodes with syy > 0), and for a silo DIR/stress_field_stats.json (the K
// field statistics, docs/fields.md). A heap scene ([silo] kind = "heap") also writes DIR/floor.csv
// (X,normal,shear: every floor contact, X from the release point [m], forces [N]), DIR/base_pressure.csv,
// DIR/surface.csv and DIR/heap.json. No output is replaced without --force; all outputs are checked first.
#include <cmath>
#include <cstdio>
#include <optional>
#include <vector>
#include <filesystem>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "commands.hpp"
#include "field_analysis.hpp"
#include "janssen/silo/heap_measure.hpp"
#include "janssen/silo/measure.hpp"
#include "janssen/silo/stress_field.hpp"
#include "janssen/silo/state_io.hpp"
#include "janssen_version.hpp"
#include "scene.hpp"

namespace janssen::cli {

namespace {

struct MeasureArgs {
  std::string filling, out, csv_dir;
  bool force = false;
  bool stress_field = false;
  double cg_width = 0, grid_spacing = 0;  // 0: the scene's
  std::string kernel;                     // empty: the scene's
};

void write_json(const std::filesystem::path& path, const nlohmann::json& j) {
  write_file_atomically(path, true, [&](std::ostream& os) { os << j.dump(2) << '\n'; });
}

// --cg-width, --grid-spacing, --kernel (0 and empty: the scene's).
void check_field_options(const MeasureArgs& args) {
  if (args.cg_width < 0 || !std::isfinite(args.cg_width))
    throw std::runtime_error(fmt::format("--cg-width {} is invalid: expected a width > 0 (particle sizes)", args.cg_width));
  if (args.grid_spacing < 0 || !std::isfinite(args.grid_spacing))
    throw std::runtime_error(fmt::format("--grid-spacing {} is invalid: expected a step > 0 (units of R)", args.grid_spacing));
  if (!args.kernel.empty() && args.kernel != "gaussian" && args.kernel != "lucy")
    throw std::runtime_error("--kernel " + args.kernel + " is invalid: expected gaussian or lucy");
}

// DIR/wall.csv (x, side, normal, shear) and DIR/section.csv (x, S) of the dimensionless profiles.
void write_profile_csvs(const std::filesystem::path& wall_csv, const std::filesystem::path& section_csv,
                        const silo::DimensionlessProfiles& p) {
  write_file_atomically(wall_csv, true, [&](std::ostream& os) {
    os << "x,side,normal,shear\n";
    for (const auto& w : p.wall)
      os << format_double(w.x) << ',' << (w.right ? "right" : "left") << ',' << format_double(w.normal) << ','
         << format_double(w.shear) << '\n';
  });
  write_file_atomically(section_csv, true, [&](std::ostream& os) {
    os << "x,S\n";
    for (const auto& s : p.sections) os << format_double(s.x) << ',' << format_double(s.S) << '\n';
  });
}

// DIR/stress_field.csv: the nodes with sigma_yy > 0, top row first, in the profile's scales.
void write_field_csv(const std::filesystem::path& path, const silo::StressFieldProfile& sf) {
  const silo::CgGrid& g = sf.grid;
  write_file_atomically(path, true, [&](std::ostream& os) {
    os << "X,x,sxx,syy,sxy,K\n";
    for (std::size_t kk = g.ny; kk-- > 0;)  // top row first: depth increasing
      for (std::size_t j = 0; j < g.nx; ++j) {
        const Eigen::Matrix2d st = g.at(j, kk).stress() / sf.stress_scale;
        if (!(st(1, 1) > 0)) continue;
        const double sxy = 0.5 * (st(0, 1) + st(1, 0));
        os << format_double((g.x0 + double(j) * g.dx - sf.origin_x) / sf.length_scale) << ','
           << format_double((sf.top_height - (g.y0 + double(kk) * g.dy)) / sf.length_scale) << ','
           << format_double(st(0, 0)) << ',' << format_double(st(1, 1)) << ',' << format_double(sxy) << ','
           << format_double(st(0, 0) / st(1, 1)) << '\n';
      }
  });
}

// The heap's files in DIR: floor.csv, base_pressure.csv, surface.csv, heap.json.
void write_heap_files(const std::filesystem::path& dir, const silo::HeapMeasurement& heap, const silo::FillingRecord& rec) {
  const std::filesystem::path floor_csv = dir / "floor.csv", pressure_csv = dir / "base_pressure.csv",
                              surface_csv = dir / "surface.csv", heap_json = dir / "heap.json";
  write_file_atomically(floor_csv, true, [&](std::ostream& os) {
    os << "X,normal,shear\n";
    for (const auto& c : heap.floor)
      os << format_double(c.X) << ',' << format_double(c.normal) << ',' << format_double(c.shear) << '\n';
  });
  write_file_atomically(pressure_csv, true, [&](std::ostream& os) {
    os << "X,p,contacts\n";
    for (const auto& b : heap.pressure)
      os << format_double(b.X) << ',' << format_double(b.pressure) << ',' << b.contacts << '\n';
  });
  write_file_atomically(surface_csv, true, [&](std::ostream& os) {
    os << "X,height\n";
    for (const auto& p : heap.surface) os << format_double(p.X) << ',' << format_double(p.height) << '\n';
  });
  nlohmann::json j = {{"particles", heap.particles},
                      {"aspect_ratio", rec.fill.aspect},
                      {"release_mode", rec.fill.release_mode == silo::ReleaseMode::rain ? "rain" : "point"},
                      {"release_span_m", rec.fill.release_span},
                      {"release_sources", rec.fill.release_sources},
                      {"total_weight_N", heap.total_weight},
                      {"floor_normal_N", heap.floor_normal},
                      {"balance_relative", heap.balance_relative},
                      {"side_wall_contacts", heap.side_wall_contacts},
                      {"outside_particles", heap.outside_particles},
                      {"base_left_m", heap.base_left},
                      {"base_right_m", heap.base_right},
                      {"half_base_width_m", heap.half_base_width},
                      {"height_m", heap.height},
                      {"gamma", heap.gamma},
                      {"mean_pressure_N_per_m", heap.mean_pressure},
                      {"angle_left_deg", heap.angle_left},
                      {"angle_right_deg", heap.angle_right},
                      {"angle_of_repose_deg", heap.angle_of_repose},
                      {"relaxed", rec.progress.relaxed},
                      {"seed", rec.fill.seed}};
  write_json(heap_json, j);
}

// The measurement's summary lines on stdout (d: the particle size [m]).
void print_summary(const silo::Measurement& m, const silo::HeapMeasurement* heap, const silo::StressFieldProfile* sf,
                   const silo::CgOptions& cg, double d, const std::string& out) {
  if (heap)
    std::cout << fmt::format("janssen measure: heap of {} particles, half base width {:.4g} m, height {:.4g} m, angle of "
                             "repose {:.2f} deg (left {:.2f}, right {:.2f}), floor carries {:.6f} W, {} side-wall contacts, "
                             "{} particles outside the base\n",
                             heap->particles, heap->half_base_width, heap->height, heap->angle_of_repose, heap->angle_left,
                             heap->angle_right, heap->floor_normal / heap->total_weight, heap->side_wall_contacts,
                             heap->outside_particles);
  if (sf)
    std::cout << fmt::format("janssen measure: stress field {} x {} nodes, {} kernel, w = {:.4g} m ({} particle sizes)\n",
                             sf->grid.nx, sf->grid.ny, cg.kernel == silo::CgKernel::lucy ? "lucy" : "gaussian", cg.width,
                             format_double(cg.width / d));
  std::cout << fmt::format(
      "janssen measure: {} particles, R = {:.4g} m, top H = {:.4g} m ({:.3g} R), gamma = {:.6g} N/m^2, packing {:.4f}, "
      "z = {:.3f}\n  walls carry {:.4f} W (left {:.4f}, right {:.4f}), floor {:.4f} W, balance residual {:.2e} W, "
      "KE {:.3e} J\n  {} wall contacts, {} sections -> {}\n",
      m.particles, m.half_width, m.top_height, m.top_height / m.half_width, m.gamma, m.packing_fraction,
      m.coordination_number, (m.wall_shear_left + m.wall_shear_right) / m.total_weight,
      m.wall_shear_left / m.total_weight, m.wall_shear_right / m.total_weight, m.floor_load / m.total_weight,
      m.balance_relative, m.kinetic_energy, m.wall_contacts.size(), m.sections.size(), out);
}

void run_measure(const MeasureArgs& args) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path dir(args.csv_dir);
  const fs::path wall_csv = dir / "wall.csv", section_csv = dir / "section.csv", field_csv = dir / "stress_field.csv",
                 stats_json = dir / "stress_field_stats.json", floor_csv = dir / "floor.csv",
                 pressure_csv = dir / "base_pressure.csv", surface_csv = dir / "surface.csv", heap_json = dir / "heap.json";
  check_field_options(args);
  const silo::FillingRecord rec = silo::read_filling(args.filling);
  const Scene scene = parse_scene(rec.scene_text, args.filling + ":/scene", "stored");
  const bool field = args.stress_field || scene.measure_stress_field;
  if (!args.force) {
    std::vector<fs::path> outs = {args.out};
    if (!args.csv_dir.empty()) {
      outs.insert(outs.end(), {wall_csv, section_csv});
      if (field) outs.insert(outs.end(), {field_csv, stats_json});
      if (scene.heap) outs.insert(outs.end(), {floor_csv, pressure_csv, surface_csv, heap_json});
    }
    for (const auto& p : outs)
      if (fs::exists(p, ec)) throw std::runtime_error("output file " + p.string() + " exists; pass --force to overwrite it");
  }
  silo::validate_filling(rec, args.filling);
  if (rec.progress.phase != silo::FillPhase::done)
    throw std::runtime_error(fmt::format("{}: the filling is incomplete ({} of {} particles dropped); finish it with "
                                         "janssen fill --resume",
                                         args.filling, rec.progress.dropped, rec.fill.particles));
  const md::System sys = silo::system_at_state(rec, scene.engine);
  const silo::PileSnapshot snap = silo::make_snapshot(sys);
  silo::Measurement m = silo::measure(snap, scene.measure);
  std::optional<silo::HeapMeasurement> heap;
  if (scene.heap) heap = silo::measure_heap(snap);
  silo::CgOptions cg;
  cg.kernel = args.kernel.empty() ? scene.cg_kernel : args.kernel == "lucy" ? silo::CgKernel::lucy : silo::CgKernel::gaussian;
  const double d = 2 * std::sqrt(rec.fill.ab_product);  // particle size: the equal-area diameter
  cg.width = (args.cg_width > 0 ? args.cg_width : scene.cg_width) * d;
  const double spacing = args.grid_spacing > 0 ? args.grid_spacing : scene.grid_spacing;
  std::optional<silo::StressFieldProfile> sf;
  nlohmann::json stats;
  if (field) {
    sf = heap ? silo::heap_stress_field(snap, *heap, 0.0, cg, spacing)
              : silo::silo_stress_field(snap, m.top_height, m.gamma, cg, spacing);
    if (!heap) {
      FieldAnalysisOptions fo;
      fo.particle_size = d;
      stats = analyse_k_field(*sf, snap, m, fo);
    }
  }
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
  out.stress_field = sf;
  if (field)
    out.provenance.command_line += fmt::format(" --stress-field --cg-width {} --grid-spacing {} --kernel {}",
                                               format_double(cg.width / d), format_double(spacing),
                                               cg.kernel == silo::CgKernel::lucy ? "lucy" : "gaussian");
  if (!args.csv_dir.empty()) fs::create_directories(args.csv_dir);
  require_writable_folder(args.out);
  if (!args.csv_dir.empty()) require_writable_folder(wall_csv);
  silo::write_profiles(args.out, out);
  if (!args.csv_dir.empty()) try {
    write_profile_csvs(wall_csv, section_csv, out.dimensionless);
    if (sf) {
      write_field_csv(field_csv, *sf);
      if (!heap) write_json(stats_json, stats);
    }
    if (heap) write_heap_files(dir, *heap, rec);
  } catch (...) {  // no partial output: the CSV files go with the profiles they were derived from
    fs::remove(args.out, ec);
    for (const auto& p : {wall_csv, section_csv, field_csv, stats_json, floor_csv, pressure_csv, surface_csv, heap_json})
      fs::remove(p, ec);
    throw;
  }
  print_summary(m, heap ? &*heap : nullptr, sf ? &*sf : nullptr, cg, d, args.out);
}

}  // namespace

void register_measure(CLI::App& app) {
  auto args = std::make_shared<MeasureArgs>();
  CLI::App* cmd = app.add_subcommand("measure", "measure wall contacts and cross-section stresses of a filling.h5");
  cmd->add_option("filling", args->filling, "a complete filling.h5 from janssen fill")->required();
  cmd->add_option("--out", args->out, "output profiles.h5")->required();
  cmd->add_option("--csv-dir", args->csv_dir, "also write wall.csv and section.csv (dimensionless) into this folder");
  cmd->add_flag("--force", args->force, "overwrite existing outputs");
  cmd->add_flag("--stress-field", args->stress_field,
                "also the coarse-grained stress field (profiles.h5 /stress_field, stress_field.csv; on by the scene's "
                "[measure] stress_field = true)");
  cmd->add_option("--cg-width", args->cg_width, "kernel width w (standard deviation) in particle sizes 2 sqrt(a b) (default: the scene's, 1)");
  cmd->add_option("--grid-spacing", args->grid_spacing, "field grid step in units of R (default: the scene's, 0.05)");
  cmd->add_option("--kernel", args->kernel, "gaussian (cut at 3w) or lucy (default: the scene's, gaussian)");
  cmd->callback([args] { run_measure(*args); });
}

}  // namespace janssen::cli
