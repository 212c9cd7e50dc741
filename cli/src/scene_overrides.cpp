// Scene overrides (--set KEY=VALUE): each checked as a scene file's value is, then written into the
// scene's TOML text with its comments kept.
#include <cerrno>
#include <cstdlib>
#include <set>
#include <sstream>
#include <stdexcept>

#include "scene.hpp"
#include "scene_keys.hpp"

namespace janssen::cli {

using namespace scene_detail;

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

}  // namespace janssen::cli
