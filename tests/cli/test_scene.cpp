// Scene files: built-in scenes, defaults, and errors naming key, value and position.
#include <catch2/catch.hpp>

#include <cmath>
#include <map>
#include <set>
#include <string>

#include "scene.hpp"

using namespace janssen::cli;

TEST_CASE("scene: every built-in scene parses and matches the paper's Table 1", "[md]") {
  struct Row {
    const char* name;
    double e;
    std::uint64_t n;
    double width;
  };
  const Row table[] = {{"paper-e1.00", 1.00, 2601, 0.40},  {"paper-e1.04", 1.04, 2067, 0.4080},
                       {"paper-e1.21", 1.21, 2495, 0.396}, {"paper-e2.25", 2.25, 2115, 0.420},
                       {"paper-e3.00", 3.00, 1889, 0.4157}, {"paper-e4.00", 4.00, 1598, 0.40}};
  for (const auto& row : table) {
    const Scene s = load_scene(row.name);
    CHECK(s.name == row.name);
    CHECK(s.fill.aspect == row.e);
    CHECK(s.fill.particles == row.n);
    CHECK(2 * s.fill.half_width == Approx(row.width).epsilon(1e-15));
    CHECK(s.fill.ab_product == 1e-4);
    CHECK(s.material.normal_stiffness == 1.8e5);
    CHECK(s.material.friction == 0.9);
  }
  const Scene q = load_scene("quick");
  CHECK(q.fill.aspect == 2.25);
  CHECK(q.fill.particles == 600);
  CHECK(2 * q.fill.half_width == Approx(0.2).epsilon(1e-15));
  const Scene t = load_scene("tiny");
  CHECK(t.fill.particles < 100);
  CHECK(builtin_scene_names().size() == 18);
}

TEST_CASE("scene: an empty scene takes every default", "[md]") {
  const Scene s = parse_scene("", "empty.toml", "empty");
  const janssen::silo::SiloFillOptions d;
  CHECK(s.name == "empty");
  CHECK(s.fill.particles == d.particles);
  CHECK(s.fill.half_width == d.half_width);
  CHECK(s.fill.fill_time_step == d.fill_time_step);
  CHECK(s.fill.trigger == d.trigger);
  CHECK(s.fill.seed == 1);
  CHECK(s.checkpoint_every == 0);
  CHECK(s.measure.section_spacing == janssen::silo::MeasureOptions{}.section_spacing);
}

TEST_CASE("scene: an unknown key is an error naming the key and its position", "[md]") {
  CHECK_THROWS_WITH(parse_scene("[trigger]\nke_maxx = 1e-6\n", "s.toml", "s"),
                    Catch::Contains("s.toml:2:1") && Catch::Contains("trigger.ke_maxx") && Catch::Contains("not a known key"));
  CHECK_THROWS_WITH(parse_scene("sead = 3\n", "s.toml", "s"), Catch::Contains("key sead"));
  CHECK_THROWS_WITH(parse_scene("[silos]\nwidth = 1\n", "s.toml", "s"), Catch::Contains("key silos"));
}

TEST_CASE("scene: out-of-range and mistyped values are errors naming key and value", "[md]") {
  CHECK_THROWS_WITH(parse_scene("[particles]\naspect = 0.5\n", "s.toml", "s"),
                    Catch::Contains("particles.aspect = 0.5") && Catch::Contains("out of range"));
  CHECK_THROWS_WITH(parse_scene("[particles]\ncount = 0\n", "s.toml", "s"), Catch::Contains("particles.count = 0"));
  CHECK_THROWS_WITH(parse_scene("[particles]\ncount = 1.5\n", "s.toml", "s"),
                    Catch::Contains("particles.count") && Catch::Contains("not an integer"));
  CHECK_THROWS_WITH(parse_scene("[time_step]\nfill = -1e-5\n", "s.toml", "s"), Catch::Contains("time_step.fill = -1e-05"));
  CHECK_THROWS_WITH(parse_scene("[trigger]\nkind = \"sometimes\"\n", "s.toml", "s"),
                    Catch::Contains("trigger.kind = \"sometimes\"") && Catch::Contains("max_kinetic_energy"));
  CHECK_THROWS_WITH(parse_scene("[release]\nrandom_orientation = 1\n", "s.toml", "s"),
                    Catch::Contains("release.random_orientation") && Catch::Contains("boolean"));
  CHECK_THROWS_WITH(parse_scene("silo = 3\n", "s.toml", "s"), Catch::Contains("must be a table"));
  // Cross-field constraint reported by the library's validate().
  CHECK_THROWS_WITH(parse_scene("[silo]\nwidth = 0.01\n", "s.toml", "s"), Catch::Contains("half_width"));
}

TEST_CASE("scene: TOML syntax errors name the file, line and column", "[md]") {
  CHECK_THROWS_WITH(parse_scene("seed = 1\n[silo\n", "broken.toml", "b"), Catch::Contains("broken.toml:2:"));
  CHECK_THROWS_WITH(load_scene("no-such-scene"), Catch::Contains("no-such-scene") && Catch::Contains("quick"));
}

TEST_CASE("scene: the [sleep] table sets the fill's sleep rule and the engine's wake rules", "[md]") {
  const Scene d = parse_scene("", "s.toml", "s");
  CHECK(!d.fill.sleep);
  CHECK(d.engine.wake_speed == janssen::md::Options{}.wake_speed);
  const Scene s = parse_scene("[sleep]\nenabled = true\ndepth = 6\nke = 2e-8\nforce_ratio = 0.1\nwake_speed = 0.02\n"
                              "wake_force_ratio = 0.3\n", "s.toml", "s");
  CHECK(s.fill.sleep);
  CHECK(s.fill.sleep_depth == 6);
  CHECK(s.fill.sleep_ke == 2e-8);
  CHECK(s.fill.sleep_force_ratio == 0.1);
  CHECK(s.engine.wake_speed == 0.02);
  CHECK(s.engine.wake_force_ratio == 0.3);
  // On only where validated (docs/md.md, "Sleeping particles"): with both force rules, for the
  // aspect ratio and fill time step of the validation runs (e = 2.25 at 4e-5 s), at the size
  // validated (600 particles: `quick`); off at paper size, where it moved mu_m (docs/studies.md,
  // "Sleeping at paper size").
  const std::map<double, double> validated_dt{{2.25, 4e-5}};
  for (const auto& name : builtin_scene_names()) {
    const Scene b = load_scene(name);
    const bool validated = name == "quick";
    if (validated) CHECK(b.fill.particles <= 600);
    CHECK(b.fill.sleep == validated);
    if (validated) {
      const auto it = validated_dt.find(b.fill.aspect);
      REQUIRE(it != validated_dt.end());
      CHECK(b.fill.fill_time_step <= it->second);
      CHECK(b.fill.sleep_force_ratio > 0);
      CHECK(b.engine.wake_force_ratio > 0);
    }
  }
  CHECK_THROWS_WITH(parse_scene("[sleep]\ndepth = 0\n", "s.toml", "s"), Catch::Contains("sleep.depth = 0"));
  CHECK_THROWS_WITH(parse_scene("[sleep]\nwake_speed = -1\n", "s.toml", "s"), Catch::Contains("sleep.wake_speed = -1"));
  CHECK_THROWS_WITH(parse_scene("[sleep]\nsleepy = 1\n", "s.toml", "s"), Catch::Contains("sleep.sleepy"));
}

TEST_CASE("scene: --set overrides any key by its dotted path, read with the key's type", "[md]") {
  const Scene s = load_scene("tiny", parse_overrides({"engine.integrator=explicit_euler", "time_step.fill=1e-4",
                                                      "sleep.enabled=true", "particles.count=12", "seed=7",
                                                      "trigger.kind=\"max_kinetic_energy\"", "silo.width=0.1"}));
  CHECK(s.engine.integrator == janssen::md::Integrator::explicit_euler);
  CHECK(s.fill.fill_time_step == 1e-4);
  CHECK(s.fill.sleep);
  CHECK(s.fill.particles == 12);
  CHECK(s.fill.seed == 7);
  CHECK(s.fill.trigger == janssen::silo::DropTrigger::max_kinetic_energy);
  CHECK(s.fill.half_width == 0.05);
  // The effective text is the scene file with those lines replaced, and reads back to the same scene.
  CHECK(s.text.find("fill = 0.0001  # --set time_step.fill=1e-4") != std::string::npos);
  CHECK(s.text.find("# Tiny scene for end-to-end tests") != std::string::npos);
  const Scene again = parse_scene(s.text, "effective.toml", "tiny");
  for (const auto& k : scene_keys()) CHECK(scene_value_toml(again, k.path) == scene_value_toml(s, k.path));
  // No overrides: the text as written (fills and their checkpoints stay valid).
  CHECK(load_scene("tiny").text == builtin_scene_text("tiny"));
}

TEST_CASE("scene: --set adds a key missing from the file to its table, or the table", "[md]") {
  const std::string text = "seed = 3\n[silo]\nwidth = 0.3\n";
  const std::string out = apply_overrides(text, "s.toml", parse_overrides({"silo.width=0.2", "particles.aspect=2", "name=x"}));
  const Scene s = parse_scene(out, "s.toml", "s");
  CHECK(s.fill.half_width == 0.1);
  CHECK(s.fill.aspect == 2);
  CHECK(s.name == "x");
  CHECK(s.fill.seed == 3);
  // A layout the line edit cannot handle (an inline table) is written anew, with the same meaning.
  const Scene inl = parse_scene(apply_overrides("silo = {width = 0.3}\n", "i.toml", parse_overrides({"silo.width=0.2"})),
                                "i.toml", "i");
  CHECK(inl.fill.half_width == 0.1);
}

TEST_CASE("scene: a bad --set names the key and the value, as a bad scene file does", "[md]") {
  auto set = [](const std::string& arg) { return load_scene("tiny", parse_overrides({arg})); };
  CHECK_THROWS_WITH(set("time_step.fil=1e-4"),
                    Catch::Contains("--set time_step.fil=1e-4") && Catch::Contains("not a known scene key") &&
                        Catch::Contains("time_step.fill"));
  CHECK_THROWS_WITH(set("nosuch.key=1"), Catch::Contains("nosuch.key") && Catch::Contains("[time_step]"));
  CHECK_THROWS_WITH(set("time_step.fill=-1"),
                    Catch::Contains("time_step.fill = -1") && Catch::Contains("out of range") && Catch::Contains("(0, 1]"));
  CHECK_THROWS_WITH(set("time_step.fill=fast"), Catch::Contains("time_step.fill = fast") && Catch::Contains("not a number"));
  CHECK_THROWS_WITH(set("particles.count=2.5"), Catch::Contains("particles.count = 2.5") && Catch::Contains("not an integer"));
  CHECK_THROWS_WITH(set("sleep.enabled=yes"), Catch::Contains("sleep.enabled = yes") && Catch::Contains("boolean"));
  CHECK_THROWS_WITH(set("engine.integrator=rk4"),
                    Catch::Contains("engine.integrator = \"rk4\"") && Catch::Contains("explicit_euler"));
  CHECK_THROWS_WITH(set("silo.width=0.01"), Catch::Contains("with --set silo.width=0.01") && Catch::Contains("half_width"));
  CHECK_THROWS_WITH(set("time_step.fill"), Catch::Contains("expected KEY=VALUE"));
  CHECK_THROWS_WITH(load_scene("tiny", parse_overrides({"seed=1", "seed=2"})), Catch::Contains("more than once"));
}

TEST_CASE("scene: every key of the option tables has a type, a constraint and a default that --set accepts",
          "[md]") {
  const auto keys = scene_keys();
  CHECK(keys.size() == 68);
  std::set<std::string> paths;
  const Scene d = parse_scene("", "d.toml", "d");
  for (const auto& k : keys) {
    CHECK(paths.insert(k.path).second);
    CHECK(!k.type.empty());
    CHECK(!k.expected.empty());
    if (k.path == "name") continue;
    // Setting every key to its default value gives the default scene.
    const Scene s =
        parse_scene(apply_overrides("", "d.toml", parse_overrides({k.path + "=" + k.default_value})), "d.toml", "d");
    CHECK(scene_value_toml(s, k.path) == scene_value_toml(d, k.path));
  }
}

TEST_CASE("scene: the paper-literal scenes differ from paper-eX only in the documented numerics", "[md]") {
  const std::set<std::string> documented = {"name", "description", "time_step.fill", "time_step.allow_unstable",
                                            "time_step.keep_velocities_at_restart", "relax.quench", "sleep.enabled",
                                            "engine.integrator", "engine.tangential_slip"};
  for (const char* e : {"1.00", "1.04", "1.21", "2.25", "3.00", "4.00"}) {
    const Scene lit = load_scene(std::string("paper-literal-e") + e), conv = load_scene(std::string("paper-e") + e);
    CHECK(lit.name == std::string("paper-literal-e") + e);
    std::set<std::string> differ;
    for (const auto& k : scene_keys())
      if (scene_value_toml(lit, k.path) != scene_value_toml(conv, k.path)) differ.insert(k.path);
    for (const auto& k : differ) CHECK(documented.count(k) == 1);
    CHECK(lit.fill.fill_time_step == 1e-4);
    CHECK(lit.fill.relax_time_step == 1e-5);
    CHECK(lit.fill.allow_unstable_time_step);
    CHECK(!lit.fill.keep_velocities_at_restart);
    CHECK(!lit.fill.relax_quench);
    CHECK(!lit.fill.sleep);
    CHECK(lit.engine.integrator == janssen::md::Integrator::explicit_euler);
    CHECK(lit.engine.tangential_slip == janssen::md::TangentialSlip::no_reset);
  }
}

TEST_CASE("scene: same_settings ignores comments and keys at their defaults, not a changed value", "[md]") {
  using janssen::cli::parse_scene;
  using janssen::cli::same_settings;
  const std::string base = "[particles]\ncount = 40\n";
  const auto a = parse_scene(base, "a", "s");
  CHECK(same_settings(a, parse_scene("# a comment\n[particles]  # table\ncount = 40  # N\n", "b", "s")));
  CHECK(same_settings(a, parse_scene(base + "aspect = 1.0\n[silo]\nkind = \"silo\"\n", "c", "s")));
  CHECK_FALSE(same_settings(a, parse_scene("[particles]\ncount = 41\n", "d", "s")));
  CHECK_FALSE(same_settings(a, parse_scene(base + "[engine]\nintegrator = \"explicit_euler\"\n", "e", "s")));
  CHECK_FALSE(same_settings(a, parse_scene(base, "f", "other name")));
}
