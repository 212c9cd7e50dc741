// `janssen export filling.h5 --format vtk|xyz|lammps-dump --out PATH [--pairs PATH] [--force]`
// Writes a filling for viewers and other DEM tools (docs/cli.md, "janssen export"):
//   vtk          ParaView XML PolyData (.vtp): particles as vertices with point data a, b, angle,
//                major_axis, velocity, omega, id; the contact force network as lines (pair: centre to
//                centre; wall: centre to contact point) with cell data normal_force, tangential_force,
//                force; the silo outline as three lines.
//   xyz          extended XYZ (OVITO): species, pos, aspherical_shape (a, b, b), orientation (the
//                quaternion x y z w of a rotation by angle about z), velo, omega, id.
//   lammps-dump  a LAMMPS `dump custom` text frame (id type x y z vx vy vz radius mass omegaz, shapex
//                shapey shapez diameters, quatw quati quatj quatk, and the wall contacts per particle
//                in the columns `janssen import-lammps` reads); --pairs also writes the pair forces as
//                a `dump local` frame (ids, centre distance, normal and tangential force on the first).
// Forces are those `janssen measure` uses: the engine's contact forces at the stored state.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <memory>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "cli_common.hpp"
#include "commands.hpp"
#include "janssen/silo/silo_fill.hpp"
#include "janssen/silo/state_io.hpp"
#include "janssen/md/walls.hpp"
#include "lammps_columns.hpp"
#include "scene.hpp"

namespace janssen::cli {

namespace {

struct ExportArgs {
  std::string filling, format, out, pairs;
  bool force = false;
};

struct Loaded {
  silo::FillingRecord rec;
  std::vector<md::Contact> contacts;
  double top = 0;  // highest particle point [m]
};

Loaded load(const std::string& path) {
  Loaded L;
  L.rec = silo::read_filling(path);
  silo::validate_filling(L.rec, path);
  const Scene scene = parse_scene(L.rec.scene_text, path + ":/scene", "stored");
  const md::System sys = silo::system_at_state(L.rec, scene.engine);
  L.contacts = sys.contacts();
  const md::Particles& p = L.rec.state.particles;
  for (std::size_t i = 0; i < p.size(); ++i)
    L.top = std::max(L.top, p.y[i] + silo::ellipse_half_height(p.a[i], p.b[i], p.angle[i]));
  return L;
}

std::string g(double v) { return format_double(v); }

// Over 80 lines: the .vtp XML with its point and cell arrays in file order (ParaView's PolyData layout).
void write_vtk(std::ostream& os, const Loaded& L) {
  const md::Particles& p = L.rec.state.particles;
  const std::size_t n = p.size();
  const double R = L.rec.fill.half_width;
  // Points: particle centres, then wall contact points, then the silo outline (4 corners).
  std::vector<std::array<double, 2>> extra;
  std::vector<std::array<std::size_t, 2>> lines;
  std::vector<double> fn, ft;
  std::vector<std::array<double, 2>> force;
  std::vector<std::uint8_t> kind;  // cell kind: 0 particle, 1 pair contact, 2 wall contact, 3 silo outline
  for (const md::Contact& c : L.contacts) {
    if (c.kind == md::ContactKind::particle_particle) {
      lines.push_back({c.i, c.j});
      kind.push_back(1);
    } else {
      lines.push_back({c.i, n + extra.size()});
      extra.push_back({c.cx, c.cy});
      kind.push_back(2);
    }
    fn.push_back(c.normal_force);
    ft.push_back(c.tangential_force);
    force.push_back({c.fx, c.fy});
  }
  const double H = std::max(L.top, 2 * R);
  const std::size_t corner = n + extra.size();
  extra.push_back({-R, H});
  extra.push_back({-R, 0.0});
  extra.push_back({R, 0.0});
  extra.push_back({R, H});
  for (std::size_t k = 0; k < 3; ++k) {
    lines.push_back({corner + k, corner + k + 1});
    kind.push_back(3);
    fn.push_back(0);
    ft.push_back(0);
    force.push_back({0, 0});
  }
  const std::size_t np = n + extra.size();
  auto point_array = [&](const char* name, auto&& value) {
    os << "        <DataArray type=\"Float64\" Name=\"" << name << "\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < np; ++i) os << "          " << g(i < n ? value(i) : 0.0) << "\n";
    os << "        </DataArray>\n";
  };
  auto vector_array = [&](const char* name, auto&& vx, auto&& vy) {
    os << "        <DataArray type=\"Float64\" Name=\"" << name << "\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < np; ++i)
      os << "          " << g(i < n ? vx(i) : 0.0) << ' ' << g(i < n ? vy(i) : 0.0) << " 0\n";
    os << "        </DataArray>\n";
  };
  os << "<?xml version=\"1.0\"?>\n"
     << "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
     << "  <PolyData>\n"
     << "    <FieldData>\n"
     << "      <DataArray type=\"Float64\" Name=\"TIME\" NumberOfTuples=\"1\" format=\"ascii\">" << g(L.rec.state.time)
     << "</DataArray>\n"
     << "      <DataArray type=\"Float64\" Name=\"half_width\" NumberOfTuples=\"1\" format=\"ascii\">" << g(R)
     << "</DataArray>\n"
     << "    </FieldData>\n"
     << "    <Piece NumberOfPoints=\"" << np << "\" NumberOfVerts=\"" << n << "\" NumberOfLines=\"" << lines.size()
     << "\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n"
     << "      <Points>\n        <DataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) os << "          " << g(p.x[i]) << ' ' << g(p.y[i]) << " 0\n";
  for (const auto& e : extra) os << "          " << g(e[0]) << ' ' << g(e[1]) << " 0\n";
  os << "        </DataArray>\n      </Points>\n      <PointData Scalars=\"a\" Vectors=\"major_axis\">\n";
  point_array("a", [&](std::size_t i) { return p.a[i]; });
  point_array("b", [&](std::size_t i) { return p.b[i]; });
  point_array("angle", [&](std::size_t i) { return p.angle[i]; });
  vector_array("major_axis", [&](std::size_t i) { return p.a[i] * std::cos(p.angle[i]); },
               [&](std::size_t i) { return p.a[i] * std::sin(p.angle[i]); });
  vector_array("velocity", [&](std::size_t i) { return p.vx[i]; }, [&](std::size_t i) { return p.vy[i]; });
  point_array("omega", [&](std::size_t i) { return p.omega[i]; });
  os << "        <DataArray type=\"Int64\" Name=\"id\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < np; ++i) os << "          " << (i < n ? std::int64_t(i + 1) : std::int64_t(0)) << "\n";
  os << "        </DataArray>\n      </PointData>\n      <CellData Scalars=\"normal_force\">\n";
  // Cells in VTK order: the n vertices first, then the lines.
  auto cell_array = [&](const char* name, const std::vector<double>& v) {
    os << "        <DataArray type=\"Float64\" Name=\"" << name << "\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i) os << "          0\n";
    for (double x : v) os << "          " << g(x) << "\n";
    os << "        </DataArray>\n";
  };
  cell_array("normal_force", fn);
  cell_array("tangential_force", ft);
  os << "        <DataArray type=\"Float64\" Name=\"force\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) os << "          0 0 0\n";
  for (const auto& f : force) os << "          " << g(f[0]) << ' ' << g(f[1]) << " 0\n";
  os << "        </DataArray>\n        <DataArray type=\"UInt8\" Name=\"kind\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) os << "          0\n";
  for (auto k : kind) os << "          " << int(k) << "\n";
  os << "        </DataArray>\n      </CellData>\n";
  os << "      <Verts>\n        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) os << "          " << i << "\n";
  os << "        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) os << "          " << i + 1 << "\n";
  os << "        </DataArray>\n      </Verts>\n";
  os << "      <Lines>\n        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (const auto& l : lines) os << "          " << l[0] << ' ' << l[1] << "\n";
  os << "        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t k = 0; k < lines.size(); ++k) os << "          " << 2 * (k + 1) << "\n";
  os << "        </DataArray>\n      </Lines>\n    </Piece>\n  </PolyData>\n</VTKFile>\n";
}

void write_xyz(std::ostream& os, const Loaded& L) {
  const md::Particles& p = L.rec.state.particles;
  const double R = L.rec.fill.half_width, H = std::max(L.top, 2 * R), bmax = p.size() ? p.b[0] : 0.0;
  const bool disks = L.rec.state.shape == md::ShapeKind::disk;
  os << p.size() << "\n";
  os << "Lattice=\"" << g(2 * R) << " 0 0 0 " << g(H) << " 0 0 0 " << g(2 * bmax) << "\" Origin=\"" << g(-R) << " 0 "
     << g(-bmax) << "\" pbc=\"F F F\" Time=" << g(L.rec.state.time)
     << " Properties=species:S:1:pos:R:3:aspherical_shape:R:3:orientation:R:4:velo:R:3:omega:R:1:id:I:1\n";
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double h = 0.5 * p.angle[i];
    os << (disks ? "D" : "E") << ' ' << g(p.x[i]) << ' ' << g(p.y[i]) << " 0 " << g(p.a[i]) << ' ' << g(p.b[i]) << ' '
       << g(p.b[i]) << " 0 0 " << g(std::sin(h)) << ' ' << g(std::cos(h)) << ' ' << g(p.vx[i]) << ' ' << g(p.vy[i])
       << " 0 " << g(p.omega[i]) << ' ' << i + 1 << "\n";
  }
}

void write_lammps_dump(std::ostream& os, const Loaded& L) {
  const md::Particles& p = L.rec.state.particles;
  const std::size_t n = p.size();
  const double R = L.rec.fill.half_width, H = std::max(L.top, 2 * R), bmax = n ? p.b[0] : 0.0;
  // Wall contacts per particle as fix wall/gran ... contacts gives them: flag, force on the particle;
  // side walls (left or right: a particle never touches both) and floor.
  std::vector<std::array<double, 6>> wall(n, {0, 0, 0, 0, 0, 0});
  for (const md::Contact& c : L.contacts) {
    if (c.kind != md::ContactKind::particle_wall) continue;
    const std::size_t col = c.j == md::silo_floor ? 3 : 0;
    wall[c.i][col] = 1;
    wall[c.i][col + 1] += c.fx;
    wall[c.i][col + 2] += c.fy;
  }
  os << "ITEM: TIMESTEP\n" << L.rec.state.steps << "\nITEM: NUMBER OF ATOMS\n" << n << "\nITEM: BOX BOUNDS ff ff pp\n"
     << g(-R) << ' ' << g(R) << "\n0 " << g(H) << "\n" << g(-bmax) << ' ' << g(bmax) << "\n";
  os << "ITEM: ATOMS id type x y z vx vy vz radius mass omegaz shapex shapey shapez quatw quati quatj quatk "
     << lammps::side_flag << ' ' << lammps::side_fx << ' ' << lammps::side_fy << ' ' << lammps::floor_flag << ' '
     << lammps::floor_fx << ' ' << lammps::floor_fy << "\n";
  for (std::size_t i = 0; i < n; ++i) {
    const double h = 0.5 * p.angle[i];
    os << i + 1 << " 1 " << g(p.x[i]) << ' ' << g(p.y[i]) << " 0 " << g(p.vx[i]) << ' ' << g(p.vy[i]) << " 0 "
       << g(p.a[i]) << ' ' << g(p.mass[i]) << ' ' << g(p.omega[i]) << ' ' << g(2 * p.a[i]) << ' ' << g(2 * p.b[i]) << ' '
       << g(2 * p.b[i]) << ' ' << g(std::cos(h)) << " 0 0 " << g(std::sin(h));
    for (double w : wall[i]) os << ' ' << g(w);
    os << "\n";
  }
}

void write_lammps_pairs(std::ostream& os, const Loaded& L) {
  const md::Particles& p = L.rec.state.particles;
  std::size_t count = 0;
  for (const md::Contact& c : L.contacts) count += c.kind == md::ContactKind::particle_particle;
  os << "ITEM: TIMESTEP\n" << L.rec.state.steps << "\nITEM: NUMBER OF ENTRIES\n" << count
     << "\nITEM: BOX BOUNDS ff ff pp\n"
     << g(-L.rec.fill.half_width) << ' ' << g(L.rec.fill.half_width) << "\n0 " << g(std::max(L.top, 1e-300))
     << "\n-1 1\nITEM: ENTRIES " << lammps::pair_id1 << ' ' << lammps::pair_id2 << ' ' << lammps::pair_dist << ' '
     << lammps::pair_fnx << ' ' << lammps::pair_fny << ' ' << lammps::pair_ftx << ' ' << lammps::pair_fty << "\n";
  // Force on i = -Fn n + Ft t, t = (-ny, nx): the normal and tangential parts.
  for (const md::Contact& c : L.contacts) {
    if (c.kind != md::ContactKind::particle_particle) continue;
    const double d = std::hypot(p.x[c.i] - p.x[c.j], p.y[c.i] - p.y[c.j]);
    os << c.i + 1 << ' ' << c.j + 1 << ' ' << g(d) << ' ' << g(-c.normal_force * c.nx) << ' '
       << g(-c.normal_force * c.ny) << ' ' << g(-c.tangential_force * c.ny) << ' ' << g(c.tangential_force * c.nx)
       << "\n";
  }
}

void run_export(const ExportArgs& args) {
  namespace fs = std::filesystem;
  if (args.format != "vtk" && args.format != "xyz" && args.format != "lammps-dump")
    throw std::runtime_error("--format " + args.format + " is not known: expected vtk, xyz or lammps-dump");
  if (!args.pairs.empty() && args.format != "lammps-dump")
    throw std::runtime_error("--pairs " + args.pairs + " is only written with --format lammps-dump");
  std::error_code ec;
  if (!args.force)
    for (const auto& p : {args.out, args.pairs})
      if (!p.empty() && fs::exists(p, ec)) throw std::runtime_error("output file " + p + " exists; pass --force to overwrite it");
  require_writable_folder(args.out);
  if (!args.pairs.empty()) require_writable_folder(args.pairs);
  const Loaded L = load(args.filling);
  write_file_atomically(args.out, true, [&](std::ostream& os) {
    if (args.format == "vtk") write_vtk(os, L);
    else if (args.format == "xyz") write_xyz(os, L);
    else write_lammps_dump(os, L);
  });
  if (!args.pairs.empty()) try {
      write_file_atomically(args.pairs, true, [&](std::ostream& os) { write_lammps_pairs(os, L); });
    } catch (...) {  // both files or neither
      fs::remove(args.out, ec);
      throw;
    }
  std::size_t pairs = 0;
  for (const md::Contact& c : L.contacts) pairs += c.kind == md::ContactKind::particle_particle;
  std::cout << fmt::format("janssen export: {} particles, {} pair and {} wall contacts -> {} ({}){}\n",
                           L.rec.state.particles.size(), pairs, L.contacts.size() - pairs, args.out, args.format,
                           args.pairs.empty() ? "" : ", pairs -> " + args.pairs);
}

}  // namespace

void register_export(CLI::App& app) {
  auto args = std::make_shared<ExportArgs>();
  CLI::App* cmd = app.add_subcommand("export", "write a filling.h5 for ParaView (vtk), OVITO (xyz) or LAMMPS tools (lammps-dump)");
  cmd->add_option("filling", args->filling, "a filling.h5 (janssen fill or import-lammps)")->required()->check(check_option::existing_file());
  cmd->add_option("--format", args->format, "vtk (.vtp XML PolyData), xyz (extended XYZ) or lammps-dump (dump custom)")
      ->required();
  cmd->add_option("--out", args->out, "output file")->required();
  cmd->add_option("--pairs", args->pairs, "lammps-dump only: also write the pair forces as a dump local file");
  cmd->add_flag("--force", args->force, "overwrite existing outputs");
  cmd->callback([args] { run_export(*args); });
}

}  // namespace janssen::cli
