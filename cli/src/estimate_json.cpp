#include "estimate_json.hpp"

#include <cmath>
#include <string>
#include <vector>

#include "cli_common.hpp"

namespace janssen::cli {
namespace {

using namespace janssen::estimation;

// A small streaming writer: tracks whether a comma is due at each nesting level.
class JsonWriter {
 public:
  explicit JsonWriter(std::ostream& out) : out_(out) {}
  JsonWriter& key(const std::string& k) {
    comma();
    string(k);
    out_ << ": ";
    pending_key_ = true;
    return *this;
  }
  void begin_object() { open('{'); }
  void end_object() { close('}'); }
  void begin_array() { open('['); }
  void end_array() { close(']'); }
  void number(double v) {
    comma();
    if (std::isfinite(v)) out_ << format_double(v); else out_ << "null";
  }
  void integer(long long v) { comma(); out_ << v; }
  void boolean(bool v) { comma(); out_ << (v ? "true" : "false"); }
  void null() { comma(); out_ << "null"; }
  void text(const std::string& s) { comma(); string(s); }
  void numbers(const std::vector<double>& v) {
    begin_array();
    for (double x : v) number(x);
    end_array();
  }

 private:
  void comma() {
    if (pending_key_) { pending_key_ = false; return; }
    if (!first_.empty()) {
      if (!first_.back()) out_ << ",";
      first_.back() = false;
      out_ << "\n" << std::string(2 * first_.size(), ' ');
    }
  }
  void open(char c) {
    comma();
    out_ << c;
    first_.push_back(true);
  }
  void close(char c) {
    const bool empty = first_.back();
    first_.pop_back();
    if (!empty) out_ << "\n" << std::string(2 * first_.size(), ' ');
    out_ << c;
  }
  void string(const std::string& s) {
    out_ << '"';
    for (char ch : s) {
      switch (ch) {
        case '"': out_ << "\\\""; break;
        case '\\': out_ << "\\\\"; break;
        case '\n': out_ << "\\n"; break;
        case '\t': out_ << "\\t"; break;
        case '\r': out_ << "\\r"; break;
        default:
          if (static_cast<unsigned char>(ch) < 0x20) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", ch);
            out_ << buf;
          } else {
            out_ << ch;
          }
      }
    }
    out_ << '"';
  }
  std::ostream& out_;
  std::vector<bool> first_;
  bool pending_key_ = false;
};

void estimate(JsonWriter& j, const std::string& name, const Estimate& e, bool have) {
  j.key(name);
  if (have) j.number(e.value); else j.null();
  j.key(name + "_se");
  if (have) j.number(e.se); else j.null();
  j.key(name + "_interval");
  if (have) {
    j.begin_array();
    j.number(e.lower);
    j.number(e.upper);
    j.end_array();
  } else {
    j.null();
  }
}

void gamma_fit(JsonWriter& j, const GammaFit& f) {
  j.key("k").number(f.shape);
  j.key("k_se").number(f.shape_se);
  j.key("lambda_h").number(f.rate);
  j.key("lambda_h_se").number(f.rate_se);
  j.key("k_lambda_cov").number(f.shape_rate_cov);
  j.key("log_likelihood").number(f.log_likelihood);
  j.key("detection_limit").number(f.detection_limit);
  j.key("censored").integer(static_cast<long long>(f.n_censored));
}

void alternative(JsonWriter& j, const AlternativeFit& a) {
  j.begin_object();
  j.key("law").text(a.law);
  j.key("parameters").integer(a.parameters);
  j.key("parameter1").number(a.parameter1);
  j.key("parameter2").number(a.parameter2);
  j.key("log_likelihood").number(a.log_likelihood);
  j.key("aic").number(a.aic);
  j.end_object();
}

}  // namespace

// Over 80 lines: the keys of estimates.json in file order, one line a key (docs/estimation.md lists them).
void write_summary_json(std::ostream& out, const Summary& s) {
  JsonWriter j(out);
  j.begin_object();
  j.key("termination").text(to_string(s.termination));
  j.key("message").text(s.message);
  estimate(j, "kappa_K", s.kappa_K, s.have_plateau);
  estimate(j, "I_K", s.I_K, s.have_plateau);
  estimate(j, "mu_m", s.mu_m, s.have_parameters);
  estimate(j, "mu_I", s.mu_I, s.have_plateau);
  estimate(j, "alpha", s.alpha, s.have_parameters);
  estimate(j, "kappa", s.kappa, s.have_parameters);
  estimate(j, "intensity", s.intensity, s.have_intensity);
  estimate(j, "lambda", s.lambda, s.have_parameters);
  estimate(j, "I_K_grain", s.I_K_grain, s.have_grain);
  estimate(j, "intensity_grain", s.intensity_grain, s.have_grain);
  j.key("grain_scale");
  if (s.have_grain) j.number(s.grain_scale); else j.null();
  if (s.runaway)
    for (const char* name : {"alpha", "mu_m", "kappa", "lambda"}) j.key(std::string(name) + "_undefined").text(s.runaway_reason);
  j.key("depth_range").begin_array();
  j.number(s.x_min);
  j.number(s.x_max);
  j.end_array();
  j.key("notes").begin_array();
  for (const std::string& n : s.notes) j.text(n);
  j.end_array();
  j.key("mu_m_deterministic");
  if (s.have_parameters) j.number(s.mu_m_deterministic); else j.null();
  j.key("interval_method").text(to_string(s.interval_method));
  j.key("interval_bootstrap_samples").integer(s.interval_bootstrap_samples);
  j.key("covariance");
  j.begin_object();
  j.key("order").begin_array();
  for (const char* n : {"kappa_K", "I_K", "mu_I", "alpha"}) j.text(n);
  j.end_array();
  j.key("matrix").begin_array();
  for (const auto& row : s.covariance) {
    j.begin_array();
    for (double c : row) {
      if (s.have_parameters) j.number(c); else j.null();
    }
    j.end_array();
  }
  j.end_array();
  j.end_object();

  j.key("window_scan").begin_array();
  for (const ScanRow& r : s.scan) {
    j.begin_object();
    j.key("h").number(r.h);
    j.key("windows").integer(static_cast<long long>(r.windows));
    j.key("zeros").integer(static_cast<long long>(r.zeros));
    j.key("ok").boolean(r.ok);
    if (r.ok) {
      gamma_fit(j, r.fit);
      estimate(j, "kappa_K", r.kappa_K, true);
      estimate(j, "I_K", r.I_K, true);
      estimate(j, "mu_I", r.mu_I, r.mu_I_ok);
      j.key("mu_I_method").text(to_string(r.mu_I_method));
      if (!r.mu_I_ok) j.key("message").text(r.message);
    } else {
      j.key("message").text(r.message);
    }
    j.end_object();
  }
  j.end_array();

  j.key("plateau").begin_object();
  j.key("h_lo").number(s.plateau.h_lo);
  j.key("h_hi").number(s.plateau.h_hi);
  j.key("h_used").numbers(s.plateau.h_used);
  j.key("jackknife_blocks").integer(s.plateau.blocks);
  j.key("mu_I_method").text(to_string(s.plateau.mu_I_method));
  j.end_object();

  j.key("janssen_fit");
  if (s.have_fit) {
    j.begin_object();
    j.key("alpha");
    if (s.runaway) j.null(); else j.number(s.fit.alpha);
    j.key("alpha_se_lsq").number(s.fit.alpha_se_lsq);
    j.key("alpha_se_model");
    if (s.have_parameters) j.number(s.alpha_se_model); else j.null();
    j.key("kappa_deterministic").number(s.fit.kappa_deterministic);
    j.key("x_begin").number(s.fit.x_begin);
    j.key("x_end").number(s.fit.x_end);
    j.key("points").integer(static_cast<long long>(s.fit.points));
    j.key("rss").number(s.fit.rss);
    j.key("residual_sd").number(s.fit.residual_sd);
    j.key("iterations").integer(s.fit.iterations);
    j.key("gsl_status").text(s.fit.gsl_status);
    j.key("stop_reason").text(s.fit.stop_reason);
    j.key("alpha_fitted").number(s.fit.alpha);
    j.key("statistic");
    if (s.verdict.tested) j.number(s.verdict.statistic); else j.null();
    j.key("p_value");
    if (s.verdict.tested) j.number(s.verdict.p_value); else j.null();
    j.key("bootstrap_samples").integer(s.verdict.bootstrap_samples);
    j.key("verdict").text(s.verdict.verdict);
    j.key("reason").text(s.verdict.reason);
    j.end_object();
  } else {
    j.null();
  }

  j.key("goodness_of_fit").begin_array();
  for (const GoodnessOfFitAtH& g : s.goodness_of_fit) {
    j.begin_object();
    j.key("h").number(g.h);
    j.key("ok").boolean(g.ok);
    if (g.ok) {
      const GoodnessOfFit& q = g.result;
      j.key("n").integer(static_cast<long long>(q.n));
      j.key("censored").integer(static_cast<long long>(q.n_censored));
      j.key("detection_limit").number(q.detection_limit);
      j.key("ks").number(q.ks);
      j.key("ks_p_value").number(q.ks_p_value);
      j.key("ad").number(q.ad);
      j.key("ad_p_value").number(q.ad_p_value);
      j.key("bootstrap_samples").integer(q.bootstrap_samples);
      j.key("bootstrap_failures").integer(q.bootstrap_failures);
      j.key("best_by_aic").text(q.best_by_aic);
      j.key("fits").begin_array();
      alternative(j, q.gamma_aic);
      alternative(j, q.exponential);
      alternative(j, q.lognormal);
      j.end_array();
    } else {
      j.key("message").text(g.message);
    }
    j.end_object();
  }
  j.end_array();

  j.key("predictions").begin_object();
  const Predictions& p = s.predictions;
  j.key("h").number(p.h);
  j.key("mu_m").number(p.mu_m);
  j.key("x").numbers(p.x);
  j.key("S_mean").numbers(p.S_mean);
  j.key("S_sd").numbers(p.S_sd);
  j.key("normal_mean").numbers(p.normal_mean);
  j.key("normal_sd").numbers(p.normal_sd);
  j.key("K_mean").numbers(p.K_mean);
  j.key("K_sd").numbers(p.K_sd);
  j.end_object();
  j.end_object();
  out << "\n";
}

}  // namespace janssen::cli
