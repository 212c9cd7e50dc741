#include "scene.hpp"

#include <cmath>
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
  TableReader(const toml::table* table, std::string prefix, const std::string& source)
      : table_(table), prefix_(std::move(prefix)), source_(source) {}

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
    if (n) os << ":" << n->source().begin.line << ":" << n->source().begin.column;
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
  const std::string& source_;
  std::set<std::string> used_, known_;
};

const double inf = std::numeric_limits<double>::infinity();

}  // namespace

Scene parse_scene(const std::string& text, const std::string& source, const std::string& default_name) {
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << source << ":" << e.source().begin.line << ":" << e.source().begin.column << ": " << e.description();
    throw std::runtime_error(os.str());
  }
  Scene s;
  s.text = text;
  const std::set<std::string> sections = {"silo", "particles", "material", "release", "trigger",
                                          "time_step", "relax", "sleep", "engine", "measure", "output"};
  TableReader top(&root, "", source);
  for (const auto& [k, node] : root) {
    const std::string key(k.str());
    if (sections.count(key) && !node.is_table()) top.fail(&node, key.c_str(), "must be a table [" + key + "]");
  }
  auto sub = [&](const char* name) -> const toml::table* { return root[name].as_table(); };

  s.name = top.string("name", default_name);
  s.description = top.string("description", "");
  auto& f = s.fill;
  f.seed = std::uint64_t(top.integer("seed", 1, 0, std::numeric_limits<std::int64_t>::max()));
  for (const auto& sec : sections) top.allow(sec);
  top.finish();

  {
    TableReader t(sub("silo"), "silo.", source);
    f.half_width = 0.5 * t.number("width", 2 * f.half_width, 0, inf, true, "a width 2R > 0 [m]");
    s.heap = t.choice<bool>("kind", false, {{"silo", false}, {"heap", true}});
    t.finish();
  }
  {
    TableReader t(sub("particles"), "particles.", source);
    f.aspect = t.number("aspect", f.aspect, 1, 100, false, "e = a/b in [1, 100]");
    f.ab_product = t.number("ab", f.ab_product, 0, inf, true, "a b > 0 [m^2]");
    f.particles = std::uint64_t(t.integer("count", std::int64_t(f.particles), 1, 10000000));
    t.finish();
  }
  {
    auto& m = s.material;
    TableReader t(sub("material"), "material.", source);
    m.normal_stiffness = t.number("normal_stiffness", m.normal_stiffness, 0, inf, true, "k > 0 [N/m]");
    m.normal_damping = t.number("normal_damping", m.normal_damping, 0, inf, false, "nu >= 0 [kg/s]");
    m.tangential_ratio = t.number("tangential_ratio", m.tangential_ratio, 0, inf, false, "alpha >= 0");
    m.friction = t.number("friction", m.friction, 0, inf, false, "mu >= 0");
    m.wall_tangential_damping =
        t.number("wall_tangential_damping", m.wall_tangential_damping, 0, inf, false, "a value >= 0 [kg/s]");
    m.mass = t.number("mass", m.mass, 0, inf, true, "m > 0 [kg]");
    m.gravity = t.number("gravity", m.gravity, 0, inf, true, "g > 0 [m/s^2]");
    t.finish();
  }
  {
    TableReader t(sub("release"), "release.", source);
    f.release_gap = t.number("gap", f.release_gap, 1, inf, true, "a gap > 1 (units of a)");
    f.release_jitter = t.number("jitter", f.release_jitter, 0, inf, false, "a value >= 0 (units of a)");
    f.release_speed = t.number("speed", f.release_speed, 0, inf, false, "a value >= 0 [m/s]");
    f.release_spin = t.number("spin", f.release_spin, 0, inf, false, "a value >= 0 [rad/s]");
    f.random_orientation = t.boolean("random_orientation", f.random_orientation);
    f.release_mode = t.choice<silo::ReleaseMode>("mode", f.release_mode,
                                               {{"point", silo::ReleaseMode::point}, {"rain", silo::ReleaseMode::rain}});
    f.release_span = t.number("span", f.release_span, 0, inf, false, "a span >= 0 [m]");
    t.finish();
  }
  {
    TableReader t(sub("trigger"), "trigger.", source);
    f.trigger = t.choice<silo::DropTrigger>("kind", f.trigger,
                                          {{"mean_kinetic_energy", silo::DropTrigger::mean_kinetic_energy},
                                           {"max_kinetic_energy", silo::DropTrigger::max_kinetic_energy},
                                           {"last_particle_at_rest", silo::DropTrigger::last_particle_at_rest}});
    f.ke_per_particle = t.number("ke_per_particle", f.ke_per_particle, 0, inf, true, "a value > 0 [J]");
    f.ke_max = t.number("ke_max", f.ke_max, 0, inf, true, "a value > 0 [J]");
    f.check_interval = t.number("check_interval", f.check_interval, 0, inf, true, "a value > 0 [s]");
    f.min_drop_interval = t.number("min_drop_interval", f.min_drop_interval, 0, inf, false, "a value >= 0 [s]");
    f.max_drop_interval = t.number("max_drop_interval", f.max_drop_interval, 0, inf, true, "a value > 0 [s]");
    t.finish();
  }
  {
    TableReader t(sub("time_step"), "time_step.", source);
    f.fill_time_step = t.number("fill", f.fill_time_step, 0, 1, true, "dt in (0, 1] [s]");
    f.relax_time_step = t.number("relax", f.relax_time_step, 0, 1, true, "dt in (0, 1] [s]");
    f.allow_unstable_time_step = t.boolean("allow_unstable", f.allow_unstable_time_step);
    f.keep_velocities_at_restart = t.boolean("keep_velocities_at_restart", f.keep_velocities_at_restart);
    t.finish();
  }
  {
    TableReader t(sub("relax"), "relax.", source);
    f.relax_ke_per_particle = t.number("ke_per_particle", f.relax_ke_per_particle, 0, inf, true, "a value > 0 [J]");
    f.relax_ke_max = t.number("ke_max", f.relax_ke_max, 0, inf, true, "a value > 0 [J]");
    f.relax_force_ratio = t.number("force_ratio", f.relax_force_ratio, 0, inf, true, "a ratio > 0 (mean |F_i| / m g)");
    f.relax_quiet_checks = std::uint64_t(t.integer("quiet_checks", std::int64_t(f.relax_quiet_checks), 1, 100000000));
    f.relax_quench = t.boolean("quench", f.relax_quench);
    f.relax_min_time = t.number("min_time", f.relax_min_time, 0, inf, false, "a value >= 0 [s]");
    f.relax_max_time = t.number("max_time", f.relax_max_time, 0, inf, true, "a value > 0 [s]");
    t.finish();
  }
  {
    TableReader t(sub("sleep"), "sleep.", source);
    f.sleep = t.boolean("enabled", f.sleep);
    f.sleep_depth = t.number("depth", f.sleep_depth, 0, inf, true, "a depth > 0 (units of a)");
    f.sleep_ke = t.number("ke", f.sleep_ke, 0, inf, true, "a value > 0 [J]");
    f.sleep_force_ratio =
        t.number("force_ratio", f.sleep_force_ratio, 0, inf, false, "a ratio >= 0 (|F_i| / m g; 0: no force test)");
    s.engine.wake_speed = t.number("wake_speed", s.engine.wake_speed, 0, inf, false, "a speed >= 0 [m/s] (0: off)");
    s.engine.wake_force_ratio =
        t.number("wake_force_ratio", s.engine.wake_force_ratio, 0, inf, false, "a ratio >= 0 (|F - F_ref| / m g; 0: off)");
    t.finish();
  }
  {
    auto& e = s.engine;
    TableReader t(sub("engine"), "engine.", source);
    e.integrator = t.choice<md::Integrator>("integrator", e.integrator,
                                            {{"velocity_verlet", md::Integrator::velocity_verlet},
                                             {"symplectic_euler", md::Integrator::symplectic_euler},
                                             {"explicit_euler", md::Integrator::explicit_euler}});
    e.tangential_slip = t.choice<md::TangentialSlip>(
        "tangential_slip", e.tangential_slip,
        {{"reset_to_cap", md::TangentialSlip::reset_to_cap}, {"no_reset", md::TangentialSlip::no_reset}});
    e.ellipse_force = t.choice<md::EllipseForce>(
        "ellipse_force", e.ellipse_force,
        {{"contact_normal", md::EllipseForce::contact_normal}, {"line_of_centres", md::EllipseForce::line_of_centres}});
    e.neighbour_skin = t.number("neighbour_skin", e.neighbour_skin, 0, inf, true, "a skin > 0 [m]");
    e.clamp_attractive_normal_force = t.boolean("clamp_attractive_normal_force", e.clamp_attractive_normal_force);
    e.max_time_step_fraction =
        t.number("max_time_step_fraction", e.max_time_step_fraction, 0, 1, true, "a fraction in (0, 1]");
    t.finish();
  }
  {
    TableReader t(sub("measure"), "measure.", source);
    s.measure_wall_contacts = t.boolean("wall_contacts", s.measure_wall_contacts);
    s.measure_sections = t.boolean("sections", s.measure_sections);
    s.measure.section_spacing =
        t.number("section_spacing", s.measure.section_spacing, 0, inf, true, "a step > 0 (units of R)");
    s.measure.love_weber_slab =
        t.number("love_weber_slab", s.measure.love_weber_slab, 0, inf, true, "a height > 0 (units of R)");
    s.measure_stress_field = t.boolean("stress_field", s.measure_stress_field);
    s.cg_kernel = t.choice<silo::CgKernel>("cg_kernel", s.cg_kernel,
                                         {{"gaussian", silo::CgKernel::gaussian}, {"lucy", silo::CgKernel::lucy}});
    s.cg_width = t.number("cg_width", s.cg_width, 0, 1000, true, "a width in (0, 1000] (particle sizes)");
    s.grid_spacing = t.number("grid_spacing", s.grid_spacing, 0, inf, true, "a step > 0 (units of R)");
    t.finish();
  }
  {
    TableReader t(sub("output"), "output.", source);
    s.checkpoint_every = t.number("checkpoint_every", s.checkpoint_every, 0, inf, false, "a value >= 0 [s]");
    t.finish();
  }
  // Cross-field constraints (reported by the library's validate, naming the field).
  try {
    f.validate();
    s.material.validate();
    s.measure.validate();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(source + ": " + e.what());
  }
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

Scene load_scene(const std::string& name_or_path) {
  for (const auto& sc : generated::scenes)
    if (name_or_path == sc.name) return parse_scene(sc.text, "built-in scene " + name_or_path, name_or_path);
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
  return parse_scene(os.str(), p.string(), p.stem().string());
}

}  // namespace janssen::cli
