#include "scene.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include <toml++/toml.h>

#include "builtin_scenes.hpp"  // generated: janssen::cli::generated::scenes (name, text) pairs

namespace janssen::cli {

namespace {

// Shortest of 15..17 significant digits that reads back as v.
std::string num(double v) {
  for (int p = 15; p <= 17; ++p) {
    std::ostringstream os;
    os.precision(p);
    os << v;
    if (p == 17 || std::stod(os.str()) == v) return os.str();
  }
  return {};
}

// Reads typed keys of one table, remembering which keys were consumed.
class TableReader {
 public:
  TableReader(const toml::table* table, std::string prefix, const std::string& source, bool positions = true)
      : table_(table), prefix_(std::move(prefix)), source_(source), positions_(positions) {}

  double number(const char* key, double def, double lo, double hi, bool lo_open, const char* constraint) {
    const toml::node* n = find(key);
    if (!n) return def;
    double v;
    if (auto d = n->as_floating_point()) v = d->get();
    else if (auto i = n->as_integer()) v = double(i->get());
    else fail(n, key, "is not a number");
    const bool ok = std::isfinite(v) && (lo_open ? v > lo : v >= lo) && v <= hi;
    if (!ok) fail(n, key, "= " + num(v) + " is out of range: expected " + constraint);
    return v;
  }
  std::int64_t integer(const char* key, std::int64_t def, std::int64_t lo, std::int64_t hi) {
    const toml::node* n = find(key);
    if (!n) return def;
    auto i = n->as_integer();
    if (!i) fail(n, key, "is not an integer");
    const std::int64_t v = i->get();
    if (v < lo || v > hi)
      fail(n, key, "= " + std::to_string(v) + " is out of range: expected an integer in [" + std::to_string(lo) +
                       ", " + std::to_string(hi) + "]");
    return v;
  }
  bool boolean(const char* key, bool def) {
    const toml::node* n = find(key);
    if (!n) return def;
    auto b = n->as_boolean();
    if (!b) fail(n, key, "is not a boolean (true or false)");
    return b->get();
  }
  std::string string(const char* key, const std::string& def) {
    const toml::node* n = find(key);
    if (!n) return def;
    auto s = n->as_string();
    if (!s) fail(n, key, "is not a string");
    return s->get();
  }
  template <class E>
  E choice(const char* key, E def, const std::map<std::string, E>& names) {
    const toml::node* n = find(key);
    if (!n) return def;
    auto s = n->as_string();
    std::string allowed;
    for (const auto& [k, _] : names) allowed += (allowed.empty() ? "" : ", ") + ("\"" + k + "\"");
    if (!s) fail(n, key, "is not a string: expected one of " + allowed);
    auto it = names.find(s->get());
    if (it == names.end()) fail(n, key, "= \"" + s->get() + "\" is not one of " + allowed);
    return it->second;
  }
  // Marks a key (a sub-table read separately) as known.
  void allow(const std::string& key) {
    used_.insert(key);
    known_.insert(key);
  }
  // Every key not consumed is an error.
  void finish() const {
    if (!table_) return;
    for (const auto& [k, node] : *table_) {
      const std::string key(k.str());
      if (!used_.count(key)) fail(&node, key.c_str(), "is not a known key" + known_list());
    }
  }
  [[noreturn]] void fail(const toml::node* n, const char* key, const std::string& what) const {
    std::ostringstream os;
    os << source_;
    if (n && positions_) os << ":" << n->source().begin.line << ":" << n->source().begin.column;
    os << ": key " << prefix_ << key << " " << what;
    throw std::runtime_error(os.str());
  }

 private:
  const toml::node* find(const char* key) {
    used_.insert(key);
    known_.insert(key);
    return table_ ? table_->get(key) : nullptr;
  }
  std::string known_list() const {
    std::string s;
    for (const auto& k : known_) s += (s.empty() ? "" : ", ") + k;
    return " (known keys here: " + s + ")";
  }
  const toml::table* table_;
  std::string prefix_;
  std::string source_;
  bool positions_;
  std::set<std::string> used_, known_;
};

const double inf = std::numeric_limits<double>::infinity();

enum class Kind { number, integer, boolean, string, choice };

// One scene key: its table ("" = top level) and name, its type, the constraint a value must meet,
// how it is read into a Scene (default: the Scene member's value before the read; range checks by
// TableReader) and how the Scene's value is written as TOML.
struct Key {
  std::string table, name;
  Kind kind = Kind::number;
  std::string expected;              // the constraint, as in the error messages
  std::vector<std::string> choices;  // Kind::choice: the allowed names
  std::function<void(TableReader&, Scene&)> read;
  std::function<std::string(const Scene&)> toml;
  std::string path() const { return table.empty() ? name : table + "." + name; }
};

// A double as a TOML float (always with a '.' or an exponent, so it reads back as a float).
std::string toml_float(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  std::string s = num(v);
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

std::string toml_string(const std::string& v) {
  std::ostringstream os;
  os << toml::value<std::string>(v);
  return os.str();
}

// The member of a Scene that a key sets.
#define JANSSEN_SCENE_FIELD(member) [](Scene & s) -> auto& { return s.member; }

// toml value = scale x field (silo.width = 2 R); the field is read as (1 / scale) x value.
template <class Field>
Key number(const char* table, const char* name, Field field, double lo, double hi, bool lo_open, const char* constraint,
           double scale = 1) {
  Key k{table, name, Kind::number, constraint, {}, {}, {}};
  const double inverse = 1 / scale;
  k.read = [=](TableReader& t, Scene& s) {
    double& f = field(s);
    f = inverse * t.number(name, scale * f, lo, hi, lo_open, constraint);
  };
  k.toml = [=](const Scene& s) { return toml_float(scale * field(const_cast<Scene&>(s))); };
  return k;
}

// A std::optional<double> field: set only when the key is given; written as TOML as the value it
// stands for when empty (`fallback`).
template <class Field>
Key optional_number(const char* table, const char* name, Field field, double lo, double hi, bool lo_open,
                    const char* constraint, std::function<double(const Scene&)> fallback) {
  Key k{table, name, Kind::number, constraint, {}, {}, {}};
  k.read = [=](TableReader& t, Scene& s) {
    const double v = t.number(name, std::numeric_limits<double>::quiet_NaN(), lo, hi, lo_open, constraint);
    if (!std::isnan(v)) field(s) = v;  // NaN: the key is absent (a given value is checked finite)
  };
  k.toml = [=](const Scene& s) {
    const std::optional<double>& f = field(const_cast<Scene&>(s));
    return toml_float(f ? *f : fallback(s));
  };
  return k;
}

template <class Field>
Key integer(const char* table, const char* name, Field field, std::int64_t lo, std::int64_t hi) {
  Key k{table, name, Kind::integer,
        "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]", {}, {}, {}};
  k.read = [=](TableReader& t, Scene& s) {
    auto& f = field(s);
    f = std::uint64_t(t.integer(name, std::int64_t(f), lo, hi));
  };
  k.toml = [=](const Scene& s) { return std::to_string(field(const_cast<Scene&>(s))); };
  return k;
}

template <class Field>
Key boolean(const char* table, const char* name, Field field) {
  Key k{table, name, Kind::boolean, "true or false", {}, {}, {}};
  k.read = [=](TableReader& t, Scene& s) {
    bool& f = field(s);
    f = t.boolean(name, f);
  };
  k.toml = [=](const Scene& s) { return std::string(field(const_cast<Scene&>(s)) ? "true" : "false"); };
  return k;
}

template <class Field>
Key string(const char* table, const char* name, Field field) {
  Key k{table, name, Kind::string, "a string", {}, {}, {}};
  k.read = [=](TableReader& t, Scene& s) {
    std::string& f = field(s);
    f = t.string(name, f);
  };
  k.toml = [=](const Scene& s) { return toml_string(field(const_cast<Scene&>(s))); };
  return k;
}

template <class E, class Field>
Key choice(const char* table, const char* name, Field field, const std::map<std::string, E>& names) {
  Key k{table, name, Kind::choice, "one of", {}, {}, {}};
  for (const auto& [n, _] : names) {
    k.choices.push_back(n);
    k.expected += (k.choices.size() == 1 ? " \"" : ", \"") + n + "\"";
  }
  k.read = [=](TableReader& t, Scene& s) {
    E& f = field(s);
    f = t.choice<E>(name, f, names);
  };
  k.toml = [=](const Scene& s) {
    for (const auto& [n, e] : names)
      if (e == field(const_cast<Scene&>(s))) return toml_string(n);
    return std::string("\"?\"");
  };
  return k;
}

// One table per options struct: every key of the scene files is written once, here.
// Scene (the command line's own settings).
std::vector<Key> scene_table() {
  return {
      string("", "name", JANSSEN_SCENE_FIELD(name)),
      string("", "description", JANSSEN_SCENE_FIELD(description)),
      boolean("measure", "wall_contacts", JANSSEN_SCENE_FIELD(measure_wall_contacts)),
      boolean("measure", "sections", JANSSEN_SCENE_FIELD(measure_sections)),
      choice<bool>("silo", "kind", JANSSEN_SCENE_FIELD(heap), {{"silo", false}, {"heap", true}}),
      boolean("measure", "stress_field", JANSSEN_SCENE_FIELD(measure_stress_field)),
      choice<silo::CgKernel>("measure", "cg_kernel", JANSSEN_SCENE_FIELD(cg_kernel),
                             {{"gaussian", silo::CgKernel::gaussian}, {"lucy", silo::CgKernel::lucy}}),
      number("measure", "cg_width", JANSSEN_SCENE_FIELD(cg_width), 0, 1000, true,
             "a width in (0, 1000] (particle sizes)"),
      number("measure", "grid_spacing", JANSSEN_SCENE_FIELD(grid_spacing), 0, inf, true, "a step > 0 (units of R)"),
      number("output", "checkpoint_every", JANSSEN_SCENE_FIELD(checkpoint_every), 0, inf, false, "a value >= 0 [s]"),
  };
}

// silo::SiloFillOptions.
std::vector<Key> fill_table() {
  return {
      integer("", "seed", JANSSEN_SCENE_FIELD(fill.seed), 0, std::numeric_limits<std::int64_t>::max()),
      number("silo", "width", JANSSEN_SCENE_FIELD(fill.half_width), 0, inf, true, "a width 2R > 0 [m]", 2),
      number("particles", "aspect", JANSSEN_SCENE_FIELD(fill.aspect), 1, 100, false, "e = a/b in [1, 100]"),
      number("particles", "ab", JANSSEN_SCENE_FIELD(fill.ab_product), 0, inf, true, "a b > 0 [m^2]"),
      integer("particles", "count", JANSSEN_SCENE_FIELD(fill.particles), 1, 10000000),
      number("particles", "target_height", JANSSEN_SCENE_FIELD(fill.target_height), 0, inf, false,
             "a height >= 0 (units of R; 0: off)"),
      number("release", "gap", JANSSEN_SCENE_FIELD(fill.release_gap), 1, inf, true, "a gap > 1 (units of a)"),
      number("release", "jitter", JANSSEN_SCENE_FIELD(fill.release_jitter), 0, inf, false, "a value >= 0 (units of a)"),
      number("release", "speed", JANSSEN_SCENE_FIELD(fill.release_speed), 0, inf, false, "a value >= 0 [m/s]"),
      number("release", "spin", JANSSEN_SCENE_FIELD(fill.release_spin), 0, inf, false, "a value >= 0 [rad/s]"),
      boolean("release", "random_orientation", JANSSEN_SCENE_FIELD(fill.random_orientation)),
      choice<silo::ReleaseMode>("release", "mode", JANSSEN_SCENE_FIELD(fill.release_mode),
                                {{"point", silo::ReleaseMode::point}, {"rain", silo::ReleaseMode::rain}}),
      number("release", "span", JANSSEN_SCENE_FIELD(fill.release_span), 0, inf, false, "a span >= 0 [m]"),
      choice<silo::DropTrigger>("trigger", "kind", JANSSEN_SCENE_FIELD(fill.trigger),
                              {{"mean_kinetic_energy", silo::DropTrigger::mean_kinetic_energy},
                               {"max_kinetic_energy", silo::DropTrigger::max_kinetic_energy},
                               {"last_particle_at_rest", silo::DropTrigger::last_particle_at_rest}}),
      number("trigger", "ke_per_particle", JANSSEN_SCENE_FIELD(fill.ke_per_particle), 0, inf, true, "a value > 0 [J]"),
      number("trigger", "ke_max", JANSSEN_SCENE_FIELD(fill.ke_max), 0, inf, true, "a value > 0 [J]"),
      number("trigger", "check_interval", JANSSEN_SCENE_FIELD(fill.check_interval), 0, inf, true, "a value > 0 [s]"),
      number("trigger", "min_drop_interval", JANSSEN_SCENE_FIELD(fill.min_drop_interval), 0, inf, false,
             "a value >= 0 [s]"),
      number("trigger", "max_drop_interval", JANSSEN_SCENE_FIELD(fill.max_drop_interval), 0, inf, true,
             "a value > 0 [s]"),
      number("time_step", "fill", JANSSEN_SCENE_FIELD(fill.fill_time_step), 0, 1, true, "dt in (0, 1] [s]"),
      number("time_step", "relax", JANSSEN_SCENE_FIELD(fill.relax_time_step), 0, 1, true, "dt in (0, 1] [s]"),
      boolean("time_step", "allow_unstable", JANSSEN_SCENE_FIELD(fill.allow_unstable_time_step)),
      boolean("time_step", "keep_velocities_at_restart", JANSSEN_SCENE_FIELD(fill.keep_velocities_at_restart)),
      number("relax", "ke_per_particle", JANSSEN_SCENE_FIELD(fill.relax_ke_per_particle), 0, inf, true,
             "a value > 0 [J]"),
      number("relax", "ke_max", JANSSEN_SCENE_FIELD(fill.relax_ke_max), 0, inf, true, "a value > 0 [J]"),
      number("relax", "force_ratio", JANSSEN_SCENE_FIELD(fill.relax_force_ratio), 0, inf, true,
             "a ratio > 0 (mean |F_i| / m g)"),
      integer("relax", "quiet_checks", JANSSEN_SCENE_FIELD(fill.relax_quiet_checks), 1, 100000000),
      boolean("relax", "quench", JANSSEN_SCENE_FIELD(fill.relax_quench)),
      number("relax", "min_time", JANSSEN_SCENE_FIELD(fill.relax_min_time), 0, inf, false, "a value >= 0 [s]"),
      number("relax", "max_time", JANSSEN_SCENE_FIELD(fill.relax_max_time), 0, inf, true, "a value > 0 [s]"),
      boolean("sleep", "enabled", JANSSEN_SCENE_FIELD(fill.sleep)),
      number("sleep", "depth", JANSSEN_SCENE_FIELD(fill.sleep_depth), 0, inf, true, "a depth > 0 (units of a)"),
      number("sleep", "ke", JANSSEN_SCENE_FIELD(fill.sleep_ke), 0, inf, true, "a value > 0 [J]"),
      number("sleep", "force_ratio", JANSSEN_SCENE_FIELD(fill.sleep_force_ratio), 0, inf, false,
             "a ratio >= 0 (|F_i| / m g; 0: no force test)"),
  };
}

// md::Material.
std::vector<Key> material_table() {
  return {
      number("material", "normal_stiffness", JANSSEN_SCENE_FIELD(material.normal_stiffness), 0, inf, true,
             "k > 0 [N/m]"),
      number("material", "normal_damping", JANSSEN_SCENE_FIELD(material.normal_damping), 0, inf, false,
             "nu >= 0 [kg/s]"),
      number("material", "tangential_ratio", JANSSEN_SCENE_FIELD(material.tangential_ratio), 0, inf, false,
             "alpha >= 0"),
      number("material", "friction", JANSSEN_SCENE_FIELD(material.friction), 0, inf, false, "mu >= 0"),
      optional_number("material", "wall_friction", JANSSEN_SCENE_FIELD(material.wall_friction), 0, inf, false,
                      "mu_w >= 0 (default: material.friction)",
                      [](const Scene& s) { return s.material.friction; }),
      number("material", "wall_tangential_damping", JANSSEN_SCENE_FIELD(material.wall_tangential_damping), 0, inf,
             false, "a value >= 0 [kg/s]"),
      number("material", "pair_tangential_damping", JANSSEN_SCENE_FIELD(material.pair_tangential_damping), 0, inf,
             false, "a value >= 0 [kg/s]"),
      number("material", "hertz_stiffness", JANSSEN_SCENE_FIELD(material.hertz_stiffness), 0, inf, true,
             "k_h > 0 [N/m^1.5]"),
      number("material", "hertz_max_overlap", JANSSEN_SCENE_FIELD(material.hertz_max_overlap), 0, inf, true,
             "an overlap > 0 [m]"),
      number("material", "restitution", JANSSEN_SCENE_FIELD(material.restitution), 0, 1, true, "e in (0, 1]"),
      number("material", "mass", JANSSEN_SCENE_FIELD(material.mass), 0, inf, true, "m > 0 [kg]"),
      number("material", "gravity", JANSSEN_SCENE_FIELD(material.gravity), 0, inf, true, "g > 0 [m/s^2]"),
  };
}

// md::Options (time step and threads are set by the fill).
std::vector<Key> engine_table() {
  return {
      number("sleep", "wake_speed", JANSSEN_SCENE_FIELD(engine.wake_speed), 0, inf, false, "a speed >= 0 [m/s] (0: off)"),
      number("sleep", "wake_force_ratio", JANSSEN_SCENE_FIELD(engine.wake_force_ratio), 0, inf, false,
             "a ratio >= 0 (|F - F_ref| / m g; 0: off)"),
      choice<md::Integrator>("engine", "integrator", JANSSEN_SCENE_FIELD(engine.integrator),
                             {{"velocity_verlet", md::Integrator::velocity_verlet},
                              {"symplectic_euler", md::Integrator::symplectic_euler},
                              {"explicit_euler", md::Integrator::explicit_euler}}),
      choice<md::NormalLaw>("engine", "normal_law", JANSSEN_SCENE_FIELD(engine.normal_law),
                            {{"linear", md::NormalLaw::linear},
                             {"hertz", md::NormalLaw::hertz},
                             {"walton_braun", md::NormalLaw::walton_braun}}),
      choice<md::TangentialSlip>(
          "engine", "tangential_slip", JANSSEN_SCENE_FIELD(engine.tangential_slip),
          {{"reset_to_cap", md::TangentialSlip::reset_to_cap}, {"no_reset", md::TangentialSlip::no_reset}}),
      choice<md::EllipseForce>("engine", "ellipse_force", JANSSEN_SCENE_FIELD(engine.ellipse_force),
                               {{"contact_normal", md::EllipseForce::contact_normal},
                                {"line_of_centres", md::EllipseForce::line_of_centres}}),
      number("engine", "neighbour_skin", JANSSEN_SCENE_FIELD(engine.neighbour_skin), 0, inf, true, "a skin > 0 [m]"),
      boolean("engine", "clamp_attractive_normal_force", JANSSEN_SCENE_FIELD(engine.clamp_attractive_normal_force)),
      number("engine", "max_time_step_fraction", JANSSEN_SCENE_FIELD(engine.max_time_step_fraction), 0, 1, true,
             "a fraction in (0, 1]"),
  };
}

// silo::MeasureOptions.
std::vector<Key> measure_table() {
  return {
      number("measure", "section_spacing", JANSSEN_SCENE_FIELD(measure.section_spacing), 0, inf, true,
             "a step > 0 (units of R)"),
      number("measure", "love_weber_slab", JANSSEN_SCENE_FIELD(measure.love_weber_slab), 0, inf, true,
             "a height > 0 (units of R)"),
  };
}

#undef JANSSEN_SCENE_FIELD

// Every key, in reading order (within a TOML table, the order of the tables above).
const std::vector<Key>& all_keys() {
  static const std::vector<Key> keys = [] {
    std::vector<Key> k;
    for (auto table : {scene_table(), fill_table(), material_table(), engine_table(), measure_table()})
      k.insert(k.end(), table.begin(), table.end());
    return k;
  }();
  return keys;
}

const std::vector<std::string>& sections() {
  static const std::vector<std::string> s = {"silo",      "particles", "material", "release", "trigger", "time_step",
                                             "relax",     "sleep",     "engine",   "measure", "output"};
  return s;
}

toml::table parse_toml(const std::string& text, const std::string& source) {
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << source << ":" << e.source().begin.line << ":" << e.source().begin.column << ": " << e.description();
    throw std::runtime_error(os.str());
  }
}

}  // namespace

Scene parse_scene(const std::string& text, const std::string& source, const std::string& default_name) {
  const toml::table root = parse_toml(text, source);
  Scene s;
  s.text = text;
  s.name = default_name;
  TableReader top(&root, "", source);
  for (const auto& [k, node] : root) {
    const std::string key(k.str());
    if (std::find(sections().begin(), sections().end(), key) != sections().end() && !node.is_table())
      top.fail(&node, key.c_str(), "must be a table [" + key + "]");
  }
  for (const Key& k : all_keys())
    if (k.table.empty()) k.read(top, s);
  for (const auto& sec : sections()) top.allow(sec);
  top.finish();
  for (const auto& sec : sections()) {
    TableReader t(root[sec].as_table(), sec + ".", source);
    for (const Key& k : all_keys())
      if (k.table == sec) k.read(t, s);
    t.finish();
  }
  // Cross-field constraints (reported by the library's validate, naming the field).
  try {
    s.fill.validate();
    s.material.validate();
    s.measure.validate();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(source + ": " + e.what());
  }
  return s;
}

std::vector<SceneKeyInfo> scene_keys() {
  const Scene defaults = parse_scene("", "defaults", "");
  std::vector<SceneKeyInfo> v;
  for (const Key& k : all_keys()) {
    static const char* const kinds[] = {"number", "integer", "boolean", "string", "choice"};
    v.push_back({k.path(), kinds[int(k.kind)], k.expected, k.path() == "name" ? "the file stem" : k.toml(defaults)});
  }
  return v;
}

std::string scene_value_toml(const Scene& scene, const std::string& key) {
  for (const Key& k : all_keys())
    if (k.path() == key) return k.toml(scene);
  throw std::runtime_error("unknown scene key " + key);
}

SceneOverride parse_override(const std::string& arg) {
  const auto trim = [](std::string s) {
    const auto b = s.find_first_not_of(" \t"), e = s.find_last_not_of(" \t");
    return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
  };
  const auto eq = arg.find('=');
  SceneOverride o;
  if (eq != std::string::npos) o = {trim(arg.substr(0, eq)), trim(arg.substr(eq + 1))};
  if (eq == std::string::npos || o.key.empty())
    throw std::runtime_error("--set " + arg + ": expected KEY=VALUE with KEY a dotted scene key (e.g. time_step.fill=1e-4)");
  return o;
}

std::vector<SceneOverride> parse_overrides(const std::vector<std::string>& args) {
  std::vector<SceneOverride> v;
  for (const auto& a : args) v.push_back(parse_override(a));
  return v;
}

namespace {

const Key& find_key(const SceneOverride& o) {
  for (const Key& k : all_keys())
    if (k.path() == o.key) return k;
  const auto dot = o.key.find('.');
  const std::string table = dot == std::string::npos ? std::string() : o.key.substr(0, dot);
  std::string known;
  for (const Key& k : all_keys())
    if (k.table == table) known += (known.empty() ? "" : ", ") + k.path();
  std::string tables;
  for (const auto& s : sections()) tables += (tables.empty() ? "" : ", ") + ("[" + s + "]");
  const bool in_table = !table.empty() && !known.empty();
  throw std::runtime_error("--set " + o.text() + ": " + o.key + " is not a known scene key (" +
                           (in_table ? "known keys in [" + table + "]: " + known
                                     : "top-level keys: " + (table.empty() ? known : std::string("name, description, seed")) +
                                           "; tables: " + tables) +
                           ")");
}

// The override's value as TOML text of the key's type, checked against the key's range exactly as a
// scene file's value is.
std::string checked_value(const Key& k, const SceneOverride& o) {
  const std::string& v = o.value;
  const std::string where = "--set " + o.text() + ": ";
  std::string repr;
  switch (k.kind) {
    case Kind::number: {
      char* end = nullptr;
      const double d = v.empty() ? 0 : std::strtod(v.c_str(), &end);
      if (v.empty() || end != v.c_str() + v.size())
        throw std::runtime_error(where + "key " + k.path() + " = " + v + " is not a number: expected " + k.expected);
      repr = toml_float(d);
      break;
    }
    case Kind::integer: {
      char* end = nullptr;
      errno = 0;
      const long long i = v.empty() ? 0 : std::strtoll(v.c_str(), &end, 10);
      if (v.empty() || end != v.c_str() + v.size() || errno == ERANGE)
        throw std::runtime_error(where + "key " + k.path() + " = " + v + " is not an integer: expected " + k.expected);
      repr = std::to_string(i);
      break;
    }
    case Kind::boolean:
      if (v != "true" && v != "false")
        throw std::runtime_error(where + "key " + k.path() + " = " + v + " is not a boolean (true or false)");
      repr = v;
      break;
    case Kind::string:
    case Kind::choice: {
      std::string s = v;
      if (s.size() >= 2 && ((s.front() == '"' && s.back() == '"') || (s.front() == '\'' && s.back() == '\'')))
        s = s.substr(1, s.size() - 2);
      repr = toml_string(s);
      break;
    }
  }
  // The scene reader's own check, on a one-key table.
  const std::string snippet = (k.table.empty() ? "" : "[" + k.table + "]\n") + k.name + " = " + repr + "\n";
  const toml::table t = parse_toml(snippet, "--set " + o.text());
  const toml::table* sub = k.table.empty() ? &t : t[k.table].as_table();
  TableReader reader(sub, k.table.empty() ? "" : k.table + ".", where.substr(0, where.size() - 2), false);
  Scene scratch;
  k.read(reader, scratch);
  return repr;
}

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

bool line_sets_key(const std::string& line, const std::string& name) {
  const auto b = line.find_first_not_of(" \t");
  if (b == std::string::npos || line.compare(b, name.size(), name) != 0) return false;
  const auto e = line.find_first_not_of(" \t", b + name.size());
  return e != std::string::npos && line[e] == '=';
}

bool line_is_header(const std::string& line, const std::string& table) {
  const auto b = line.find_first_not_of(" \t");
  if (b == std::string::npos || line[b] != '[' || line.compare(b, 2, "[[") == 0) return false;
  const auto close = line.find(']', b);
  if (close == std::string::npos) return false;
  std::string inner = line.substr(b + 1, close - b - 1);
  inner.erase(0, inner.find_first_not_of(" \t"));
  inner.erase(inner.find_last_not_of(" \t") + 1);
  return inner == table;
}

// `text` with key k set to `repr`: the key's line replaced (or a line added in its table), comments
// kept; when the file is laid out otherwise (inline tables, dotted keys), the whole table written
// anew by toml++. Either way the result parses to `text`'s table with k = repr.
std::string set_key(const std::string& text, const std::string& source, const Key& k, const std::string& repr,
                    const SceneOverride& o) {
  toml::table root = parse_toml(text, source);
  const toml::table value_table = parse_toml("v = " + repr + "\n", "--set " + o.text());
  toml::table expected = root;
  if (k.table.empty()) {
    expected.insert_or_assign(k.name, *value_table.get("v"));
  } else {
    if (!expected[k.table].as_table()) expected.insert_or_assign(k.table, toml::table{});
    expected[k.table].as_table()->insert_or_assign(k.name, *value_table.get("v"));
  }
  std::vector<std::string> lines = split_lines(text);
  const std::string line = k.name + " = " + repr + "  # --set " + o.text();
  const toml::table* table = k.table.empty() ? &root : root[k.table].as_table();
  const toml::node* node = table ? table->get(k.name) : nullptr;
  bool edited = false;
  if (node) {
    const auto& src = node->source();
    const std::size_t l = src.begin.line;
    if (l >= 1 && l == src.end.line && l <= lines.size() && line_sets_key(lines[l - 1], k.name)) {
      lines[l - 1] = line;
      edited = true;
    }
  } else if (k.table.empty()) {
    lines.insert(lines.begin(), line);
    edited = true;
  } else if (table) {
    const std::size_t l = table->source().begin.line;
    if (l >= 1 && l <= lines.size() && line_is_header(lines[l - 1], k.table)) {
      lines.insert(lines.begin() + long(l), line);
      edited = true;
    }
  } else {
    lines.push_back("");
    lines.push_back("[" + k.table + "]");
    lines.push_back(line);
    edited = true;
  }
  if (edited) {
    std::string out;
    for (const auto& l : lines) out += l + "\n";
    try {
      if (toml::parse(out, source) == expected) return out;
    } catch (const toml::parse_error&) {
    }
  }
  std::ostringstream os;
  os << "# " << source << " with --set " << o.text() << " (written anew by janssen: the file's layout could not be edited in place)\n"
     << toml::toml_formatter(expected) << "\n";
  return os.str();
}

}  // namespace

std::string apply_overrides(const std::string& text, const std::string& source,
                            const std::vector<SceneOverride>& overrides) {
  std::string out = text;
  std::set<std::string> seen;
  for (const auto& o : overrides) {
    const Key& k = find_key(o);
    if (!seen.insert(k.path()).second)
      throw std::runtime_error("--set " + o.text() + ": key " + k.path() + " is set more than once");
    out = set_key(out, source, k, checked_value(k, o), o);
  }
  return out;
}

std::string overrides_text(const std::vector<SceneOverride>& overrides) {
  std::string s;
  for (const auto& o : overrides) s += (s.empty() ? "" : " ") + ("--set " + o.text());
  return s;
}

std::vector<std::string> builtin_scene_names() {
  std::vector<std::string> names;
  for (const auto& sc : generated::scenes) names.emplace_back(sc.name);
  return names;
}

const std::string& builtin_scene_text(const std::string& name) {
  static const std::map<std::string, std::string> texts = [] {
    std::map<std::string, std::string> m;
    for (const auto& sc : generated::scenes) m.emplace(sc.name, sc.text);
    return m;
  }();
  auto it = texts.find(name);
  if (it == texts.end()) {
    std::string list;
    for (const auto& [k, _] : texts) list += (list.empty() ? "" : ", ") + k;
    throw std::runtime_error("unknown built-in scene \"" + name + "\" (built-in scenes: " + list + ")");
  }
  return it->second;
}

Scene load_scene(const std::string& name_or_path, const std::vector<SceneOverride>& overrides) {
  std::string text, source, stem;
  for (const auto& sc : generated::scenes)
    if (name_or_path == sc.name) {
      text = sc.text;
      source = "built-in scene " + name_or_path;
      stem = name_or_path;
    }
  if (source.empty()) {
    namespace fs = std::filesystem;
    const fs::path p(name_or_path);
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) {
      std::string list;
      for (const auto& n : builtin_scene_names()) list += (list.empty() ? "" : ", ") + n;
      throw std::runtime_error("--scene " + name_or_path + ": neither a built-in scene (" + list +
                               ") nor a readable file");
    }
    std::ifstream in(p, std::ios::binary);
    std::ostringstream os;
    os << in.rdbuf();
    if (!in && !in.eof()) throw std::runtime_error("--scene " + name_or_path + ": cannot read the file");
    text = os.str();
    source = p.string();
    stem = p.stem().string();
  }
  if (overrides.empty()) return parse_scene(text, source, stem);
  return parse_scene(apply_overrides(text, source, overrides), source + " with " + overrides_text(overrides), stem);
}

}  // namespace janssen::cli
