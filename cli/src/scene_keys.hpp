#pragma once
// The scene key table behind scene.cpp: one Key per TOML key of a scene file (its table, name, type,
// constraint, reader and TOML writer), and the typed reader of one TOML table that checks ranges.
// Private to the command line (cli/src).
#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "scene.hpp"

namespace janssen::cli::scene_detail {

// Shortest of 15..17 significant digits that reads back as v.
std::string num(double v);
// A double as a TOML float (always with a '.' or an exponent, so it reads back as a float).
std::string toml_float(double v);
std::string toml_string(const std::string& v);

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

// Every key, in reading order (within a TOML table, the order of the option tables).
const std::vector<Key>& all_keys();
// The TOML tables of a scene file, in reading order.
const std::vector<std::string>& sections();
// toml::parse with the error as "source:line:column: what".
toml::table parse_toml(const std::string& text, const std::string& source);

}  // namespace janssen::cli::scene_detail
