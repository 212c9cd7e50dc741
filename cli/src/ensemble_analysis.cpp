#include "ensemble_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "ensemble.hpp"
#include "estimate_csv.hpp"
#include "janssen/silo/state_io.hpp"

namespace janssen::cli {

namespace fs = std::filesystem;

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string num(double v) { return std::isfinite(v) ? format_double(v) : std::string("nan"); }

nlohmann::json jnum(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

double json_or_nan(const nlohmann::json& j, const std::string& key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : kNaN;
}

void write_text(const fs::path& path, const std::function<void(std::ostream&)>& body) {
  write_file_atomically(path, true, body);
}

const std::vector<std::string> kParameters = {"kappa_K", "I_K", "mu_m", "mu_I", "alpha", "I_K_grain"};

struct Realization {
  int index = 0;
  std::uint64_t seed = 0;
  nlohmann::json estimates;
  silo::Measurement measurement;
  bool relaxed = false;
};

// The complete realizations of DIR as ensemble members (and their files' scalars), the missing ones in `missing`.
void read_realizations(const fs::path& out, const Scene& base, int count, std::vector<Realization>& reals,
                       std::vector<estimation::EnsembleMember>& members, std::vector<int>& missing) {
  for (int i = 0; i < count; ++i) {
    const fs::path dir = realization_dir(out, i);
    if (!fs::exists(dir / "estimates.json") || !fs::exists(dir / "section.csv") || !fs::exists(dir / "profiles.h5")) {
      missing.push_back(i);
      continue;
    }
    Realization r;
    r.index = i;
    r.seed = realization_seed(base.fill.seed, std::uint64_t(i));
    {
      std::ifstream in(dir / "estimates.json");
      try {
        r.estimates = nlohmann::json::parse(in);
      } catch (const std::exception& e) {
        throw std::runtime_error((dir / "estimates.json").string() + ": not valid JSON: " + e.what());
      }
    }
    estimation::EnsembleMember m;
    m.label = realization_label(i);
    m.estimated = r.estimates.value("termination", std::string("failure")) != "failure";
    // A filling whose S(x) the Janssen model rejects (its fit verdict) is flagged, not pooled. A runaway
    // fit is not flagged: its alpha and mu_m are undefined (null, so not pooled), its wall statistics
    // kappa_K, I_K, mu_I are pooled.
    if (r.estimates.contains("janssen_fit") && r.estimates["janssen_fit"].is_object()) {
      const auto& jf = r.estimates["janssen_fit"];
      const std::string verdict = jf.value("verdict", std::string());
      if (verdict == "rejected")
        m.flagged = "Janssen fit " + verdict + ": " + jf.value("reason", std::string());
    }
    for (const std::string& p : kParameters) {
      m.value.push_back(json_or_nan(r.estimates, p));
      m.se.push_back(json_or_nan(r.estimates, p + "_se"));
    }
    // The tables as measured, not validated: a slightly negative S near the top (which makes
    // `janssen estimate` refuse the realization) still belongs to the S(x) functions.
    EstimationInput in = read_profiles_input(dir / "profiles.h5");
    m.wall = std::move(in.wall);
    m.sections = std::move(in.sections);
    r.measurement = silo::read_profiles((dir / "profiles.h5").string()).measurement;
    r.relaxed = silo::read_filling((dir / "filling.h5").string()).progress.relaxed;
    if (m.sections.x.empty()) throw std::runtime_error((dir / "section.csv").string() + ": no cross-sections");
    reals.push_back(std::move(r));
    members.push_back(std::move(m));
  }
}

double member_value(const estimation::EnsembleMember& m, std::size_t q) { return m.estimated ? m.value[q] : kNaN; }
double member_se(const estimation::EnsembleMember& m, std::size_t q) { return m.estimated ? m.se[q] : kNaN; }

void write_realizations_csv(const fs::path& out, const std::vector<Realization>& reals,
                            const std::vector<estimation::EnsembleMember>& members) {
  write_text(out / "realizations.csv", [&](std::ostream& os) {
    os << "realization,seed,estimated,flagged,relaxed,particles,fill_height_over_R,packing_fraction,wall_share,floor_share";
    for (const std::string& p : kParameters) os << ',' << p << ',' << p << "_se";
    os << '\n';
    for (std::size_t i = 0; i < reals.size(); ++i) {
      const auto& r = reals[i];
      const auto& m = r.measurement;
      os << r.index << ',' << r.seed << ',' << (members[i].estimated ? 1 : 0) << ','
         << (members[i].flagged.empty() ? 0 : 1) << ',' << (r.relaxed ? 1 : 0) << ','
         << m.particles << ',' << num(m.top_height / m.half_width) << ',' << num(m.packing_fraction) << ','
         << num((m.wall_shear_left + m.wall_shear_right) / m.total_weight) << ',' << num(m.floor_load / m.total_weight);
      for (std::size_t q = 0; q < kParameters.size(); ++q)
        os << ',' << num(member_value(members[i], q)) << ',' << num(member_se(members[i], q));
      os << '\n';
    }
  });
}

void write_pooled_csv(const fs::path& out, const estimation::EnsembleAnalysis& a) {
  write_text(out / "pooled.csv", [&](std::ostream& os) {
    os << "parameter,n,mean,sd,se,rms_within_se,cochran_q,cochran_p\n";
    for (const auto& p : a.pooled)
      os << p.name << ',' << p.n << ',' << num(p.mean) << ',' << num(p.sd) << ',' << num(p.se) << ','
         << num(p.rms_within_se) << ',' << num(p.cochran_q) << ',' << num(p.cochran_p) << '\n';
  });
}

double column(const std::vector<double>& v, std::size_t k) { return k < v.size() ? v[k] : kNaN; }

// functions_S.csv, functions_windows.csv, profiles_S.csv, profiles_windows.csv.
void write_functions(const fs::path& out, const estimation::EnsembleAnalysis& a,
                     const std::vector<Realization>& reals, const EnsembleAnalysisOptions& opt) {
  const auto& xs = a.x;
  write_text(out / "functions_S.csv", [&](std::ostream& os) {
    os << "x,n,mean,sd,model_mean,model_sd\n";
    for (std::size_t k = 0; k < xs.size(); ++k)
      os << num(xs[k]) << ',' << a.S.size() << ',' << num(a.S_function.mean[k]) << ',' << num(a.S_function.sd[k]) << ','
         << num(column(a.model_S.S_mean, k)) << ',' << num(column(a.model_S.S_sd, k)) << '\n';
  });
  const estimation::EnsembleWindows& w = a.windows;
  write_text(out / "functions_windows.csv", [&](std::ostream& os) {
    os << "x_begin,x,n,KS_mean,KS_sd,KS_model_mean,KS_model_sd,K_mean,K_sd,K_model_mean,K_model_sd\n";
    for (std::size_t k = 0; k < w.x_begin.size(); ++k)
      os << num(w.x_begin[k]) << ',' << num(w.x_begin[k] + opt.h / 2) << ',' << w.series.size() << ','
         << num(w.KS.mean[k]) << ',' << num(w.KS.sd[k]) << ',' << num(column(w.model.normal_mean, k)) << ','
         << num(column(w.model.normal_sd, k)) << ',' << num(w.K.mean[k]) << ',' << num(w.K.sd[k]) << ','
         << num(column(w.model.K_mean, k)) << ',' << num(column(w.model.K_sd, k)) << '\n';
  });
  write_text(out / "profiles_S.csv", [&](std::ostream& os) {
    os << "realization,x,S\n";
    for (std::size_t r = 0; r < reals.size(); ++r)
      for (std::size_t k = 0; k < xs.size(); ++k) os << reals[r].index << ',' << num(xs[k]) << ',' << num(a.S[r][k]) << '\n';
  });
  write_text(out / "profiles_windows.csv", [&](std::ostream& os) {
    os << "realization,x,KS,K\n";
    for (std::size_t r = 0; r < w.series.size(); ++r)
      for (std::size_t k = 0; k < w.x_begin.size(); ++k)
        os << reals[w.members[r]].index << ',' << num(w.x_begin[k] + opt.h / 2) << ',' << num(w.series[r].normal[k])
           << ',' << num(w.series[r].K[k]) << '\n';
  });
}

void write_consistency_csv(const fs::path& out, const estimation::EnsembleAnalysis& a) {
  write_text(out / "consistency.csv", [&](std::ostream& os) {
    os << "x,n,mean,sd,model_mean,model_sd,z,z_p,chi2,chi2_p\n";
    for (const auto& t : a.tests)
      os << num(t.x) << ',' << t.n << ',' << num(t.mean) << ',' << num(t.sd) << ',' << num(t.model_mean) << ','
         << num(t.model_sd) << ',' << num(t.z) << ',' << num(t.z_p) << ',' << num(t.chi2) << ',' << num(t.chi2_p) << '\n';
  });
}

nlohmann::json tests_json(const std::vector<DepthTest>& tests) {
  nlohmann::json j = nlohmann::json::array();
  for (const auto& t : tests)
    j.push_back({{"x", t.x}, {"n", t.n}, {"mean", jnum(t.mean)}, {"sd", jnum(t.sd)}, {"model_mean", jnum(t.model_mean)},
                 {"model_sd", jnum(t.model_sd)}, {"z", jnum(t.z)}, {"z_p", jnum(t.z_p)}, {"chi2", jnum(t.chi2)},
                 {"chi2_p", jnum(t.chi2_p)}});
  return j;
}

void write_ensemble_json(const fs::path& out, const Scene& base, int count, const estimation::EnsembleAnalysis& a,
                         const std::vector<Realization>& reals, const std::vector<estimation::EnsembleMember>& members,
                         const std::vector<int>& missing, const EnsembleAnalysisOptions& opt) {
  nlohmann::json j;
  j["scene"] = base.name;
  j["scene_seed"] = base.fill.seed;
  j["realizations_requested"] = count;
  j["realizations_complete"] = a.members;
  j["realizations_estimated"] = a.estimated;
  j["realizations_flagged"] = a.flagged;
  j["missing"] = missing;
  j["seed_rule"] = "seed_i = Philox4x64-10(key = {scene seed, 0x454E53454D424C45}, counter = {i, 0, 0, 0})[0] >> 1";
  j["realizations"] = nlohmann::json::array();
  for (std::size_t i = 0; i < reals.size(); ++i) {
    const auto& r = reals[i];
    nlohmann::json e;
    e["index"] = r.index;
    e["seed"] = r.seed;
    e["estimated"] = members[i].estimated;
    if (!members[i].flagged.empty()) e["flagged"] = members[i].flagged;
    e["relaxed"] = r.relaxed;
    for (std::size_t q = 0; q < kParameters.size(); ++q) {
      e[kParameters[q]] = jnum(member_value(members[i], q));
      e[kParameters[q] + "_se"] = jnum(member_se(members[i], q));
    }
    if (!members[i].estimated) e["message"] = r.estimates.value("message", std::string());
    j["realizations"].push_back(e);
  }
  for (const auto& p : a.pooled)
    j["pooled"][p.name] = {{"n", p.n}, {"mean", jnum(p.mean)}, {"sd", jnum(p.sd)}, {"se", jnum(p.se)},
                           {"rms_within_se", jnum(p.rms_within_se)}, {"cochran_q", jnum(p.cochran_q)},
                           {"cochran_p", jnum(p.cochran_p)}};
  j["depth_range"] = {jnum(a.x_lo), jnum(a.x_hi)};
  j["window_h"] = opt.h;
  j["bottom_layer"] = opt.bottom_layer;
  j["top_layer"] = opt.top_layer;
  j["consistency"] = {{"tests", tests_json(a.tests)},
                      {"top_layer_tests", tests_json(a.top_tests)},
                      {"false_alarm_rate", opt.alpha},
                      {"per_test_level", a.tests.empty() ? nlohmann::json(nullptr)
                                                         : nlohmann::json(opt.alpha / (2.0 * double(a.tests.size())))},
                      {"tested", a.tested},
                      {"consistent", a.tested ? nlohmann::json(a.consistent) : nlohmann::json(nullptr)},
                      {"min_p", a.tested ? jnum(a.min_p) : nlohmann::json(nullptr)},
                      {"note", a.note}};
  write_text(out / "ensemble.json", [&](std::ostream& os) { os << j.dump(2) << "\n"; });
}

}  // namespace

EnsembleSummary analyse_ensemble(const fs::path& out, const Scene& base, int count, const EnsembleAnalysisOptions& opt) {
  opt.validate();
  EnsembleSummary sum;
  std::vector<Realization> reals;
  std::vector<estimation::EnsembleMember> members;
  read_realizations(out, base, count, reals, members, sum.missing);
  if (reals.empty()) throw std::runtime_error("janssen ensemble: no complete realization in " + out.string());
  const estimation::EnsembleAnalysis a = estimation::analyse_ensemble(members, kParameters, opt);
  for (std::size_t i = 0; i < reals.size(); ++i)
    if (!members[i].estimated)
      sum.unestimated.emplace_back(reals[i].index, reals[i].estimates.value("message", std::string("no estimates")));
  write_realizations_csv(out, reals, members);
  write_pooled_csv(out, a);
  write_functions(out, a, reals, opt);
  write_consistency_csv(out, a);
  write_ensemble_json(out, base, count, a, reals, members, sum.missing, opt);
  sum.realizations = a.members;
  sum.estimated = a.estimated;
  sum.pooled = a.pooled;
  sum.tests = a.tests;
  sum.top_tests = a.top_tests;
  sum.flagged = a.flagged;
  for (std::size_t i = 0; i < reals.size(); ++i)
    if (members[i].estimated && !members[i].flagged.empty()) sum.flagged_list.emplace_back(reals[i].index, members[i].flagged);
  sum.x_lo = a.x_lo;
  sum.x_hi = a.x_hi;
  sum.tested = a.tested;
  sum.consistent = a.consistent;
  sum.min_p = a.min_p;
  sum.note = a.note;
  return sum;
}

void write_ensemble_markdown(const fs::path& out, const Scene& base, int count, const EnsembleSummary& sum,
                             const EnsembleAnalysisOptions& opt, const std::string& command,
                             const std::vector<std::string>& figures, const std::string& figures_note) {
  auto g = [](double v, int digits = 4) { return std::isfinite(v) ? fmt::format("{:.{}g}", v, digits) : std::string("-"); };
  write_text(out / "ensemble.md", [&](std::ostream& os) {
    os << "# Ensemble of " << count << " fillings of scene " << base.name << "\n\n"
       << "Produced by `" << command << "`. Realization i has the seed Philox4x64(key = {" << base.fill.seed
       << ", 0x454E53454D424C45}, counter = {i, 0, 0, 0})[0] >> 1 (docs/ensemble.md); per-realization files are in "
       << "`realizations/rNNNN/`.\n\n"
       << sum.realizations << " of " << count << " realizations complete, " << sum.estimated
       << " with estimates. Common depth range of the cross-sections: x in [" << g(sum.x_lo) << ", " << g(sum.x_hi)
       << "] (units of R).\n";
    if (!sum.missing.empty()) {
      os << "\nMissing (not complete):";
      for (int i : sum.missing) os << ' ' << realization_label(i);
      os << "\n";
    }
    if (sum.flagged > 0) {
      os << "\n" << sum.flagged << " of " << sum.estimated
         << " estimated fillings are flagged (the Janssen model does not describe them) and left out of the pooled "
            "estimates, kept in the S(x) functions:\n\n";
      for (const auto& [index, why] : sum.flagged_list) os << "- " << realization_label(index) << ": " << why << "\n";
    }
    if (sum.estimated < sum.realizations) {
      os << "\nWithout estimates (left out of the pooled estimates, kept in the S(x) functions):\n\n";
      for (const auto& [index, message] : sum.unestimated) os << "- " << realization_label(index) << ": " << message << "\n";
    }
    os << "\n## Pooled estimates\n\nmean over the realizations, between-realization sd, SE = sd / sqrt(n), rms of the "
       << "per-realization (jackknife) SEs, and Cochran's Q with p = P(chi2(n-1) >= Q): a small p says the realizations "
       << "differ by more than their reported SEs (Bonferroni over the 5 parameters at 5%: p < 0.01). "
       << "I_K_grain = I_K R / sqrt(a b) is I_K per grain length (comparable between silo widths).\n\n"
       << "| parameter | n | mean | sd | SE | rms within SE | sd / rms SE | Q | p |\n|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& p : sum.pooled)
      os << "| " << p.name << " | " << p.n << " | " << g(p.mean) << " | " << g(p.sd, 3) << " | " << g(p.se, 3) << " | "
         << g(p.rms_within_se, 3) << " | " << g(p.sd / p.rms_within_se, 3) << " | " << g(p.cochran_q, 3) << " | "
         << g(p.cochran_p, 3) << " |\n";
    os << "\n## Is the spread between fillings the model's?\n\n"
       << "At each test depth x = 1, 2, ... below the top layer (the top " << opt.top_layer
       << " R, reported separately below) and above the floor's boundary layer (the deepest " << opt.bottom_layer
       << " R, left out as in the Janssen fit), the mean and variance of S(x) over the realizations against the model's E S and Var S at "
       << "the pooled estimates: z = (mean - E S) / sqrt(Var S / n), T = (n - 1) s^2 / Var S ~ chi2(n - 1) (normal "
       << "approximation of S). Bonferroni over the " << 2 * sum.tests.size() << " tests: overall false-alarm rate "
       << opt.alpha << ", per test p < " << g(sum.tests.empty() ? kNaN : opt.alpha / (2.0 * double(sum.tests.size())), 3)
       << ".\n\n";
    if (!sum.tests.empty()) {
      os << "| x | n | mean S | E S | sd S | model sd | z | p(z) | T | p(T) |\n|---|---|---|---|---|---|---|---|---|---|\n";
      for (const auto& t : sum.tests)
        os << "| " << g(t.x, 3) << " | " << t.n << " | " << g(t.mean) << " | " << g(t.model_mean) << " | " << g(t.sd, 3)
           << " | " << g(t.model_sd, 3) << " | " << g(t.z, 3) << " | " << g(t.z_p, 3) << " | " << g(t.chi2, 3) << " | "
           << g(t.chi2_p, 3) << " |\n";
      os << "\n";
    }
    if (!sum.top_tests.empty()) {
      os << "Top layer (not part of the verdict):\n\n| x | n | mean S | E S | sd S | model sd | z | p(z) | T | p(T) |\n"
            "|---|---|---|---|---|---|---|---|---|---|\n";
      for (const auto& t : sum.top_tests)
        os << "| " << g(t.x, 3) << " | " << t.n << " | " << g(t.mean) << " | " << g(t.model_mean) << " | " << g(t.sd, 3)
           << " | " << g(t.model_sd, 3) << " | " << g(t.z, 3) << " | " << g(t.z_p, 3) << " | " << g(t.chi2, 3) << " | "
           << g(t.chi2_p, 3) << " |\n";
      os << "\n";
    }
    if (sum.tested)
      os << "**Verdict:** " << (sum.consistent ? "consistent" : "NOT consistent")
         << " with the model's fluctuations (smallest p = " << g(sum.min_p, 3) << ").\n";
    else
      os << "**Verdict:** not tested.\n";
    if (!sum.note.empty()) os << "\nNote: " << sum.note << ".\n";
    os << "\n## Figures\n\n";
    if (figures.empty()) os << figures_note << "\n";
    for (const auto& f : figures) os << "![" << f << "](" << f << ")\n\n";
    os << "\n## Files\n\n`realizations.csv`, `pooled.csv`, `functions_S.csv`, `functions_windows.csv` (window h = " << opt.h
       << "), `profiles_S.csv`, `profiles_windows.csv`, `consistency.csv`, `ensemble.json`; wall times in `timings.json`.\n";
  });
}

}  // namespace janssen::cli
