#include "study.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "cli_common.hpp"
#include "ensemble_analysis.hpp"
#include "janssen/estimation/comparison.hpp"
#include "janssen/estimation/ensemble.hpp"
#include "janssen/silo/measure.hpp"
#include "janssen/silo/state_io.hpp"
#include "pipeline_stages.hpp"

namespace janssen::cli {

namespace fs = std::filesystem;

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

nlohmann::json jnum(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }
double json_or_nan(const nlohmann::json& j, const std::string& key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : kNaN;
}
std::string num(double v) { return std::isfinite(v) ? format_double(v) : std::string("nan"); }

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> v;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, sep);) v.push_back(item);
  if (!s.empty() && s.back() == sep) v.emplace_back();
  return v;
}

// The estimates read from estimates.json (pooled by the ensemble's pooling), then the filling's own quantities.
const char* const kEstimates[] = {"kappa_K", "I_K", "mu_m", "mu_I", "alpha", "I_K_grain"};

// A realization's numbers: the estimates (nan when not estimated) and the filling quantities.
struct RealizationValues {
  bool complete = false, estimated = false, relaxed = false;
  std::map<std::string, double> value, se;
};

// Filling quantities of a complete realization (units in docs/studies.md).
void filling_quantities(const fs::path& dir, const Scene& scene, RealizationValues& r) {
  const silo::ProfilesRecord prof = silo::read_profiles((dir / "profiles.h5").string());
  const silo::Measurement& m = prof.measurement;
  const double W = m.total_weight, R = m.half_width;
  r.value["walls_share"] = (m.wall_shear_left + m.wall_shear_right) / W;
  r.value["floor_share"] = m.floor_load / W;
  r.value["packing_fraction"] = m.packing_fraction;
  double floor_layer = 0;  // wall shear carried in the bottom 2 R
  for (const auto& c : m.wall_contacts)
    if (c.height < 2 * R) floor_layer += c.shear;
  r.value["floor_layer_wall_share"] = floor_layer / W;
  const silo::DimensionlessProfiles d = silo::dimensionless(m);
  r.value["S_floor"] = d.sections.empty() ? kNaN : d.sections.back().S;
  const silo::FillingRecord rec = silo::read_filling((dir / "filling.h5").string());
  r.relaxed = rec.progress.relaxed;
  double b_min = std::numeric_limits<double>::infinity();
  for (double b : rec.state.particles.b) b_min = std::min(b_min, b);
  const md::System sys = silo::system_at_state(rec, scene.engine);
  double overlap = 0;
  for (const md::Contact& c : sys.contacts()) overlap = std::max(overlap, c.overlap);
  r.value["max_overlap_over_b"] = overlap / b_min;
  r.value["fill_cpu_seconds"] = kNaN;
  std::ifstream in(dir / "stages.json");
  try {
    const auto j = nlohmann::json::parse(in);
    const double cpu = j.at("stages").at("fill").value("cpu_seconds", 0.0);
    if (cpu > 0) r.value["fill_cpu_seconds"] = cpu;
  } catch (const std::exception&) {
  }
}

RealizationValues read_realization(const fs::path& dir, const Scene& scene) {
  RealizationValues r;
  for (const char* q : kEstimates) r.value[q] = r.se[q] = kNaN;
  if (!fs::exists(dir / "estimates.json") || !fs::exists(dir / "profiles.h5") || !fs::exists(dir / "filling.h5"))
    return r;
  nlohmann::json est;
  {
    std::ifstream in(dir / "estimates.json");
    try {
      est = nlohmann::json::parse(in);
    } catch (const std::exception&) {
      return r;
    }
  }
  r.complete = true;
  r.estimated = est.value("termination", std::string("failure")) != "failure";
  if (r.estimated)
    for (const char* q : kEstimates) {
      r.value[q] = json_or_nan(est, q);
      r.se[q] = json_or_nan(est, std::string(q) + "_se");
    }
  filling_quantities(dir, scene, r);
  return r;
}

// The settings' values as JSON of their type (number, integer, boolean, string).
nlohmann::json settings_json(const StudyLevel& level, const Scene& scene) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& o : level.settings) {
    const std::string repr = scene_value_toml(scene, o.key);
    try {
      const toml::table t = toml::parse("v = " + repr);
      const toml::node& n = *t.get("v");
      if (auto i = n.as_integer()) j[o.key] = i->get();
      else if (auto f = n.as_floating_point()) j[o.key] = f->get();
      else if (auto b = n.as_boolean()) j[o.key] = b->get();
      else if (auto s = n.as_string()) j[o.key] = s->get();
      else j[o.key] = o.value;
    } catch (const std::exception&) {
      j[o.key] = o.value;
    }
  }
  return j;
}

void write_text(const fs::path& path, const std::function<void(std::ostream&)>& body) {
  write_file_atomically(path, true, body);
}

}  // namespace

const std::vector<std::string>& study_quantities() {
  static const std::vector<std::string> q = {"kappa_K", "I_K", "mu_m", "mu_I", "alpha", "I_K_grain",
                                             "walls_share", "floor_share", "packing_fraction", "max_overlap_over_b",
                                             "S_floor", "floor_layer_wall_share", "fill_cpu_seconds"};
  return q;
}

StudyFactor parse_vary(const std::string& arg) {
  const auto eq = arg.find('=');
  if (eq == std::string::npos || eq == 0)
    throw std::runtime_error("--vary " + arg + ": expected KEY=v1,v2,... with KEY a dotted scene key");
  StudyFactor f;
  f.key = arg.substr(0, eq);
  f.values = split(arg.substr(eq + 1), ',');
  std::set<std::string> seen;
  for (const auto& v : f.values) {
    if (v.empty()) throw std::runtime_error("--vary " + arg + ": an empty value in the list");
    if (!seen.insert(v).second) throw std::runtime_error("--vary " + arg + ": value " + v + " is listed twice");
  }
  if (f.values.empty()) throw std::runtime_error("--vary " + arg + ": no values");
  return f;
}

std::string level_folder_name(const std::string& name) {
  std::string s;
  for (char c : name)
    s += (std::isalnum(static_cast<unsigned char>(c)) || std::string("._=,+-").find(c) != std::string::npos) ? c : '_';
  if (s.size() > 120) s = s.substr(0, 100) + "-" + Fingerprint().add(name).hex();
  return s;
}

std::vector<StudyLevel> study_levels(const std::vector<StudyFactor>& factors, StudyDesign design) {
  if (factors.empty()) throw std::runtime_error("--vary: at least one factor is needed");
  std::set<std::string> keys;
  for (const auto& f : factors)
    if (!keys.insert(f.key).second) throw std::runtime_error("--vary " + f.key + ": the key is varied twice");
  auto make = [](std::vector<SceneOverride> settings, std::string factor, bool name_all) {
    StudyLevel l;
    for (const auto& o : settings)
      if (name_all || o.key == factor) l.name += (l.name.empty() ? "" : ",") + o.text();
    l.folder = level_folder_name(l.name);
    l.factor = std::move(factor);
    l.settings = std::move(settings);
    return l;
  };
  std::vector<StudyLevel> levels;
  if (design == StudyDesign::factorial) {
    std::vector<std::size_t> idx(factors.size(), 0);
    while (true) {
      std::vector<SceneOverride> s;
      for (std::size_t k = 0; k < factors.size(); ++k) s.push_back({factors[k].key, factors[k].values[idx[k]]});
      levels.push_back(make(s, "", true));
      std::size_t k = factors.size();
      while (k > 0 && ++idx[k - 1] == factors[k - 1].values.size()) idx[--k] = 0;  // last key varies fastest
      if (k == 0) break;
    }
  } else {
    std::vector<SceneOverride> base;
    for (const auto& f : factors) base.push_back({f.key, f.values[0]});
    levels.push_back(make(base, "", true));
    for (std::size_t k = 0; k < factors.size(); ++k)
      for (std::size_t v = 1; v < factors[k].values.size(); ++v) {
        auto s = base;
        s[k].value = factors[k].values[v];
        levels.push_back(make(s, factors[k].key, false));
      }
  }
  std::set<std::string> folders;
  for (const auto& l : levels)
    if (!folders.insert(l.folder).second)
      throw std::runtime_error("--vary: two levels would share the folder levels/" + l.folder);
  return levels;
}

// Over 80 lines: one pass over the levels and the quantities that builds study.json and its tables in file order.
nlohmann::json analyse_study(const StudyInput& in) {
  const int R = in.realizations;
  const std::size_t L = in.levels.size();
  std::vector<std::vector<RealizationValues>> values(L, std::vector<RealizationValues>(std::size_t(R)));
  nlohmann::json j;
  j["scene"] = in.scene_name;
  j["realizations"] = R;
  j["design"] = in.design == StudyDesign::factorial ? "factorial" : "oat";
  j["command"] = in.command;
  j["baseline"] = in.levels.front().name;
  j["factors"] = nlohmann::json::array();
  for (const auto& f : in.factors) j["factors"].push_back({{"key", f.key}, {"values", f.values}});
  j["seed_rule"] = "realization i has seed Philox4x64-10(key = {scene seed, 0x454E53454D424C45}, counter = {i, 0, 0, 0})[0] >> 1 "
                   "at every level (common random numbers)";
  j["levels"] = nlohmann::json::array();
  EnsembleAnalysisOptions analysis;
  for (std::size_t l = 0; l < L; ++l) {
    const StudyLevel& level = in.levels[l];
    const fs::path dir = in.out / "levels" / level.folder;
    nlohmann::json lj;
    lj["name"] = level.name;
    lj["folder"] = "levels/" + level.folder;
    lj["settings"] = settings_json(level, in.scenes[l]);
    if (!level.factor.empty()) lj["factor"] = level.factor;
    // Per-realization values and the failures of this run or earlier runs.
    nlohmann::json failures = nlohmann::json::array(), unestimated = nlohmann::json::array();
    std::map<int, std::string> failed;
    for (std::size_t k = 0; k < in.outcomes.size(); ++k)
      if (in.outcome_levels[k] == level.name && !in.outcomes[k].ok) failed[in.outcomes[k].index] = in.outcomes[k].message;
    int complete = 0, ok = 0, relaxed = 0;
    for (int i = 0; i < R; ++i) {
      RealizationValues& r = values[l][std::size_t(i)];
      const fs::path rdir = realization_dir(dir, i);
      if (!failed.count(i)) {
        try {
          r = read_realization(rdir, in.scenes[l]);
        } catch (const std::exception& e) {
          failed[i] = std::string("cannot read its outputs: ") + e.what();
          r = RealizationValues{};
        }
        if (!r.complete && !failed.count(i)) failed[i] = "not complete";
      }
      if (failed.count(i)) {
        r = RealizationValues{};
        for (const char* q : kEstimates) r.value[q] = r.se[q] = kNaN;
        failures.push_back({{"realization", i}, {"message", failed[i]}});
        continue;
      }
      ++complete;
      ok += r.estimated ? 1 : 0;
      relaxed += r.relaxed ? 1 : 0;
      if (!r.estimated) unestimated.push_back(i);
    }
    lj["ok"] = ok;
    lj["complete"] = complete;
    lj["failed"] = int(failures.size());
    lj["failures"] = failures;
    lj["unestimated"] = unestimated;
    lj["relaxed"] = relaxed;
    // The level as an ensemble (its own files in its folder); its pooling gives the estimates' pooled values.
    std::map<std::string, PooledEstimate> pooled;
    if (complete > 0) {
      try {
        const EnsembleSummary sum = analyse_ensemble(dir, in.scenes[l], R, analysis);
        write_ensemble_markdown(dir, in.scenes[l], R, sum, analysis, in.command + "  (level " + level.name + ")", {},
                                "Figures: see the study's figures (study.md).");
        for (const auto& p : sum.pooled) pooled[p.name] = p;
      } catch (const std::exception& e) {
        lj["note"] = std::string("ensemble analysis failed: ") + e.what();
      }
    }
    nlohmann::json pj = nlohmann::json::object();
    for (const auto& q : study_quantities()) {
      std::vector<double> v, s;
      bool any = false;
      for (const auto& r : values[l]) {
        const auto it = r.value.find(q);
        v.push_back(it == r.value.end() ? kNaN : it->second);
        const auto is = r.se.find(q);
        s.push_back(is == r.se.end() ? kNaN : is->second);
        any = any || std::isfinite(v.back());
      }
      if (q == "I_K_grain" && !any) continue;  // estimates.json without I_K_grain
      const PooledEstimate p = pooled.count(q) ? pooled[q] : estimation::pool_estimates(q, v, s);
      pj[q] = {{"value", jnum(p.mean)}, {"se", jnum(p.se)}, {"n", p.n}, {"sd", jnum(p.sd)}};
    }
    lj["pooled"] = pj;
    j["levels"].push_back(lj);
  }

  // Paired comparisons with the baseline, Holm over every test of the study (the CPU time is reported, not tested).
  struct Row {
    std::size_t level;
    std::string quantity;
    estimation::PairedDifference d;
  };
  std::vector<Row> rows;
  for (std::size_t l = 1; l < L; ++l)
    for (const auto& q : study_quantities()) {
      if (q == "fill_cpu_seconds" || !j["levels"][0]["pooled"].contains(q)) continue;
      std::vector<double> a, b;
      for (int i = 0; i < R; ++i) {
        const auto& ra = values[l][std::size_t(i)].value;
        const auto& rb = values[0][std::size_t(i)].value;
        a.push_back(ra.count(q) ? ra.at(q) : kNaN);
        b.push_back(rb.count(q) ? rb.at(q) : kNaN);
      }
      const estimation::PairedDifference d = estimation::paired_difference(a, b);
      if (d.n >= 2) rows.push_back({l, q, d});  // fewer than 2 defined pairs (e.g. runaway fits): no test
    }
  std::vector<double> ps;
  for (const auto& r : rows) ps.push_back(r.d.p);
  const std::vector<double> holm = estimation::holm_adjust(ps);
  j["comparisons"] = nlohmann::json::array();
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const Row& r = rows[k];
    const nlohmann::json& lp = j["levels"][r.level]["pooled"];
    const nlohmann::json& bp = j["levels"][0]["pooled"];
    const double se_l = lp.contains(r.quantity) ? json_or_nan(lp[r.quantity], "se") : kNaN;
    const double se_b = bp.contains(r.quantity) ? json_or_nan(bp[r.quantity], "se") : kNaN;
    nlohmann::json c = {{"level", in.levels[r.level].name},
                        {"baseline", in.levels[0].name},
                        {"parameter", r.quantity},
                        {"difference", jnum(r.d.difference)},
                        {"se", jnum(r.d.se)},
                        {"p", jnum(r.d.p)},
                        {"p_holm", jnum(holm[k])},
                        {"pairs", r.d.n},
                        {"t", jnum(r.d.t)},
                        {"unpaired_se", jnum(std::sqrt(se_l * se_l + se_b * se_b))},
                        {"beyond_2se", std::isfinite(r.d.se) && std::abs(r.d.difference) > 2 * r.d.se}};
    if (!in.levels[r.level].factor.empty()) c["factor"] = in.levels[r.level].factor;
    j["comparisons"].push_back(c);
  }
  j["holm_family"] = rows.size();

  // Tables.
  write_text(in.out / "study_levels.csv", [&](std::ostream& os) {
    os << "level,ok,complete,failed";
    for (const auto& q : study_quantities()) os << ',' << q << ',' << q << "_se";
    os << '\n';
    for (const auto& lj : j["levels"]) {
      os << '"' << lj["name"].get<std::string>() << "\"," << lj["ok"] << ',' << lj["complete"] << ',' << lj["failed"];
      for (const auto& q : study_quantities()) {
        const bool has = lj["pooled"].contains(q);
        os << ',' << (has ? num(json_or_nan(lj["pooled"][q], "value")) : "nan") << ','
           << (has ? num(json_or_nan(lj["pooled"][q], "se")) : "nan");
      }
      os << '\n';
    }
  });
  write_text(in.out / "study_comparisons.csv", [&](std::ostream& os) {
    os << "level,baseline,parameter,pairs,difference,se,t,p,p_holm\n";
    for (const auto& c : j["comparisons"])
      os << '"' << c["level"].get<std::string>() << "\",\"" << c["baseline"].get<std::string>() << "\","
         << c["parameter"].get<std::string>() << ',' << c["pairs"] << ',' << num(json_or_nan(c, "difference")) << ','
         << num(json_or_nan(c, "se")) << ',' << num(json_or_nan(c, "t")) << ',' << num(json_or_nan(c, "p")) << ','
         << num(json_or_nan(c, "p_holm")) << '\n';
  });
  write_text(in.out / "study_realizations.csv", [&](std::ostream& os) {
    os << "level,realization,seed,complete,estimated,relaxed";
    for (const auto& q : study_quantities()) os << ',' << q;
    os << '\n';
    for (std::size_t l = 0; l < L; ++l)
      for (int i = 0; i < R; ++i) {
        const auto& r = values[l][std::size_t(i)];
        os << '"' << in.levels[l].name << "\"," << i << ','
           << realization_seed(in.scenes[l].fill.seed, std::uint64_t(i)) << ',' << r.complete << ',' << r.estimated
           << ',' << r.relaxed;
        for (const auto& q : study_quantities()) os << ',' << num(r.value.count(q) ? r.value.at(q) : kNaN);
        os << '\n';
      }
  });
  write_text(in.out / "study.json", [&](std::ostream& os) { os << j.dump(2) << "\n"; });
  return j;
}

void write_study_markdown(const StudyInput& in, const nlohmann::json& j, const std::vector<std::string>& figures,
                          const std::string& figures_note) {
  auto g = [](const nlohmann::json& v, int digits = 4) {
    return v.is_number() && std::isfinite(v.get<double>()) ? fmt::format("{:.{}g}", v.get<double>(), digits)
                                                           : std::string("-");
  };
  auto cell = [&](const nlohmann::json& pooled, const std::string& q) {
    if (!pooled.contains(q)) return std::string("-");
    const auto& p = pooled[q];
    return p["se"].is_number() ? g(p["value"]) + " ± " + g(p["se"], 2) : g(p["value"]);
  };
  write_text(in.out / "study.md", [&](std::ostream& os) {
    os << "# Study of scene " << in.scene_name << ": " << j["levels"].size() << " levels x " << in.realizations
       << " realizations\n\nProduced by `" << in.command << "`. Design: " << j["design"].get<std::string>()
       << "; baseline: `" << j["baseline"].get<std::string>() << "`. Realization i has the same seed at every level "
       << "(common random numbers), so the levels are compared pair by pair (docs/studies.md). Each level is an "
       << "ensemble in its folder (`levels/<level>/`, with its own ensemble.md).\n\n## Levels\n\n"
       << "Pooled over the realizations with estimates: mean ± SE (SE = between-realization sd / sqrt(n)). "
       << "walls: wall share of the weight; phi: packing fraction; overlap: largest overlap / b; S_floor: S at the "
       << "deepest section (units of R gamma); floor layer: wall shear in the bottom 2 R / weight; CPU: fill CPU seconds.\n\n";
    const bool grain = j["levels"][0]["pooled"].contains("I_K_grain");
    os << "| level | ok / R | failed | kappa_K | I_K |" << (grain ? " I_K_grain |" : "")
       << " mu_m | mu_I | alpha | walls | phi | overlap | S_floor | floor layer | CPU s |\n|---|---|---|---|---|"
       << (grain ? "---|" : "") << "---|---|---|---|---|---|---|---|---|\n";
    for (const auto& l : j["levels"]) {
      const auto& p = l["pooled"];
      os << "| `" << l["name"].get<std::string>() << "` | " << l["ok"] << " / " << in.realizations << " | " << l["failed"]
         << " | " << cell(p, "kappa_K") << " | " << cell(p, "I_K") << " | " << (grain ? cell(p, "I_K_grain") + " | " : "")
         << cell(p, "mu_m") << " | " << cell(p, "mu_I") << " | " << cell(p, "alpha") << " | " << cell(p, "walls_share")
         << " | " << cell(p, "packing_fraction") << " | " << cell(p, "max_overlap_over_b") << " | " << cell(p, "S_floor")
         << " | " << cell(p, "floor_layer_wall_share") << " | " << cell(p, "fill_cpu_seconds") << " |\n";
    }
    bool any_failure = false;
    for (const auto& l : j["levels"])
      for (const auto& f : l["failures"]) {
        if (!any_failure) os << "\n**Failed realizations** (counted as failed, not dropped):\n\n";
        any_failure = true;
        os << "- `" << l["name"].get<std::string>() << "` " << realization_label(f["realization"].get<int>()) << ": "
           << f["message"].get<std::string>() << "\n";
      }
    os << "\n## Differences to the baseline\n\nPer quantity: the mean paired difference d = level - baseline over "
       << "the seeds both have, its SE = sd(d_i) / sqrt(n), the paired t test (n - 1 df) and the Holm-adjusted p "
       << "over all " << j["holm_family"] << " tests of this study. **bold**: |d| > 2 SE.\n\n"
       << "| level | quantity | n | difference ± SE | t | p | p (Holm) |\n|---|---|---|---|---|---|---|\n";
    for (const auto& c : j["comparisons"]) {
      const bool beyond = c["beyond_2se"].get<bool>();
      const std::string d = g(c["difference"]) + " ± " + g(c["se"], 2);
      os << "| `" << c["level"].get<std::string>() << "` | " << c["parameter"].get<std::string>() << " | " << c["pairs"]
         << " | " << (beyond ? "**" + d + "**" : d) << " | " << g(c["t"], 3) << " | " << g(c["p"], 3) << " | "
         << g(c["p_holm"], 3) << " |\n";
    }
    os << "\n## Figures\n\n";
    if (figures.empty()) os << figures_note << "\n";
    for (const auto& f : figures) os << "![" << f << "](" << f << ")\n\n";
    os << "\n## Files\n\n`study.json` (levels, pooled values, comparisons), `study_levels.csv`, `study_comparisons.csv`, "
       << "`study_realizations.csv` (every realization's numbers), `levels/<level>/` (the ensembles).\n";
  });
}

}  // namespace janssen::cli
