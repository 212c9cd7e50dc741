#pragma once
// Scenes: one TOML file describes a silo filling (silo, particles, material, drip protocol, engine
// readings, measurements, outputs). Every key has a default (documented in the built-in scenes under
// cli/scenes/ and in docs/hdf5.md); unknown keys, wrong types and out-of-range values are
// errors naming the key, the value and the file position.
#include <cstdint>
#include <string>
#include <vector>

#include "janssen/md/material.hpp"
#include "janssen/silo/measure.hpp"
#include "janssen/md/options.hpp"
#include "janssen/silo/silo_fill.hpp"
#include "janssen/silo/stress_field.hpp"

namespace janssen::cli {

struct Scene {
  std::string name;          // `name` key (default: the file stem or built-in name)
  std::string description;
  std::string text;          // the TOML source as read (stored in filling.h5)
  silo::SiloFillOptions fill;  // silo, particles, seed, release, trigger, time steps, relaxation
  md::Material material;
  md::Options engine;        // integrator, slip, ellipse force, skin (time step/threads set by the fill)
  silo::MeasureOptions measure;
  bool measure_wall_contacts = true;  // [measure] wall_contacts
  bool measure_sections = true;       // [measure] sections
  bool heap = false;                  // [silo] kind = "heap": an open heap on the floor (walls far away)
  bool measure_stress_field = false;  // [measure] stress_field: coarse-grained fields (docs/fields.md)
  silo::CgKernel cg_kernel = silo::CgKernel::gaussian;  // [measure] cg_kernel
  double cg_width = 1.0;              // [measure] cg_width: kernel sd w in particle sizes d = 2 sqrt(a b)
  double grid_spacing = 0.05;         // [measure] grid_spacing: field grid step, units of R (a heap: of L)
  double checkpoint_every = 0;        // [output] checkpoint_every: wall seconds between checkpoints, 0 = off
};

// Parses scene text; `source` names it in error messages (file path or "built-in scene NAME").
// Throws std::runtime_error "SOURCE:LINE:COLUMN: key K = V ..." for every invalid entry.
Scene parse_scene(const std::string& text, const std::string& source, const std::string& default_name);

// Names of the built-in scenes (paper-e1.00 ... paper-e4.00, quick, tiny).
std::vector<std::string> builtin_scene_names();
// The embedded TOML text of a built-in scene; std::runtime_error listing the names if unknown.
const std::string& builtin_scene_text(const std::string& name);

// `--set KEY=VALUE`: a scene key by its dotted TOML path (`time_step.fill`, `engine.integrator`,
// `seed`) and a value, read with the key's type (number, integer, true/false, a name; quotes optional).
struct SceneOverride {
  std::string key, value;
  std::string text() const { return key + "=" + value; }
};
// Splits "KEY=VALUE" (spaces around either trimmed); std::runtime_error naming `arg` without '='.
SceneOverride parse_override(const std::string& arg);
std::vector<SceneOverride> parse_overrides(const std::vector<std::string>& args);
// "--set K1=V1 --set K2=V2" (empty for none).
std::string overrides_text(const std::vector<SceneOverride>& overrides);

// The effective scene text: `text` with each override applied in turn, each checked as a scene
// file's value is (unknown key, wrong type, out of range, a key set twice: std::runtime_error
// "--set KEY=VALUE: ..." naming key and value). The key's line is replaced by
// `KEY = VALUE  # --set KEY=VALUE` (or added to its table), every other line kept; `text` itself
// when there are no overrides.
std::string apply_overrides(const std::string& text, const std::string& source,
                            const std::vector<SceneOverride>& overrides);

// `--scene NAME|file.toml`: a built-in name, else a path to a TOML file (must exist), with the
// overrides applied (Scene::text is then the effective text; cross-field errors name the source
// "SCENE with --set ...").
Scene load_scene(const std::string& name_or_path, const std::vector<SceneOverride>& overrides = {});

// Every scene key (one table per options struct in scene.cpp drives the reader, the range checks
// and --set): dotted path, type, the constraint on its value, the default as TOML.
struct SceneKeyInfo {
  std::string path, type, expected, default_value;
};
std::vector<SceneKeyInfo> scene_keys();
// The value of `key` (a dotted path) in `scene`, as TOML; std::runtime_error for an unknown key.
std::string scene_value_toml(const Scene& scene, const std::string& key);

// True when every scene key has the same value in a and b (comments, layout and keys left at their
// defaults do not count).
bool same_settings(const Scene& a, const Scene& b);

}  // namespace janssen::cli
