// The scene key tables: every key of the scene files is written once, here (docs/architecture.md,
// "Scenes and overrides").
#include "scene_keys.hpp"

#include <cmath>
#include <limits>

namespace janssen::cli::scene_detail {

std::string num(double v) {
  for (int p = 15; p <= 17; ++p) {
    std::ostringstream os;
    os.precision(p);
    os << v;
    if (p == 17 || std::stod(os.str()) == v) return os.str();
  }
  return {};
}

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

namespace {

const double inf = std::numeric_limits<double>::infinity();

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
      integer("release", "sources", JANSSEN_SCENE_FIELD(fill.release_sources), 1, 100000),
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

}  // namespace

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

}  // namespace janssen::cli::scene_detail
