#include "ensemble_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <stdexcept>

#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/normal.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "ensemble.hpp"
#include "estimate_csv.hpp"
#include "janssen/estimation/moving_average.hpp"
#include "janssen/estimation/predictions.hpp"
#include "janssen/silo/state_io.hpp"

namespace janssen::cli {

namespace fs = std::filesystem;

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

double mean_of(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s / double(v.size());
}

double sd_of(const std::vector<double>& v, double m) {
  if (v.size() < 2) return kNaN;
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / double(v.size() - 1));
}

// S at x from the piecewise-linear interpolation of the sections (x inside their range).
double interpolate(const estimation::CrossSections& s, double x) {
  const auto it = std::lower_bound(s.x.begin(), s.x.end(), x);
  if (it == s.x.end()) return s.S.back();
  const std::size_t j = std::size_t(it - s.x.begin());
  if (j == 0 || *it == x) return s.S[j];
  const double t = (x - s.x[j - 1]) / (s.x[j] - s.x[j - 1]);
  return s.S[j - 1] + t * (s.S[j] - s.S[j - 1]);
}

std::string num(double v) { return std::isfinite(v) ? format_double(v) : std::string("nan"); }

nlohmann::json jnum(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

double json_or_nan(const nlohmann::json& j, const std::string& key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : kNaN;
}

void write_text(const fs::path& path, const std::function<void(std::ostream&)>& body) {
  write_file_atomically(path, true, body);
}

const char* const kParameters[] = {"kappa_K", "I_K", "mu_m", "mu_I", "alpha"};

struct Realization {
  int index = 0;
  std::uint64_t seed = 0;
  nlohmann::json estimates;
  bool estimated = false;
  estimation::WallContacts wall;
  estimation::CrossSections sections;
  silo::Measurement measurement;
  bool relaxed = false;
};

}  // namespace

PooledEstimate pool_estimates(const std::string& name, const std::vector<double>& values, const std::vector<double>& se) {
  PooledEstimate p;
  p.name = name;
  std::vector<double> v, s;
  for (std::size_t i = 0; i < values.size(); ++i)
    if (std::isfinite(values[i])) {
      v.push_back(values[i]);
      s.push_back(i < se.size() ? se[i] : kNaN);
    }
  p.n = int(v.size());
  p.mean = p.sd = p.se = p.rms_within_se = p.cochran_q = p.cochran_p = kNaN;
  if (v.empty()) return p;
  p.mean = mean_of(v);
  p.sd = sd_of(v, p.mean);
  p.se = p.sd / std::sqrt(double(p.n));
  double s2 = 0;
  int ns = 0;
  bool all_se = true;
  for (double e : s) {
    if (std::isfinite(e) && e > 0) {
      s2 += e * e;
      ++ns;
    } else {
      all_se = false;
    }
  }
  if (ns > 0) p.rms_within_se = std::sqrt(s2 / ns);
  if (p.n >= 2 && all_se) {
    double sw = 0, swx = 0;
    for (std::size_t i = 0; i < v.size(); ++i) {
      sw += 1 / (s[i] * s[i]);
      swx += v[i] / (s[i] * s[i]);
    }
    const double mw = swx / sw;
    double q = 0;
    for (std::size_t i = 0; i < v.size(); ++i) q += (v[i] - mw) * (v[i] - mw) / (s[i] * s[i]);
    p.cochran_q = q;
    p.cochran_p = boost::math::cdf(boost::math::complement(boost::math::chi_squared_distribution<double>(p.n - 1), q));
  }
  return p;
}

DepthTest depth_test(double x, const std::vector<double>& samples, double model_mean, double model_sd) {
  if (samples.size() < 2)
    throw std::invalid_argument(fmt::format("depth_test: samples.size() = {}: expected >= 2", samples.size()));
  if (!(std::isfinite(model_sd) && model_sd > 0) || !std::isfinite(model_mean))
    throw std::invalid_argument(fmt::format("depth_test: model_sd = {}, model_mean = {}: expected finite, sd > 0",
                                            model_sd, model_mean));
  DepthTest t;
  t.x = x;
  t.n = int(samples.size());
  t.mean = mean_of(samples);
  t.sd = sd_of(samples, t.mean);
  t.model_mean = model_mean;
  t.model_sd = model_sd;
  t.z = (t.mean - model_mean) / (model_sd / std::sqrt(double(t.n)));
  t.z_p = 2 * boost::math::cdf(boost::math::complement(boost::math::normal_distribution<double>(), std::abs(t.z)));
  t.chi2 = (t.n - 1) * t.sd * t.sd / (model_sd * model_sd);
  const boost::math::chi_squared_distribution<double> chi(t.n - 1);
  const double lower = boost::math::cdf(chi, t.chi2), upper = boost::math::cdf(boost::math::complement(chi, t.chi2));
  t.chi2_p = std::min(1.0, 2 * std::min(lower, upper));
  return t;
}

void EnsembleAnalysisOptions::validate() const {
  auto positive = [](const char* field, double v) {
    if (!(std::isfinite(v) && v > 0))
      throw std::invalid_argument(fmt::format("EnsembleAnalysisOptions::validate: {} = {}: expected finite > 0", field, v));
  };
  positive("h", h);
  positive("grid", grid);
  if (!(std::isfinite(bottom_layer) && bottom_layer >= 0))
    throw std::invalid_argument(fmt::format("EnsembleAnalysisOptions::validate: bottom_layer = {}: expected finite >= 0", bottom_layer));
  if (!(step_fraction > 0 && step_fraction <= 1))
    throw std::invalid_argument(fmt::format("EnsembleAnalysisOptions::validate: step_fraction = {}: expected in (0, 1]", step_fraction));
  if (!(alpha > 0 && alpha < 1))
    throw std::invalid_argument(fmt::format("EnsembleAnalysisOptions::validate: alpha = {}: expected in (0, 1)", alpha));
}

EnsembleSummary analyse_ensemble(const fs::path& out, const Scene& base, int count, const EnsembleAnalysisOptions& opt) {
  opt.validate();
  EnsembleSummary sum;
  std::vector<Realization> reals;
  for (int i = 0; i < count; ++i) {
    const fs::path dir = realization_dir(out, i);
    if (!fs::exists(dir / "estimates.json") || !fs::exists(dir / "section.csv") || !fs::exists(dir / "profiles.h5")) {
      sum.missing.push_back(i);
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
    r.estimated = r.estimates.value("termination", std::string("failure")) != "failure";
    // The tables as measured, not validated: a slightly negative S near the top (which makes
    // `janssen estimate` refuse the realization) still belongs to the S(x) functions.
    EstimationInput in = read_profiles_input(dir / "profiles.h5");
    r.wall = std::move(in.wall);
    r.sections = std::move(in.sections);
    r.measurement = silo::read_profiles((dir / "profiles.h5").string()).measurement;
    r.relaxed = silo::read_filling((dir / "filling.h5").string()).progress.relaxed;
    if (r.sections.x.empty()) throw std::runtime_error((dir / "section.csv").string() + ": no cross-sections");
    reals.push_back(std::move(r));
  }
  if (reals.empty()) throw std::runtime_error("janssen ensemble: no complete realization in " + out.string());
  sum.realizations = int(reals.size());
  for (const auto& r : reals) {
    sum.estimated += r.estimated ? 1 : 0;
    if (!r.estimated) sum.unestimated.emplace_back(r.index, r.estimates.value("message", std::string("no estimates")));
  }

  // Pooled estimates.
  for (const char* name : kParameters) {
    std::vector<double> v, s;
    for (const auto& r : reals) {
      v.push_back(r.estimated ? json_or_nan(r.estimates, name) : kNaN);
      s.push_back(r.estimated ? json_or_nan(r.estimates, std::string(name) + "_se") : kNaN);
    }
    sum.pooled.push_back(pool_estimates(name, v, s));
  }
  const double kappa_K = sum.pooled[0].mean, I_K = sum.pooled[1].mean, mu_m = sum.pooled[2].mean,
               mu_I = sum.pooled[3].mean;
  const bool have_model = std::isfinite(kappa_K) && kappa_K > 0 && std::isfinite(I_K) && I_K >= 0 &&
                          std::isfinite(mu_m) && mu_m > 0 && std::isfinite(mu_I) && mu_I >= 0;

  // Common depth range and grids.
  sum.x_lo = -std::numeric_limits<double>::infinity();
  sum.x_hi = std::numeric_limits<double>::infinity();
  for (const auto& r : reals) {
    sum.x_lo = std::max(sum.x_lo, r.sections.x.front());
    sum.x_hi = std::min(sum.x_hi, r.sections.x.back());
  }
  std::vector<double> xs;
  for (long k = std::max(1L, long(std::ceil(sum.x_lo / opt.grid - 1e-9))); double(k) * opt.grid <= sum.x_hi + 1e-9 * opt.grid; ++k)
    xs.push_back(double(k) * opt.grid);
  std::vector<std::vector<double>> S(reals.size());  // [realization][x]
  for (std::size_t r = 0; r < reals.size(); ++r)
    for (double x : xs) S[r].push_back(interpolate(reals[r].sections, std::min(x, sum.x_hi)));

  estimation::Predictions model_S;
  if (have_model && !xs.empty()) model_S = estimation::predict(kappa_K, I_K, mu_m, mu_I, xs, opt.h);

  // Windowed K S and K on common window starts.
  // A realization whose data moving_averages refuses (e.g. S < 0 in a section) is left out of them.
  std::vector<estimation::WindowSeries> windows;
  std::vector<int> window_index;  // realization index of each entry of windows
  std::string window_note;
  if (sum.x_hi - sum.x_lo >= opt.h) {
    estimation::MovingAverageOptions mo;
    mo.x_begin = sum.x_lo;
    mo.x_end = sum.x_hi;
    mo.step_fraction = opt.step_fraction;
    for (const auto& r : reals) {
      try {
        windows.push_back(estimation::moving_averages(r.wall, r.sections, opt.h, mo));
        window_index.push_back(r.index);
      } catch (const std::exception& e) {
        window_note += (window_note.empty() ? "" : "; ") + realization_label(r.index) +
                       " left out of the K S and K functions: " + e.what();
      }
    }
    if (windows.empty()) window_note = "no K S and K functions: " + window_note;
  } else {
    window_note = fmt::format("no K S and K functions: common depth range [{:.3g}, {:.3g}] shorter than h = {}",
                              sum.x_lo, sum.x_hi, opt.h);
  }
  std::vector<double> wx;  // window starts
  if (!windows.empty()) {
    std::size_t nw = windows[0].size();
    for (const auto& w : windows) nw = std::min(nw, w.size());
    wx.assign(windows[0].x_begin.begin(), windows[0].x_begin.begin() + long(nw));
  }
  std::vector<double> wx_pos;
  for (double x : wx) wx_pos.push_back(std::max(x, 1e-12));
  estimation::Predictions model_W;
  if (have_model && !wx.empty()) model_W = estimation::predict(kappa_K, I_K, mu_m, mu_I, wx_pos, opt.h);

  // Consistency tests at x = 1, 2, ... <= x_hi - bottom_layer (else the grid point nearest the
  // middle of [x_lo, max(x_lo, x_hi - bottom_layer)]).
  std::vector<std::size_t> test_idx;
  const double x_test_max = sum.x_hi - opt.bottom_layer;
  for (std::size_t k = 0; k < xs.size(); ++k)
    if (std::abs(xs[k] - std::round(xs[k])) < 1e-9 && xs[k] >= 1 && xs[k] <= x_test_max + 1e-9) test_idx.push_back(k);
  if (test_idx.empty() && !xs.empty()) {
    const double mid = 0.5 * (sum.x_lo + std::max(sum.x_lo, x_test_max));
    std::size_t best = 0;
    for (std::size_t k = 1; k < xs.size(); ++k)
      if (std::abs(xs[k] - mid) < std::abs(xs[best] - mid)) best = k;
    test_idx.push_back(best);
  }
  if (reals.size() < 2) {
    sum.note = "fewer than 2 realizations: no between-realization spread";
  } else if (!have_model) {
    sum.note = "no pooled estimate of every parameter (kappa_K, I_K, mu_m, mu_I): no model to test against";
  } else {
    for (std::size_t k : test_idx) {
      std::vector<double> samples;
      for (const auto& row : S) samples.push_back(row[k]);
      if (model_S.S_sd[k] > 0) sum.tests.push_back(depth_test(xs[k], samples, model_S.S_mean[k], model_S.S_sd[k]));
    }
    if (!sum.tests.empty()) {
      sum.tested = true;
      for (const auto& t : sum.tests) sum.min_p = std::min({sum.min_p, t.z_p, t.chi2_p});
      sum.consistent = sum.min_p >= opt.alpha / (2.0 * double(sum.tests.size()));
    } else {
      sum.note = "the model's Var S is 0 at every test depth";
    }
  }
  if (!window_note.empty()) sum.note += (sum.note.empty() ? "" : "; ") + window_note;

  // Files.
  write_text(out / "realizations.csv", [&](std::ostream& os) {
    os << "realization,seed,estimated,relaxed,particles,fill_height_over_R,packing_fraction,wall_share,floor_share";
    for (const char* p : kParameters) os << ',' << p << ',' << p << "_se";
    os << '\n';
    for (const auto& r : reals) {
      const auto& m = r.measurement;
      os << r.index << ',' << r.seed << ',' << (r.estimated ? 1 : 0) << ',' << (r.relaxed ? 1 : 0) << ',' << m.particles
         << ',' << num(m.top_height / m.half_width) << ',' << num(m.packing_fraction) << ','
         << num((m.wall_shear_left + m.wall_shear_right) / m.total_weight) << ',' << num(m.floor_load / m.total_weight);
      for (const char* p : kParameters)
        os << ',' << num(r.estimated ? json_or_nan(r.estimates, p) : kNaN) << ','
           << num(r.estimated ? json_or_nan(r.estimates, std::string(p) + "_se") : kNaN);
      os << '\n';
    }
  });
  write_text(out / "pooled.csv", [&](std::ostream& os) {
    os << "parameter,n,mean,sd,se,rms_within_se,cochran_q,cochran_p\n";
    for (const auto& p : sum.pooled)
      os << p.name << ',' << p.n << ',' << num(p.mean) << ',' << num(p.sd) << ',' << num(p.se) << ','
         << num(p.rms_within_se) << ',' << num(p.cochran_q) << ',' << num(p.cochran_p) << '\n';
  });
  auto column = [](const std::vector<double>& v, std::size_t k) { return k < v.size() ? v[k] : kNaN; };
  std::vector<double> S_mean(xs.size()), S_sd(xs.size());
  write_text(out / "functions_S.csv", [&](std::ostream& os) {
    os << "x,n,mean,sd,model_mean,model_sd\n";
    for (std::size_t k = 0; k < xs.size(); ++k) {
      std::vector<double> v;
      for (const auto& row : S) v.push_back(row[k]);
      S_mean[k] = mean_of(v);
      S_sd[k] = sd_of(v, S_mean[k]);
      os << num(xs[k]) << ',' << v.size() << ',' << num(S_mean[k]) << ',' << num(S_sd[k]) << ','
         << num(column(model_S.S_mean, k)) << ',' << num(column(model_S.S_sd, k)) << '\n';
    }
  });
  write_text(out / "functions_windows.csv", [&](std::ostream& os) {
    os << "x_begin,x,n,KS_mean,KS_sd,KS_model_mean,KS_model_sd,K_mean,K_sd,K_model_mean,K_model_sd\n";
    for (std::size_t k = 0; k < wx.size(); ++k) {
      std::vector<double> ks, kk;
      for (const auto& w : windows) {
        ks.push_back(w.normal[k]);
        kk.push_back(w.K[k]);
      }
      const double mks = mean_of(ks), mkk = mean_of(kk);
      os << num(wx[k]) << ',' << num(wx[k] + opt.h / 2) << ',' << ks.size() << ',' << num(mks) << ',' << num(sd_of(ks, mks)) << ','
         << num(column(model_W.normal_mean, k)) << ',' << num(column(model_W.normal_sd, k)) << ',' << num(mkk) << ','
         << num(sd_of(kk, mkk)) << ',' << num(column(model_W.K_mean, k)) << ',' << num(column(model_W.K_sd, k)) << '\n';
    }
  });
  write_text(out / "profiles_S.csv", [&](std::ostream& os) {
    os << "realization,x,S\n";
    for (std::size_t r = 0; r < reals.size(); ++r)
      for (std::size_t k = 0; k < xs.size(); ++k) os << reals[r].index << ',' << num(xs[k]) << ',' << num(S[r][k]) << '\n';
  });
  write_text(out / "profiles_windows.csv", [&](std::ostream& os) {
    os << "realization,x,KS,K\n";
    for (std::size_t r = 0; r < windows.size(); ++r)
      for (std::size_t k = 0; k < wx.size(); ++k)
        os << window_index[r] << ',' << num(wx[k] + opt.h / 2) << ',' << num(windows[r].normal[k]) << ','
           << num(windows[r].K[k]) << '\n';
  });
  write_text(out / "consistency.csv", [&](std::ostream& os) {
    os << "x,n,mean,sd,model_mean,model_sd,z,z_p,chi2,chi2_p\n";
    for (const auto& t : sum.tests)
      os << num(t.x) << ',' << t.n << ',' << num(t.mean) << ',' << num(t.sd) << ',' << num(t.model_mean) << ','
         << num(t.model_sd) << ',' << num(t.z) << ',' << num(t.z_p) << ',' << num(t.chi2) << ',' << num(t.chi2_p) << '\n';
  });

  nlohmann::json j;
  j["scene"] = base.name;
  j["scene_seed"] = base.fill.seed;
  j["realizations_requested"] = count;
  j["realizations_complete"] = sum.realizations;
  j["realizations_estimated"] = sum.estimated;
  j["missing"] = sum.missing;
  j["seed_rule"] = "seed_i = Philox4x64-10(key = {scene seed, 0x454E53454D424C45}, counter = {i, 0, 0, 0})[0] >> 1";
  j["realizations"] = nlohmann::json::array();
  for (const auto& r : reals) {
    nlohmann::json e;
    e["index"] = r.index;
    e["seed"] = r.seed;
    e["estimated"] = r.estimated;
    e["relaxed"] = r.relaxed;
    for (const char* p : kParameters) {
      e[p] = jnum(r.estimated ? json_or_nan(r.estimates, p) : kNaN);
      e[std::string(p) + "_se"] = jnum(r.estimated ? json_or_nan(r.estimates, std::string(p) + "_se") : kNaN);
    }
    if (!r.estimated) e["message"] = r.estimates.value("message", std::string());
    j["realizations"].push_back(e);
  }
  for (const auto& p : sum.pooled)
    j["pooled"][p.name] = {{"n", p.n}, {"mean", jnum(p.mean)}, {"sd", jnum(p.sd)}, {"se", jnum(p.se)},
                           {"rms_within_se", jnum(p.rms_within_se)}, {"cochran_q", jnum(p.cochran_q)},
                           {"cochran_p", jnum(p.cochran_p)}};
  j["depth_range"] = {jnum(sum.x_lo), jnum(sum.x_hi)};
  j["window_h"] = opt.h;
  j["bottom_layer"] = opt.bottom_layer;
  nlohmann::json tests = nlohmann::json::array();
  for (const auto& t : sum.tests)
    tests.push_back({{"x", t.x}, {"n", t.n}, {"mean", jnum(t.mean)}, {"sd", jnum(t.sd)}, {"model_mean", jnum(t.model_mean)},
                     {"model_sd", jnum(t.model_sd)}, {"z", jnum(t.z)}, {"z_p", jnum(t.z_p)}, {"chi2", jnum(t.chi2)},
                     {"chi2_p", jnum(t.chi2_p)}});
  j["consistency"] = {{"tests", tests},
                      {"false_alarm_rate", opt.alpha},
                      {"per_test_level", sum.tests.empty() ? nlohmann::json(nullptr)
                                                           : nlohmann::json(opt.alpha / (2.0 * double(sum.tests.size())))},
                      {"tested", sum.tested},
                      {"consistent", sum.tested ? nlohmann::json(sum.consistent) : nlohmann::json(nullptr)},
                      {"min_p", sum.tested ? jnum(sum.min_p) : nlohmann::json(nullptr)},
                      {"note", sum.note}};
  write_text(out / "ensemble.json", [&](std::ostream& os) { os << j.dump(2) << "\n"; });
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
    if (sum.estimated < sum.realizations) {
      os << "\nWithout estimates (left out of the pooled estimates, kept in the S(x) functions):\n\n";
      for (const auto& [index, message] : sum.unestimated) os << "- " << realization_label(index) << ": " << message << "\n";
    }
    os << "\n## Pooled estimates\n\nmean over the realizations, between-realization sd, SE = sd / sqrt(n), rms of the "
       << "per-realization (jackknife) SEs, and Cochran's Q with p = P(chi2(n-1) >= Q): a small p says the realizations "
       << "differ by more than their reported SEs (Bonferroni over the 5 parameters at 5%: p < 0.01).\n\n"
       << "| parameter | n | mean | sd | SE | rms within SE | sd / rms SE | Q | p |\n|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& p : sum.pooled)
      os << "| " << p.name << " | " << p.n << " | " << g(p.mean) << " | " << g(p.sd, 3) << " | " << g(p.se, 3) << " | "
         << g(p.rms_within_se, 3) << " | " << g(p.sd / p.rms_within_se, 3) << " | " << g(p.cochran_q, 3) << " | "
         << g(p.cochran_p, 3) << " |\n";
    os << "\n## Is the spread between fillings the model's?\n\n"
       << "At each test depth x = 1, 2, ... above the floor's boundary layer (the deepest " << opt.bottom_layer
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
