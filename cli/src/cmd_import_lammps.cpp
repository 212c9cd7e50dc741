// `janssen import-lammps --atoms DUMP --pairs DUMP [--walls DUMP] --width W --out filling.h5 ...`
// A settled disk silo from LAMMPS (validation/peers/lammps/silo_fill.in writes the dumps; column
// names in lammps_columns.hpp) becomes a complete filling.h5 that `janssen measure`, `estimate`,
// `export` and `structure` accept. The tangential springs are fitted so that the engine's contact
// forces at the imported state equal LAMMPS' (md::state_from_contact_forces); the import refuses
// the files when they do not (--tolerance).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "cli_common.hpp"
#include "commands.hpp"
#include "janssen/md/contact_import.hpp"
#include "janssen/silo/measure.hpp"
#include "janssen/silo/state_io.hpp"
#include "janssen/md/walls.hpp"
#include "janssen_version.hpp"
#include "lammps_columns.hpp"
#include "lammps_dump.hpp"
#include "scene.hpp"

namespace janssen::cli {

namespace {

struct ImportArgs {
  std::string atoms, pairs, walls, out;
  double width = 0, x_left = NAN, floor = 0;
  double stiffness = 1.8e5, damping = 40.0, tangential_ratio = 2.0 / 7.0, friction = 0.9, wall_damping = 40.0,
         gravity = 9.82;
  double tolerance = 1e-6;
  bool force = false;
  std::string command_line;
};

// The stored scene: what measure, export and structure rebuild the engine and material from.
std::string scene_text(const ImportArgs& a, std::size_t n, double r, double mass) {
  return fmt::format(
      "# Imported from LAMMPS by janssen import-lammps (atoms {}, pairs {}{}).\n"
      "name = \"lammps-import\"\n"
      "description = \"LAMMPS filling: {} disks of radius {} m, 2R = {} m\"\n\n"
      "[silo]\nwidth = {}\n\n[particles]\naspect = 1.0\nab = {}\ncount = {}\n\n"
      "[material]\nnormal_stiffness = {}\nnormal_damping = {}\ntangential_ratio = {}\nfriction = {}\n"
      "wall_tangential_damping = {}\nmass = {}\ngravity = {}\n",
      a.atoms, a.pairs, a.walls.empty() ? "" : ", walls " + a.walls, n, format_double(r), format_double(a.width),
      format_double(a.width), format_double(r * r), n, format_double(a.stiffness), format_double(a.damping),
      format_double(a.tangential_ratio), format_double(a.friction), format_double(a.wall_damping),
      format_double(mass), format_double(a.gravity));
}

// Over 80 lines: the import's steps in order (particles, pair forces, wall forces, progress, state, file),
// each reading the dump columns the next needs.
void run_import(const ImportArgs& args) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!args.force && fs::exists(args.out, ec))
    throw std::runtime_error("output file " + args.out + " exists; pass --force to overwrite it");
  if (!(std::isfinite(args.width) && args.width > 0))
    throw std::runtime_error("--width " + format_double(args.width) + " is invalid: expected the silo width 2R > 0 [m]");
  if (!(args.tolerance > 0)) throw std::runtime_error("--tolerance " + format_double(args.tolerance) + " is invalid: expected > 0");
  require_writable_folder(args.out);
  const double R = 0.5 * args.width;
  const double x_left = std::isnan(args.x_left) ? -R : args.x_left;
  const double shift_x = -(x_left + R), shift_y = -args.floor;  // to walls at +-R, floor at 0

  const DumpFrame atoms = read_dump(args.atoms, "ATOMS");
  const std::size_t n = atoms.rows();
  if (n == 0) throw std::runtime_error(args.atoms + ": no atoms");
  const auto& id = atoms.column("id");
  const auto& x = atoms.column("x");
  const auto& y = atoms.column("y");
  const auto& rad = atoms.column("radius");
  auto optional = [&](const char* name) { return atoms.has(name) ? &atoms.column(name) : nullptr; };
  const auto *mass_col = optional("mass"), *vx = optional("vx"), *vy = optional("vy"), *wz = optional("omegaz");
  if (!mass_col) throw std::runtime_error(args.atoms + ": no column mass (the disks' mass is needed for the weight)");

  // Particles in id order; all disks congruent (the filling format stores one a, b, mass).
  std::vector<std::size_t> order(n);
  for (std::size_t k = 0; k < n; ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](std::size_t p, std::size_t q) { return id[p] < id[q]; });
  std::map<double, std::size_t> index;  // LAMMPS id -> particle index
  const double r = rad[order[0]], mass = (*mass_col)[order[0]];
  const auto [a, b] = md::semi_axes_for_aspect(1.0, r * r);
  if (!(std::isfinite(r) && r > 0 && std::fabs(a - r) <= 1e-12 * r))
    throw std::runtime_error(args.atoms + ": radius " + format_double(r) + " is invalid: expected a finite value > 0");
  md::Particles p;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t row = order[k];
    if (!index.emplace(id[row], k).second)
      throw std::runtime_error(args.atoms + ": atom id " + format_double(id[row]) + " appears twice");
    if (rad[row] != r || (*mass_col)[row] != mass)
      throw std::runtime_error(args.atoms + ": atom id " + format_double(id[row]) + " has radius " +
                               format_double(rad[row]) + " and mass " + format_double((*mass_col)[row]) +
                               ": expected congruent disks (radius " + format_double(r) + ", mass " +
                               format_double(mass) + ")");
    const double xi = x[row] + shift_x, yi = y[row] + shift_y;
    if (!(std::isfinite(xi) && std::isfinite(yi) && xi > -R && xi < R && yi > 0))
      throw std::runtime_error(args.atoms + ": atom id " + format_double(id[row]) + " at (" + format_double(x[row]) +
                               ", " + format_double(y[row]) + ") is outside the silo (--width, --x-left, --floor)");
    p.x.push_back(xi);
    p.y.push_back(yi);
    p.angle.push_back(0.0);
    p.vx.push_back(vx ? (*vx)[row] : 0.0);
    p.vy.push_back(vy ? (*vy)[row] : 0.0);
    p.omega.push_back(wz ? (*wz)[row] : 0.0);
    p.a.push_back(a);
    p.b.push_back(b);
    p.mass.push_back(mass);
    p.inertia.push_back(mass * (a * a + b * b) / 4.0);
    p.fx.push_back(0);
    p.fy.push_back(0);
    p.torque.push_back(0);
  }
  auto particle = [&](const DumpFrame& f, double lammps_id, std::size_t row) {
    const auto it = index.find(lammps_id);
    if (it == index.end())
      throw std::runtime_error(f.path + ": row " + std::to_string(row + 1) + " names atom id " + format_double(lammps_id) +
                               ", which is not in " + args.atoms);
    return it->second;
  };

  // Pair forces: normal + tangential on patom1. The centre distance checks that the rows of
  // property/local and pair/local belong to the same pairs.
  const DumpFrame pairs = read_dump(args.pairs, "ENTRIES");
  std::vector<md::ImportedPairForce> pair_forces;
  {
    const auto &i1 = pairs.column(lammps::pair_id1), &i2 = pairs.column(lammps::pair_id2),
               &dist = pairs.column(lammps::pair_dist), &fnx = pairs.column(lammps::pair_fnx),
               &fny = pairs.column(lammps::pair_fny), &ftx = pairs.column(lammps::pair_ftx),
               &fty = pairs.column(lammps::pair_fty);
    for (std::size_t k = 0; k < pairs.rows(); ++k) {
      const std::size_t i = particle(pairs, i1[k], k), j = particle(pairs, i2[k], k);
      const double d = std::hypot(p.x[i] - p.x[j], p.y[i] - p.y[j]);
      if (!(std::fabs(d - dist[k]) <= 1e-9 * (1 + dist[k])))
        throw std::runtime_error(fmt::format("{}: row {}: centre distance {} of atoms {} and {} differs from their "
                                             "positions in {} ({}): the id and force columns do not belong together",
                                             args.pairs, k + 1, format_double(dist[k]), i1[k], i2[k], args.atoms,
                                             format_double(d)));
      pair_forces.push_back({i, j, {fnx[k] + ftx[k], fny[k] + fty[k]}});
    }
  }

  // Wall forces: per atom, the side walls (left or right by the atom's side) and the floor.
  const DumpFrame walls = args.walls.empty() ? atoms : read_dump(args.walls, "ATOMS");
  std::vector<md::ImportedWallForce> wall_forces;
  {
    const auto &wid = walls.column("id"), &sf = walls.column(lammps::side_flag), &sx = walls.column(lammps::side_fx),
               &sy = walls.column(lammps::side_fy), &ff = walls.column(lammps::floor_flag),
               &fx = walls.column(lammps::floor_fx), &fy = walls.column(lammps::floor_fy);
    for (std::size_t k = 0; k < walls.rows(); ++k) {
      const std::size_t i = particle(walls, wid[k], k);
      if (sf[k] != 0)
        wall_forces.push_back({i, p.x[i] < 0 ? md::silo_left_wall : md::silo_right_wall, {sx[k], sy[k]}});
      if (ff[k] != 0) wall_forces.push_back({i, md::silo_floor, {fx[k], fy[k]}});
    }
  }

  const std::string text = scene_text(args, n, r, mass);
  const Scene scene = parse_scene(text, "import-lammps scene", "lammps-import");
  md::Options engine = scene.engine;
  engine.time_step = scene.fill.relax_time_step;
  const md::ImportedState imported = md::state_from_contact_forces(
      md::ShapeKind::disk, p, scene.material, engine, md::silo_walls(R), pair_forces, wall_forces);
  const md::ContactImportReport& rep = imported.report;
  const double mg = mass * args.gravity;
  if (rep.dropped_force > args.tolerance * mg || rep.max_force_error > args.tolerance * mg)
    throw std::runtime_error(fmt::format(
        "the engine does not reproduce LAMMPS' contact forces within --tolerance {} m g: {} LAMMPS contacts not found "
        "by the engine (largest force {:.3e} N), largest force difference {:.3e} N (normal {:.3e} N); check --width, "
        "--x-left, --floor and the material options against the LAMMPS deck",
        args.tolerance, rep.imported_only, rep.dropped_force, rep.max_force_error, rep.max_normal_error));

  silo::FillingRecord rec;
  rec.state = imported.state;
  rec.state.steps = atoms.timestep;
  rec.scene_text = text;
  rec.fill = scene.fill;
  rec.material = scene.material;
  rec.provenance.program_version = std::string("janssen ") + JANSSEN_VERSION;
  rec.provenance.command_line = args.command_line;
  rec.provenance.seed = scene.fill.seed;
  // Progress: a done filling; the relaxation thresholds judged on the imported state.
  const md::System sys = silo::system_at_state(rec, scene.engine);
  double fsum = 0, fmax = 0, kmax = 0;
  const md::Particles& q = rec.state.particles;
  for (std::size_t i = 0; i < n; ++i) {
    const double f = std::hypot(q.fx[i], q.fy[i]) / mg;
    fsum += f;
    fmax = std::max(fmax, f);
    kmax = std::max(kmax, 0.5 * q.mass[i] * (q.vx[i] * q.vx[i] + q.vy[i] * q.vy[i]) + 0.5 * q.inertia[i] * q.omega[i] * q.omega[i]);
  }
  silo::FillProgress& prog = rec.progress;
  prog.phase = silo::FillPhase::done;
  prog.dropped = n;
  prog.steps = atoms.timestep;
  prog.kinetic_energy = sys.kinetic_energy();
  prog.max_particle_kinetic_energy = kmax;
  prog.max_force_ratio = fmax;
  prog.mean_force_ratio = fsum / double(n);
  prog.relaxed = prog.mean_force_ratio < rec.fill.relax_force_ratio &&
                 prog.kinetic_energy / double(n) < rec.fill.relax_ke_per_particle;
  silo::validate_filling(rec, args.out);
  const silo::Measurement m = silo::measure(silo::make_snapshot(sys), scene.measure);
  silo::write_filling(args.out, rec);
  std::cout << fmt::format(
      "janssen import-lammps: {} disks (r = {:.6g} m, m = {:.6g} kg), 2R = {:.6g} m; {} pair and {} wall contacts matched, {} "
      "found by the engine only, {} LAMMPS only\n  largest contact force difference {:.2e} N ({:.2e} m g); mean "
      "|F_i| = {:.2e} m g, KE {:.2e} J; walls carry {:.4f} W, floor {:.4f} W, balance residual {:.2e} W -> {}\n",
      n, r, mass, args.width, rep.matched_pairs, rep.matched_walls,
      rep.engine_only, rep.imported_only, rep.max_force_error, rep.max_force_error / mg, prog.mean_force_ratio,
      prog.kinetic_energy, (m.wall_shear_left + m.wall_shear_right) / m.total_weight, m.floor_load / m.total_weight,
      m.balance_relative, args.out);
}

}  // namespace

void register_import_lammps(CLI::App& app) {
  auto args = std::make_shared<ImportArgs>();
  CLI::App* cmd = app.add_subcommand("import-lammps", "turn a settled LAMMPS disk silo (dump custom + dump local) into a filling.h5");
  cmd->add_option("--atoms", args->atoms, "dump custom: id x y radius mass [vx vy omegaz] (and the wall columns f_side[1..3] f_floor[1..3])")
      ->required()->check(check_option::existing_file());
  cmd->add_option("--pairs", args->pairs, "dump local: c_pairid[1..2] c_pairforce[1..5] (property/local patom1 patom2; pair/local dist fx fy p1 p2)")
      ->required()->check(check_option::existing_file());
  cmd->add_option("--walls", args->walls, "dump custom with id and the wall columns, when they are not in --atoms")->check(check_option::existing_file());
  cmd->add_option("--width", args->width, "silo width 2R [m]")->required();
  cmd->add_option("--x-left", args->x_left, "x of the left wall in the dump [m] (default -width/2)");
  cmd->add_option("--floor", args->floor, "y of the floor in the dump [m]")->capture_default_str();
  cmd->add_option("--stiffness", args->stiffness, "k [N/m] of the deck")->capture_default_str();
  cmd->add_option("--damping", args->damping, "nu [kg/s] of the deck (gamma_n m_eff)")->capture_default_str();
  cmd->add_option("--tangential-ratio", args->tangential_ratio, "alpha = kt / k of the deck")->capture_default_str();
  cmd->add_option("--friction", args->friction, "mu of the deck")->capture_default_str();
  cmd->add_option("--wall-tangential-damping", args->wall_damping, "wall gamma_t m [kg/s] of the deck")->capture_default_str();
  cmd->add_option("--gravity", args->gravity, "g [m/s^2] of the deck")->capture_default_str();
  cmd->add_option("--tolerance", args->tolerance, "largest contact force difference accepted, in units of m g")->capture_default_str();
  cmd->add_option("--out", args->out, "output filling.h5")->required();
  cmd->add_flag("--force", args->force, "overwrite an existing output");
  cmd->callback([args, cmd] {
    args->command_line = "janssen import-lammps --atoms " + args->atoms + " --pairs " + args->pairs +
                         (args->walls.empty() ? "" : " --walls " + args->walls) + " --width " + format_double(args->width) +
                         " --out " + args->out;
    (void)cmd;
    run_import(*args);
  });
}

}  // namespace janssen::cli
