#include "janssen/silo/state_io.hpp"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>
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


void check_format(const h5::File& f, const char* expected) {
  if (!f.has_attr("/", "format") || f.attr_string("/", "format") != expected)
    throw std::runtime_error(f.path() + ": not a " + std::string(expected) + " file (root attribute format)");
  const std::int64_t v = f.attr_int("/", "format_version");
  if (v != format_version)
    throw std::runtime_error(f.path() + ": format_version " + std::to_string(v) + " is not supported (expected " +
                             std::to_string(format_version) + ")");
}

// Names of the stored enums, in value order.
constexpr std::pair<DropTrigger, const char*> trigger_names[] = {
    {DropTrigger::mean_kinetic_energy, "mean_kinetic_energy"},
    {DropTrigger::max_kinetic_energy, "max_kinetic_energy"},
    {DropTrigger::last_particle_at_rest, "last_particle_at_rest"}};
constexpr std::pair<FillPhase, const char*> phase_names[] = {
    {FillPhase::dropping, "dropping"}, {FillPhase::relaxing, "relaxing"}, {FillPhase::done, "done"}};
constexpr std::pair<ReleaseMode, const char*> release_names[] = {{ReleaseMode::point, "point"},
                                                               {ReleaseMode::rain, "rain"}};
constexpr std::pair<md::ShapeKind, const char*> shape_names[] = {{md::ShapeKind::disk, "disk"},
                                                                 {md::ShapeKind::ellipse, "ellipse"}};
constexpr std::pair<DripStop, const char*> drip_stop_names[] = {
    {DripStop::not_yet, "not_yet"}, {DripStop::count, "count"}, {DripStop::target_height, "target_height"}};
constexpr std::pair<md::NormalLaw, const char*> normal_law_names[] = {{md::NormalLaw::linear, "linear"},
                                                                     {md::NormalLaw::hertz, "hertz"},
                                                                     {md::NormalLaw::walton_braun, "walton_braun"}};
constexpr std::pair<md::Integrator, const char*> integrator_names[] = {
    {md::Integrator::velocity_verlet, "velocity_verlet"},
    {md::Integrator::symplectic_euler, "symplectic_euler"},
    {md::Integrator::explicit_euler, "explicit_euler"}};
constexpr std::pair<md::TangentialSlip, const char*> slip_names[] = {{md::TangentialSlip::reset_to_cap, "reset_to_cap"},
                                                                    {md::TangentialSlip::no_reset, "no_reset"}};
constexpr std::pair<md::EllipseForce, const char*> ellipse_force_names[] = {
    {md::EllipseForce::contact_normal, "contact_normal"}, {md::EllipseForce::line_of_centres, "line_of_centres"}};
template <class E>
const auto& names_of() {
  if constexpr (std::is_same_v<E, DropTrigger>) return trigger_names;
  else if constexpr (std::is_same_v<E, FillPhase>) return phase_names;
  else if constexpr (std::is_same_v<E, ReleaseMode>) return release_names;
  else if constexpr (std::is_same_v<E, DripStop>) return drip_stop_names;
  else if constexpr (std::is_same_v<E, md::NormalLaw>) return normal_law_names;
  else if constexpr (std::is_same_v<E, md::Integrator>) return integrator_names;
  else if constexpr (std::is_same_v<E, md::TangentialSlip>) return slip_names;
  else if constexpr (std::is_same_v<E, md::EllipseForce>) return ellipse_force_names;
  else return shape_names;
}
template <class E>
const char* enum_name(E e) {
  for (const auto& [v, name] : names_of<E>())
    if (v == e) return name;
  return "?";
}
// Throws std::runtime_error "FILE: OBJECT@NAME = "TEXT" is not one of A, B, C" for an unknown name.
template <class E>
E enum_from_name(const h5::File& f, const std::string& object, const char* attr) {
  const std::string text = f.attr_string(object, attr);
  std::string known;
  for (const auto& [v, name] : names_of<E>()) {
    if (text == name) return v;
    known += (known.empty() ? "" : ", ") + std::string(name);
  }
  throw std::runtime_error(f.path() + ": " + object + "@" + attr + " = \"" + text + "\" is not one of " + known);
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

// Scalar attributes of a struct S, one table per struct driving both the writer and the reader.
// Stored: doubles as F64, integers and flags as I64, strings as UTF-8, enums by name; an empty
// std::optional<double> is not written. An optional key was added after format_version 1 was
// fixed: files without it keep the default.
template <class S>
struct Attr {
  const char* name;
  std::variant<double S::*, std::uint64_t S::*, int S::*, bool S::*, std::string S::*, DropTrigger S::*,
               FillPhase S::*, ReleaseMode S::*, md::ShapeKind S::*, DripStop S::*, md::NormalLaw S::*,
               md::Integrator S::*, md::TangentialSlip S::*, md::EllipseForce S::*, std::optional<double> S::*>
      member;
  bool optional = false;
};

template <class S>
void write_attrs(h5::File& f, const std::string& object, const S& v, const std::vector<Attr<S>>& table) {
  for (const Attr<S>& a : table)
    std::visit(
        [&](auto m) {
          using M = std::decay_t<decltype(v.*m)>;
          if constexpr (std::is_same_v<M, std::optional<double>>) {
            if (v.*m) f.attr(object, a.name, *(v.*m));
          } else if constexpr (std::is_same_v<M, double> || std::is_same_v<M, std::string>) f.attr(object, a.name, v.*m);
          else if constexpr (std::is_enum_v<M>) f.attr(object, a.name, std::string(enum_name(v.*m)));
          else f.attr(object, a.name, std::int64_t(v.*m));
        },
        a.member);
}

template <class S>
void read_attrs(const h5::File& f, const std::string& object, S& v, const std::vector<Attr<S>>& table) {
  for (const Attr<S>& a : table) {
    if (a.optional && !f.has_attr(object, a.name)) continue;
    std::visit(
        [&](auto m) {
          using M = std::decay_t<decltype(v.*m)>;
          if constexpr (std::is_same_v<M, double> || std::is_same_v<M, std::optional<double>>)
            v.*m = f.attr_double(object, a.name);
          else if constexpr (std::is_same_v<M, std::string>) v.*m = f.attr_string(object, a.name);
          else if constexpr (std::is_same_v<M, bool>) v.*m = f.attr_int(object, a.name) != 0;
          else if constexpr (std::is_enum_v<M>) v.*m = enum_from_name<M>(f, object, a.name);
          else v.*m = M(f.attr_int(object, a.name));
        },
        a.member);
  }
}

const std::vector<Attr<Provenance>> provenance_attrs = {{"program_version", &Provenance::program_version},
                                                        {"created_utc", &Provenance::created_utc},
                                                        {"command_line", &Provenance::command_line},
                                                        {"seed", &Provenance::seed},
                                                        {"threads", &Provenance::threads},
                                                        {"wall_time_seconds", &Provenance::wall_time_seconds}};
const std::vector<Attr<SiloFillOptions>> fill_attrs = {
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
    {"relax_max_time", &SiloFillOptions::relax_max_time},
    {"particles", &SiloFillOptions::particles},
    {"seed", &SiloFillOptions::seed},
    {"relax_quiet_checks", &SiloFillOptions::relax_quiet_checks},
    {"threads", &SiloFillOptions::threads},
    {"trigger", &SiloFillOptions::trigger},
    {"random_orientation", &SiloFillOptions::random_orientation},
    {"allow_unstable_time_step", &SiloFillOptions::allow_unstable_time_step},
    {"keep_velocities_at_restart", &SiloFillOptions::keep_velocities_at_restart},
    {"relax_quench", &SiloFillOptions::relax_quench},
    {"sleep", &SiloFillOptions::sleep, true},
    {"sleep_depth", &SiloFillOptions::sleep_depth, true},
    {"sleep_ke", &SiloFillOptions::sleep_ke, true},
    {"sleep_force_ratio", &SiloFillOptions::sleep_force_ratio, true},
    {"release_mode", &SiloFillOptions::release_mode, true},
    {"release_span", &SiloFillOptions::release_span, true},
    {"release_sources", &SiloFillOptions::release_sources, true},
    {"target_height", &SiloFillOptions::target_height, true}};
const std::vector<Attr<md::Material>> material_attrs = {
    {"normal_stiffness", &md::Material::normal_stiffness},
    {"normal_damping", &md::Material::normal_damping},
    {"tangential_ratio", &md::Material::tangential_ratio},
    {"friction", &md::Material::friction},
    {"wall_tangential_damping", &md::Material::wall_tangential_damping},
    {"mass", &md::Material::mass},
    {"gravity", &md::Material::gravity},
    {"wall_friction", &md::Material::wall_friction, true},  // absent: equal to friction
    {"pair_tangential_damping", &md::Material::pair_tangential_damping, true},
    {"hertz_stiffness", &md::Material::hertz_stiffness, true},
    {"hertz_max_overlap", &md::Material::hertz_max_overlap, true},
    {"restitution", &md::Material::restitution, true}};
// Every engine attribute was added after format_version 1 (absent: the default).
const std::vector<Attr<md::Options>> engine_attrs = {
    {"normal_law", &md::Options::normal_law, true},
    {"integrator", &md::Options::integrator, true},
    {"tangential_slip", &md::Options::tangential_slip, true},
    {"ellipse_force", &md::Options::ellipse_force, true},
    {"clamp_attractive_normal_force", &md::Options::clamp_attractive_normal_force, true},
    {"neighbour_skin", &md::Options::neighbour_skin, true},
    {"max_time_step_fraction", &md::Options::max_time_step_fraction, true},
    {"pw_max_iterations", &md::Options::pw_max_iterations, true},
    {"pw_tolerance", &md::Options::pw_tolerance, true},
    {"wake_speed", &md::Options::wake_speed, true},
    {"wake_force_ratio", &md::Options::wake_force_ratio, true}};
const std::vector<Attr<md::State>> state_attrs = {
    {"shape", &md::State::shape}, {"time", &md::State::time}, {"steps", &md::State::steps}};
const std::vector<Attr<FillProgress>> progress_attrs = {
    {"phase", &FillProgress::phase},
    {"dropped", &FillProgress::dropped},
    {"timeouts", &FillProgress::timeouts},
    {"steps", &FillProgress::steps},
    {"time", &FillProgress::time},
    {"last_drop_time", &FillProgress::last_drop_time},
    {"relax_start_time", &FillProgress::relax_start_time},
    {"kinetic_energy", &FillProgress::kinetic_energy},
    {"max_particle_kinetic_energy", &FillProgress::max_particle_kinetic_energy},
    {"relaxed", &FillProgress::relaxed},
    {"max_force_ratio", &FillProgress::max_force_ratio},
    {"mean_force_ratio", &FillProgress::mean_force_ratio},
    {"quiet_checks", &FillProgress::quiet_checks},
    {"quenches", &FillProgress::quenches},
    {"sleeping", &FillProgress::sleeping, true},
    {"slept", &FillProgress::slept, true},
    {"drip_stop", &FillProgress::drip_stop, true},
    {"stop_surface_height", &FillProgress::stop_surface_height, true}};
static_assert(std::is_same_v<std::size_t, std::uint64_t>, "Measurement::particles is stored as a uint64 member");
const std::vector<Attr<Measurement>> measurement_attrs = {
    {"half_width", &Measurement::half_width},
    {"top_height", &Measurement::top_height},
    {"total_weight", &Measurement::total_weight},
    {"gamma", &Measurement::gamma},
    {"packing_fraction", &Measurement::packing_fraction},
    {"coordination_number", &Measurement::coordination_number},
    {"coordination_with_walls", &Measurement::coordination_with_walls},
    {"wall_shear_left", &Measurement::wall_shear_left},
    {"wall_shear_right", &Measurement::wall_shear_right},
    {"floor_load", &Measurement::floor_load},
    {"balance_relative", &Measurement::balance_relative},
    {"kinetic_energy", &Measurement::kinetic_energy},
    {"particles", &Measurement::particles}};
const std::vector<Attr<DimensionlessProfiles>> dimensionless_attrs = {
    {"half_width", &DimensionlessProfiles::half_width}, {"gamma", &DimensionlessProfiles::gamma}};

void write_provenance(h5::File& f, Provenance p) {
  if (p.created_utc.empty()) p.created_utc = now_utc();
  write_attrs(f, "/", p, provenance_attrs);
}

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
// Added after format_version 1 (absent: 0, the value under the linear and hertz laws).
const RecordField<md::ContactHistory, double> contact_overlap_history = {"overlap_history", &md::ContactHistory::overlap_history};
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
    write_attrs(f, "/parameters/fill", r.fill, fill_attrs);
    f.create_group("/parameters/material");
    write_attrs(f, "/parameters/material", r.material, material_attrs);
    f.create_group("/parameters/engine");
    write_attrs(f, "/parameters/engine", r.engine, engine_attrs);

    const md::State& s = r.state;
    f.create_group("/state/particles");
    write_attrs(f, "/state", s, state_attrs);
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
    write_field(f, "/state/contacts/", s.contacts, contact_overlap_history);

    f.create_group("/progress");
    write_attrs(f, "/progress", r.progress, progress_attrs);
  });
}

void validate_filling(const FillingRecord& r, const std::string& path) {
  try {
    r.fill.validate();
    r.material.validate();
    r.engine.validate();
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
    if (!std::isfinite(c.tangential_displacement) || !std::isfinite(c.lambda) || !std::isfinite(c.overlap_history))
      throw std::runtime_error(path + ": /state/contacts entry " + std::to_string(k) + " is not finite");
  }
}

FillingRecord read_filling(const std::string& path) {
  h5::File f = h5::File::open_read(path);
  check_format(f, "janssen-filling");
  FillingRecord r;
  read_attrs(f, "/", r.provenance, provenance_attrs);
  r.scene_text = f.read_string("/scene");

  read_attrs(f, "/parameters/fill", r.fill, fill_attrs);
  read_attrs(f, "/parameters/material", r.material, material_attrs);
  if (f.exists("/parameters/engine")) read_attrs(f, "/parameters/engine", r.engine, engine_attrs);

  md::State& s = r.state;
  read_attrs(f, "/state", s, state_attrs);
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
  if (f.exists("/state/contacts/overlap_history")) contacts(contact_overlap_history);
  if (contacts.mismatch)
    throw std::runtime_error(path + ": /state/contacts datasets differ in length from count = " + std::to_string(nc));
  for (std::size_t k = 0; k < nc; ++k)
    if (std::uint8_t(s.contacts[k].kind) > 1)
      throw std::runtime_error(path + ": /state/contacts/kind[" + std::to_string(k) + "] is not 0 or 1");

  read_attrs(f, "/progress", r.progress, progress_attrs);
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
    write_attrs(f, "/scalars", m, measurement_attrs);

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
    write_attrs(f, "/dimensionless", dp, dimensionless_attrs);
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
  read_attrs(f, "/", r.provenance, provenance_attrs);
  r.source_filling = f.attr_string("/", "source_filling");
  r.scene_text = f.read_string("/scene");
  Measurement& m = r.measurement;
  read_attrs(f, "/scalars", m, measurement_attrs);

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
  read_attrs(f, "/dimensionless", dp, dimensionless_attrs);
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
