#include "scene.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "builtin_scenes.hpp"  // generated: janssen::cli::generated::scenes (name, text) pairs
#include "scene_keys.hpp"

namespace janssen::cli {

using namespace scene_detail;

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

bool same_settings(const Scene& a, const Scene& b) {
  for (const Key& k : all_keys())
    if (k.toml(a) != k.toml(b)) return false;
  return true;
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
