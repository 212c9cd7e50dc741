#include "janssen/silo/state_io.hpp"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <stdexcept>
#include <type_traits>
#include <vector>


#include "h5.hpp"
#include "stress_field_io.hpp"
#include "janssen/md/particles.hpp"

namespace janssen::silo {

namespace {

constexpr std::int64_t format_version = 1;

std::string now_utc() {
  std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

void write_provenance(h5::File& f, const Provenance& p) {
  f.attr("/", "program_version", p.program_version);
  f.attr("/", "created_utc", p.created_utc.empty() ? now_utc() : p.created_utc);
  f.attr("/", "command_line", p.command_line);
  f.attr("/", "seed", std::int64_t(p.seed));
  f.attr("/", "threads", std::int64_t(p.threads));
  f.attr("/", "wall_time_seconds", p.wall_time_seconds);
}

Provenance read_provenance(const h5::File& f) {
  Provenance p;
  p.program_version = f.attr_string("/", "program_version");
  p.created_utc = f.attr_string("/", "created_utc");
  p.command_line = f.attr_string("/", "command_line");
  p.seed = std::uint64_t(f.attr_int("/", "seed"));
  p.threads = int(f.attr_int("/", "threads"));
  p.wall_time_seconds = f.attr_double("/", "wall_time_seconds");
  return p;
}

void check_format(const h5::File& f, const char* expected) {
  if (!f.has_attr("/", "format") || f.attr_string("/", "format") != expected)
    throw std::runtime_error(f.path() + ": not a " + std::string(expected) + " file (root attribute format)");
  const std::int64_t v = f.attr_int("/", "format_version");
  if (v != format_version)
    throw std::runtime_error(f.path() + ": format_version " + std::to_string(v) + " is not supported (expected " +
                             std::to_string(format_version) + ")");
}

const char* trigger_name(DropTrigger t) {
  switch (t) {
    case DropTrigger::mean_kinetic_energy: return "mean_kinetic_energy";
    case DropTrigger::max_kinetic_energy: return "max_kinetic_energy";
    case DropTrigger::last_particle_at_rest: return "last_particle_at_rest";
  }
  return "?";
}
const char* phase_name(FillPhase p) {
  switch (p) {
    case FillPhase::dropping: return "dropping";
    case FillPhase::relaxing: return "relaxing";
    case FillPhase::done: return "done";
  }
  return "?";
}

// The particle arrays, in the order of Particles.
struct Column {
  const char* name;
  std::vector<double> md::Particles::*member;
};
const Column particle_columns[] = {
    {"x", &md::Particles::x},       {"y", &md::Particles::y},       {"angle", &md::Particles::angle},
    {"vx", &md::Particles::vx},     {"vy", &md::Particles::vy},     {"omega", &md::Particles::omega},
    {"a", &md::Particles::a},       {"b", &md::Particles::b},       {"mass", &md::Particles::mass},
    {"inertia", &md::Particles::inertia}, {"fx", &md::Particles::fx}, {"fy", &md::Particles::fy},
    {"torque", &md::Particles::torque}};

// Fill options and material as attributes: (name, member) tables keep writer and reader in step.
struct DoubleField {
  const char* name;
  double SiloFillOptions::*member;
};
const DoubleField fill_doubles[] = {
    {"half_width", &SiloFillOptions::half_width},
    {"aspect", &SiloFillOptions::aspect},
    {"ab_product", &SiloFillOptions::ab_product},
    {"release_gap", &SiloFillOptions::release_gap},
    {"release_jitter", &SiloFillOptions::release_jitter},
    {"release_speed", &SiloFillOptions::release_speed},
    {"release_spin", &SiloFillOptions::release_spin},
    {"ke_per_particle", &SiloFillOptions::ke_per_particle},
    {"ke_max", &SiloFillOptions::ke_max},
    {"check_interval", &SiloFillOptions::check_interval},
    {"min_drop_interval", &SiloFillOptions::min_drop_interval},
    {"max_drop_interval", &SiloFillOptions::max_drop_interval},
    {"fill_time_step", &SiloFillOptions::fill_time_step},
    {"relax_time_step", &SiloFillOptions::relax_time_step},
    {"relax_ke_per_particle", &SiloFillOptions::relax_ke_per_particle},
    {"relax_ke_max", &SiloFillOptions::relax_ke_max},
    {"relax_force_ratio", &SiloFillOptions::relax_force_ratio},
    {"relax_min_time", &SiloFillOptions::relax_min_time},
    {"relax_max_time", &SiloFillOptions::relax_max_time}};
struct MaterialField {
  const char* name;
  double md::Material::*member;
};
const MaterialField material_fields[] = {{"normal_stiffness", &md::Material::normal_stiffness},
                                         {"normal_damping", &md::Material::normal_damping},
                                         {"tangential_ratio", &md::Material::tangential_ratio},
                                         {"friction", &md::Material::friction},
                                         {"wall_tangential_damping", &md::Material::wall_tangential_damping},
                                         {"mass", &md::Material::mass},
                                         {"gravity", &md::Material::gravity}};

// Vectors of records stored as one dataset per field: (dataset name, member) tables keep writer and
// reader in step. Stored element type of a member: enums as their underlying type, std::size_t as
// int64, others as they are.
template <class M, bool = std::is_enum_v<M>>
struct Stored {
  using type = std::conditional_t<std::is_same_v<M, std::size_t>, std::int64_t, M>;
};
template <class M>
struct Stored<M, true> {
  using type = std::underlying_type_t<M>;
};
template <class M>
using stored_t = typename Stored<M>::type;
template <class R, class M>
struct RecordField {
  const char* name;
  M R::*member;
};

template <class R, class M>
void write_field(h5::File& f, const std::string& group, const std::vector<R>& rows, const RecordField<R, M>& field) {
  std::vector<stored_t<M>> v(rows.size());
  for (std::size_t k = 0; k < rows.size(); ++k) v[k] = static_cast<stored_t<M>>(rows[k].*(field.member));
  f.write(group + field.name, v);
}

template <class T>
std::vector<T> read_dataset(const h5::File& f, const std::string& name) {
  if constexpr (std::is_same_v<T, double>) return f.read_doubles(name);
  else if constexpr (std::is_same_v<T, std::uint32_t>) return f.read_u32(name);
  else if constexpr (std::is_same_v<T, std::uint8_t>) return f.read_u8(name);
  else return f.read_i64(name);
}

// Reads fields of `group` into rows[k].*member. rows takes the length of the first dataset read
// unless sized before (e.g. from a count attribute); a dataset of another length leaves rows as
// they are and sets mismatch, for the caller to report once all datasets are read.
template <class R>
struct FieldReader {
  const h5::File& f;
  std::string group;
  std::vector<R>& rows;
  bool sized;
  bool mismatch = false;

  template <class M>
  void operator()(const RecordField<R, M>& field) {
    const auto v = read_dataset<stored_t<M>>(f, group + field.name);
    if (!sized) rows.resize(v.size()), sized = true;
    if (v.size() != rows.size()) {
      mismatch = true;
      return;
    }
    for (std::size_t k = 0; k < rows.size(); ++k) rows[k].*(field.member) = static_cast<M>(v[k]);
  }
};

// Contact records in /state/contacts, in file order (kind, i, j, then the doubles).
const RecordField<md::ContactHistory, md::ContactKind> contact_kind = {"kind", &md::ContactHistory::kind};
const RecordField<md::ContactHistory, std::uint32_t> contact_indices[] = {{"i", &md::ContactHistory::i},
                                                                      {"j", &md::ContactHistory::j}};
const RecordField<md::ContactHistory, double> contact_doubles[] = {
    {"tangential_displacement", &md::ContactHistory::tangential_displacement}, {"lambda", &md::ContactHistory::lambda}};
// Profiles: /sections, /love_weber (the doubles, then particles), /dimensionless/sections.
const RecordField<Section, double> section_fields[] = {
    {"height", &Section::height}, {"depth", &Section::depth}, {"sigma_v", &Section::sigma_v}};
const RecordField<LoveWeberSlab, double> slab_doubles[] = {{"y_lo", &LoveWeberSlab::y_lo},
                                                           {"y_hi", &LoveWeberSlab::y_hi},
                                                           {"depth_mid", &LoveWeberSlab::depth_mid},
                                                           {"sigma_cut_mean", &LoveWeberSlab::sigma_cut_mean},
                                                           {"sigma_love_weber", &LoveWeberSlab::sigma_love_weber}};
const RecordField<LoveWeberSlab, std::size_t> slab_particles = {"particles", &LoveWeberSlab::particles};
const RecordField<DimensionlessSection, double> dimensionless_section_fields[] = {{"x", &DimensionlessSection::x},
                                                                                 {"S", &DimensionlessSection::S}};

}  // namespace

void write_filling(const std::string& path, const FillingRecord& r) {
  h5::write_atomically(path, [&](h5::File& f) {
    f.attr("/", "format", std::string("janssen-filling"));
    f.attr("/", "format_version", format_version);
    write_provenance(f, r.provenance);
    f.write_string("/scene", r.scene_text);

    f.create_group("/parameters/fill");
    for (const auto& d : fill_doubles) f.attr("/parameters/fill", d.name, r.fill.*(d.member));
    f.attr("/parameters/fill", "particles", std::int64_t(r.fill.particles));
    f.attr("/parameters/fill", "seed", std::int64_t(r.fill.seed));
    f.attr("/parameters/fill", "relax_quiet_checks", std::int64_t(r.fill.relax_quiet_checks));
    f.attr("/parameters/fill", "threads", std::int64_t(r.fill.threads));
    f.attr("/parameters/fill", "trigger", std::string(trigger_name(r.fill.trigger)));
    f.attr("/parameters/fill", "random_orientation", std::int64_t(r.fill.random_orientation));
    f.attr("/parameters/fill", "allow_unstable_time_step", std::int64_t(r.fill.allow_unstable_time_step));
    f.attr("/parameters/fill", "keep_velocities_at_restart", std::int64_t(r.fill.keep_velocities_at_restart));
    f.attr("/parameters/fill", "relax_quench", std::int64_t(r.fill.relax_quench));
    f.attr("/parameters/fill", "sleep", std::int64_t(r.fill.sleep));
    f.attr("/parameters/fill", "sleep_depth", r.fill.sleep_depth);
    f.attr("/parameters/fill", "sleep_ke", r.fill.sleep_ke);
    f.attr("/parameters/fill", "sleep_force_ratio", r.fill.sleep_force_ratio);
    f.attr("/parameters/fill", "release_mode", std::string(r.fill.release_mode == ReleaseMode::rain ? "rain" : "point"));
    f.attr("/parameters/fill", "release_span", r.fill.release_span);
    f.create_group("/parameters/material");
    for (const auto& m : material_fields) f.attr("/parameters/material", m.name, r.material.*(m.member));

    const md::State& s = r.state;
    f.create_group("/state/particles");
    f.attr("/state", "shape", std::string(s.shape == md::ShapeKind::disk ? "disk" : "ellipse"));
    f.attr("/state", "time", s.time);
    f.attr("/state", "steps", std::int64_t(s.steps));
    f.attr("/state/particles", "count", std::int64_t(s.particles.size()));
    for (const auto& c : particle_columns) f.write("/state/particles/" + std::string(c.name), s.particles.*(c.member));
    std::vector<std::uint8_t> sleeping = s.sleeping;
    sleeping.resize(s.particles.size(), 0);  // empty State::sleeping: all awake
    f.write("/state/particles/sleeping", sleeping);

    f.create_group("/state/contacts");
    f.attr("/state/contacts", "count", std::int64_t(s.contacts.size()));
    write_field(f, "/state/contacts/", s.contacts, contact_kind);
    for (const auto& c : contact_indices) write_field(f, "/state/contacts/", s.contacts, c);
    for (const auto& c : contact_doubles) write_field(f, "/state/contacts/", s.contacts, c);

    const FillProgress& p = r.progress;
    f.create_group("/progress");
    f.attr("/progress", "phase", std::string(phase_name(p.phase)));
    f.attr("/progress", "dropped", std::int64_t(p.dropped));
    f.attr("/progress", "timeouts", std::int64_t(p.timeouts));
    f.attr("/progress", "steps", std::int64_t(p.steps));
    f.attr("/progress", "time", p.time);
    f.attr("/progress", "last_drop_time", p.last_drop_time);
    f.attr("/progress", "relax_start_time", p.relax_start_time);
    f.attr("/progress", "kinetic_energy", p.kinetic_energy);
    f.attr("/progress", "max_particle_kinetic_energy", p.max_particle_kinetic_energy);
    f.attr("/progress", "relaxed", std::int64_t(p.relaxed));
    f.attr("/progress", "max_force_ratio", p.max_force_ratio);
    f.attr("/progress", "mean_force_ratio", p.mean_force_ratio);
    f.attr("/progress", "quiet_checks", std::int64_t(p.quiet_checks));
    f.attr("/progress", "quenches", std::int64_t(p.quenches));
    f.attr("/progress", "sleeping", std::int64_t(p.sleeping));
    f.attr("/progress", "slept", std::int64_t(p.slept));
  });
}

void validate_filling(const FillingRecord& r, const std::string& path) {
  try {
    r.fill.validate();
    r.material.validate();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(path + ": /parameters: " + e.what());
  }
  const md::Particles& q = r.state.particles;
  for (const auto& c : particle_columns)
    for (std::size_t i = 0; i < (q.*(c.member)).size(); ++i) {
      const double v = (q.*(c.member))[i];
      const bool positive = c.member == &md::Particles::a || c.member == &md::Particles::b || c.member == &md::Particles::mass ||
                            c.member == &md::Particles::inertia;
      if (!std::isfinite(v) || (positive && !(v > 0)))
        throw std::runtime_error(path + ": /state/particles/" + c.name + "[" + std::to_string(i) + "] = " +
                                 std::to_string(v) + (positive ? " is not finite and > 0" : " is not finite"));
    }
  // Every particle of a filling has the semi-axes of its fill options and the material's mass.
  const auto [a, b] = md::semi_axes_for_aspect(r.fill.aspect, r.fill.ab_product);
  for (std::size_t i = 0; i < q.size(); ++i)
    if (q.a[i] != a || q.b[i] != b || q.mass[i] != r.material.mass || q.inertia[i] != q.mass[i] * (a * a + b * b) / 4.0)
      throw std::runtime_error(path + ": /state/particles a, b, mass, inertia [" + std::to_string(i) +
                               "] differ from the fill parameters and material (a = " + std::to_string(a) +
                               ", b = " + std::to_string(b) + ", mass = " + std::to_string(r.material.mass) + ")");
  if (!std::isfinite(r.state.time)) throw std::runtime_error(path + ": /state@time is not finite");
  for (std::size_t k = 0; k < r.state.contacts.size(); ++k) {
    const md::ContactHistory& c = r.state.contacts[k];
    if (!std::isfinite(c.tangential_displacement) || !std::isfinite(c.lambda))
      throw std::runtime_error(path + ": /state/contacts entry " + std::to_string(k) + " is not finite");
  }
}

FillingRecord read_filling(const std::string& path) {
  h5::File f = h5::File::open_read(path);
  check_format(f, "janssen-filling");
  FillingRecord r;
  r.provenance = read_provenance(f);
  r.scene_text = f.read_string("/scene");

  for (const auto& d : fill_doubles) r.fill.*(d.member) = f.attr_double("/parameters/fill", d.name);
  r.fill.particles = std::uint64_t(f.attr_int("/parameters/fill", "particles"));
  r.fill.seed = std::uint64_t(f.attr_int("/parameters/fill", "seed"));
  r.fill.relax_quiet_checks = std::uint64_t(f.attr_int("/parameters/fill", "relax_quiet_checks"));
  r.fill.threads = int(f.attr_int("/parameters/fill", "threads"));
  const std::string trig = f.attr_string("/parameters/fill", "trigger");
  bool found = false;
  for (DropTrigger t : {DropTrigger::mean_kinetic_energy, DropTrigger::max_kinetic_energy,
                        DropTrigger::last_particle_at_rest})
    if (trig == trigger_name(t)) r.fill.trigger = t, found = true;
  if (!found) throw std::runtime_error(path + ": /parameters/fill@trigger = \"" + trig + "\" is not a known trigger");
  r.fill.random_orientation = f.attr_int("/parameters/fill", "random_orientation") != 0;
  r.fill.allow_unstable_time_step = f.attr_int("/parameters/fill", "allow_unstable_time_step") != 0;
  r.fill.keep_velocities_at_restart = f.attr_int("/parameters/fill", "keep_velocities_at_restart") != 0;
  r.fill.relax_quench = f.attr_int("/parameters/fill", "relax_quench") != 0;
  // Sleeping keys were added later: files without them filled with sleeping off (the defaults).
  if (f.has_attr("/parameters/fill", "sleep")) {
    r.fill.sleep = f.attr_int("/parameters/fill", "sleep") != 0;
    r.fill.sleep_depth = f.attr_double("/parameters/fill", "sleep_depth");
    r.fill.sleep_ke = f.attr_double("/parameters/fill", "sleep_ke");
    r.fill.sleep_force_ratio = f.attr_double("/parameters/fill", "sleep_force_ratio");
  }
  // Release mode keys were added later: files without them used the point release.
  if (f.has_attr("/parameters/fill", "release_mode")) {
    const std::string mode = f.attr_string("/parameters/fill", "release_mode");
    if (mode != "point" && mode != "rain")
      throw std::runtime_error(path + ": /parameters/fill@release_mode = \"" + mode + "\" is not point or rain");
    r.fill.release_mode = mode == "rain" ? ReleaseMode::rain : ReleaseMode::point;
    r.fill.release_span = f.attr_double("/parameters/fill", "release_span");
  }
  for (const auto& m : material_fields) r.material.*(m.member) = f.attr_double("/parameters/material", m.name);

  md::State& s = r.state;
  const std::string shape = f.attr_string("/state", "shape");
  if (shape != "disk" && shape != "ellipse")
    throw std::runtime_error(path + ": /state@shape = \"" + shape + "\" is not disk or ellipse");
  s.shape = shape == "disk" ? md::ShapeKind::disk : md::ShapeKind::ellipse;
  s.time = f.attr_double("/state", "time");
  s.steps = std::uint64_t(f.attr_int("/state", "steps"));
  const auto n = std::size_t(f.attr_int("/state/particles", "count"));
  for (const auto& c : particle_columns) {
    s.particles.*(c.member) = f.read_doubles("/state/particles/" + std::string(c.name));
    if ((s.particles.*(c.member)).size() != n)
      throw std::runtime_error(path + ": /state/particles/" + c.name + " has " +
                               std::to_string((s.particles.*(c.member)).size()) + " entries, expected " +
                               std::to_string(n));
  }
  if (f.exists("/state/particles/sleeping")) {  // absent in older files: all awake
    const auto sl = f.read_u8("/state/particles/sleeping");
    if (sl.size() != n)
      throw std::runtime_error(path + ": /state/particles/sleeping has " + std::to_string(sl.size()) +
                               " entries, expected " + std::to_string(n));
    if (std::any_of(sl.begin(), sl.end(), [](std::uint8_t v) { return v != 0; })) s.sleeping = sl;
  }
  const auto nc = std::size_t(f.attr_int("/state/contacts", "count"));
  s.contacts.resize(nc);
  FieldReader<md::ContactHistory> contacts{f, "/state/contacts/", s.contacts, true};
  contacts(contact_kind);
  for (const auto& c : contact_indices) contacts(c);
  for (const auto& c : contact_doubles) contacts(c);
  if (contacts.mismatch)
    throw std::runtime_error(path + ": /state/contacts datasets differ in length from count = " + std::to_string(nc));
  for (std::size_t k = 0; k < nc; ++k)
    if (std::uint8_t(s.contacts[k].kind) > 1)
      throw std::runtime_error(path + ": /state/contacts/kind[" + std::to_string(k) + "] is not 0 or 1");

  FillProgress& p = r.progress;
  const std::string phase = f.attr_string("/progress", "phase");
  if (phase == "dropping") p.phase = FillPhase::dropping;
  else if (phase == "relaxing") p.phase = FillPhase::relaxing;
  else if (phase == "done") p.phase = FillPhase::done;
  else throw std::runtime_error(path + ": /progress@phase = \"" + phase + "\" is not dropping, relaxing or done");
  p.dropped = std::uint64_t(f.attr_int("/progress", "dropped"));
  p.timeouts = std::uint64_t(f.attr_int("/progress", "timeouts"));
  p.steps = std::uint64_t(f.attr_int("/progress", "steps"));
  p.time = f.attr_double("/progress", "time");
  p.last_drop_time = f.attr_double("/progress", "last_drop_time");
  p.relax_start_time = f.attr_double("/progress", "relax_start_time");
  p.kinetic_energy = f.attr_double("/progress", "kinetic_energy");
  p.max_particle_kinetic_energy = f.attr_double("/progress", "max_particle_kinetic_energy");
  p.relaxed = f.attr_int("/progress", "relaxed") != 0;
  p.max_force_ratio = f.attr_double("/progress", "max_force_ratio");
  p.mean_force_ratio = f.attr_double("/progress", "mean_force_ratio");
  p.quiet_checks = std::uint64_t(f.attr_int("/progress", "quiet_checks"));
  p.quenches = std::uint64_t(f.attr_int("/progress", "quenches"));
  if (f.has_attr("/progress", "sleeping")) p.sleeping = std::uint64_t(f.attr_int("/progress", "sleeping"));
  if (f.has_attr("/progress", "slept")) p.slept = std::uint64_t(f.attr_int("/progress", "slept"));
  return r;
}

void write_profiles(const std::string& path, const ProfilesRecord& r) {
  h5::write_atomically(path, [&](h5::File& f) {
    f.attr("/", "format", std::string("janssen-profiles"));
    f.attr("/", "format_version", format_version);
    write_provenance(f, r.provenance);
    f.attr("/", "source_filling", r.source_filling);
    f.write_string("/scene", r.scene_text);
    const Measurement& m = r.measurement;
    f.create_group("/scalars");
    const std::pair<const char*, double> scalars[] = {
        {"half_width", m.half_width},
        {"top_height", m.top_height},
        {"total_weight", m.total_weight},
        {"gamma", m.gamma},
        {"packing_fraction", m.packing_fraction},
        {"coordination_number", m.coordination_number},
        {"coordination_with_walls", m.coordination_with_walls},
        {"wall_shear_left", m.wall_shear_left},
        {"wall_shear_right", m.wall_shear_right},
        {"floor_load", m.floor_load},
        {"balance_relative", m.balance_relative},
        {"kinetic_energy", m.kinetic_energy}};
    for (const auto& [name, v] : scalars) f.attr("/scalars", name, v);
    f.attr("/scalars", "particles", std::int64_t(m.particles));

    const std::size_t nw = m.wall_contacts.size();
    std::vector<double> h(nw), d(nw), nf(nw), sf(nw);
    std::vector<std::uint8_t> side(nw);
    for (std::size_t k = 0; k < nw; ++k) {
      const auto& w = m.wall_contacts[k];
      h[k] = w.height, d[k] = w.depth, nf[k] = w.normal, sf[k] = w.shear;
      side[k] = w.wall == Boundary::right_wall ? 1 : 0;
    }
    f.create_group("/wall");
    f.write("/wall/height", h);
    f.write("/wall/depth", d);
    f.write("/wall/side", side);
    f.write("/wall/normal", nf);
    f.write("/wall/shear", sf);

    f.create_group("/sections");
    for (const auto& c : section_fields) write_field(f, "/sections/", m.sections, c);

    f.create_group("/love_weber");
    for (const auto& c : slab_doubles) write_field(f, "/love_weber/", m.slabs, c);
    write_field(f, "/love_weber/", m.slabs, slab_particles);

    const DimensionlessProfiles& dp = r.dimensionless;
    f.create_group("/dimensionless/wall");
    f.create_group("/dimensionless/sections");
    f.attr("/dimensionless", "half_width", dp.half_width);
    f.attr("/dimensionless", "gamma", dp.gamma);
    std::vector<double> x(dp.wall.size()), n2(dp.wall.size()), s2(dp.wall.size());
    std::vector<std::uint8_t> side2(dp.wall.size());
    for (std::size_t k = 0; k < dp.wall.size(); ++k)
      x[k] = dp.wall[k].x, n2[k] = dp.wall[k].normal, s2[k] = dp.wall[k].shear, side2[k] = dp.wall[k].right ? 1 : 0;
    f.write("/dimensionless/wall/x", x);
    f.write("/dimensionless/wall/side", side2);
    f.write("/dimensionless/wall/normal", n2);
    f.write("/dimensionless/wall/shear", s2);
    for (const auto& c : dimensionless_section_fields) write_field(f, "/dimensionless/sections/", dp.sections, c);
    if (r.stress_field) detail::write_stress_field(f, *r.stress_field);
  });
}

ProfilesRecord read_profiles(const std::string& path) {
  h5::File f = h5::File::open_read(path);
  check_format(f, "janssen-profiles");
  ProfilesRecord r;
  r.provenance = read_provenance(f);
  r.source_filling = f.attr_string("/", "source_filling");
  r.scene_text = f.read_string("/scene");
  Measurement& m = r.measurement;
  m.half_width = f.attr_double("/scalars", "half_width");
  m.top_height = f.attr_double("/scalars", "top_height");
  m.total_weight = f.attr_double("/scalars", "total_weight");
  m.gamma = f.attr_double("/scalars", "gamma");
  m.packing_fraction = f.attr_double("/scalars", "packing_fraction");
  m.coordination_number = f.attr_double("/scalars", "coordination_number");
  m.coordination_with_walls = f.attr_double("/scalars", "coordination_with_walls");
  m.wall_shear_left = f.attr_double("/scalars", "wall_shear_left");
  m.wall_shear_right = f.attr_double("/scalars", "wall_shear_right");
  m.floor_load = f.attr_double("/scalars", "floor_load");
  m.balance_relative = f.attr_double("/scalars", "balance_relative");
  m.kinetic_energy = f.attr_double("/scalars", "kinetic_energy");
  m.particles = std::size_t(f.attr_int("/scalars", "particles"));

  auto differ = [&](const char* group) {
    return std::runtime_error(path + ": datasets of " + group + " differ in length");
  };
  auto same = [&](std::size_t a, std::size_t b, const char* group) {
    if (a != b) throw differ(group);
  };
  const auto h = f.read_doubles("/wall/height"), d = f.read_doubles("/wall/depth"), nf = f.read_doubles("/wall/normal"),
             sf = f.read_doubles("/wall/shear");
  const auto side = f.read_u8("/wall/side");
  same(h.size(), d.size(), "/wall"), same(h.size(), nf.size(), "/wall"), same(h.size(), sf.size(), "/wall"),
      same(h.size(), side.size(), "/wall");
  for (std::size_t k = 0; k < h.size(); ++k)
    m.wall_contacts.push_back({h[k], d[k], side[k] ? Boundary::right_wall : Boundary::left_wall, nf[k], sf[k]});
  FieldReader<Section> sections{f, "/sections/", m.sections, false};
  for (const auto& c : section_fields) sections(c);
  if (sections.mismatch) throw differ("/sections");
  FieldReader<LoveWeberSlab> slabs{f, "/love_weber/", m.slabs, false};
  for (const auto& c : slab_doubles) slabs(c);
  slabs(slab_particles);
  if (slabs.mismatch) throw differ("/love_weber");

  DimensionlessProfiles& dp = r.dimensionless;
  dp.half_width = f.attr_double("/dimensionless", "half_width");
  dp.gamma = f.attr_double("/dimensionless", "gamma");
  const auto x = f.read_doubles("/dimensionless/wall/x"), n2 = f.read_doubles("/dimensionless/wall/normal"),
             s2 = f.read_doubles("/dimensionless/wall/shear");
  const auto side2 = f.read_u8("/dimensionless/wall/side");
  same(x.size(), n2.size(), "/dimensionless/wall"), same(x.size(), s2.size(), "/dimensionless/wall"),
      same(x.size(), side2.size(), "/dimensionless/wall");
  for (std::size_t k = 0; k < x.size(); ++k) dp.wall.push_back({x[k], side2[k] != 0, n2[k], s2[k]});
  FieldReader<DimensionlessSection> dsections{f, "/dimensionless/sections/", dp.sections, false};
  for (const auto& c : dimensionless_section_fields) dsections(c);
  if (dsections.mismatch) throw differ("/dimensionless/sections");
  if (f.exists("/stress_field")) r.stress_field = detail::read_stress_field(f);
  return r;
}

md::System system_at_state(const FillingRecord& record, md::Options engine) {
  engine.time_step = record.fill.relax_time_step;
  engine.allow_unstable_time_step = true;
  return md::System(record.state, record.material, engine, md::silo_walls(record.fill.half_width));
}

}  // namespace janssen::silo
