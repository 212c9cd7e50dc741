// The studentized parametric bootstrap intervals (bootstrap_intervals.hpp, procedure.hpp step 5).
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <set>

#include "janssen/estimation/bootstrap_intervals.hpp"
#include "janssen/estimation/moving_average.hpp"
#include "janssen/estimation/procedure.hpp"
#include "janssen/estimation/synthetic.hpp"

using namespace janssen::estimation;

namespace {

SyntheticSilo shallow_silo(std::uint64_t seed) {
  SyntheticSiloOptions o;  // the paper's e = 2.25 values at depth 10 R
  o.kappa_K = 0.70;
  o.I_K = 0.15;
  o.mu_m = 0.412;
  o.mu_I = 0.528;
  o.depth = 10;
  o.seed = seed;
  return synthetic_silo(o);
}

Options fast_options(int samples) {
  Options o;
  o.top_layer = 0;  // synthetic silos have no hydrostatic layer
  o.gof_h = {};
  o.verdict.bootstrap_samples = 0;
  o.prediction_points = 2;
  o.intervals.bootstrap_samples = samples;
  return o;
}

}  // namespace

TEST_CASE("bootstrap_t takes the order statistics 5 and 195 of 199 studentized replicates", "[estimation][bootstrap]") {
  SyntheticSiloOptions silo;
  silo.depth = 1;
  silo.section_spacing = 0.1;
  int b = 0;
  std::array<double, kQuantities> centre{};
  // Replicate b: log value (b - 100) / 10 with se 0.1, so t* = b - 100 for b = 0 ... 198.
  const BootstrapTResult r = bootstrap_t(silo, 199, 7, centre, [&b](const SyntheticSilo&) {
    BootstrapReplicate x;
    for (int q = 0; q < kQuantities; ++q) {
      x.ok[q] = true;
      x.log_value[q] = (b - 100) / 10.0;
      x.se_log[q] = 0.1;
    }
    ++b;
    return x;
  });
  CHECK(r.samples == 199);
  for (int q = 0; q < kQuantities; ++q) {
    CHECK(r.used[q] == 199);
    CHECK(r.t_lo[q] == Approx(-96).epsilon(1e-12));  // 5th smallest: b = 4
    CHECK(r.t_hi[q] == Approx(94).epsilon(1e-12));   // 195th smallest: b = 194
  }
}

TEST_CASE("bootstrap_t counts a runaway replicate as an unbounded alpha and leaves out replicates without an se",
          "[estimation][bootstrap]") {
  SyntheticSiloOptions silo;
  silo.depth = 1;
  silo.section_spacing = 0.1;
  int b = 0;
  const double inf = std::numeric_limits<double>::infinity();
  const BootstrapTResult r = bootstrap_t(silo, 39, 7, {}, [&](const SyntheticSilo&) {
    BootstrapReplicate x;
    for (int q = 0; q < kQuantities; ++q) {
      x.ok[q] = q != 1 || b % 2 == 0;                 // I_K: every other replicate left out
      x.log_value[q] = q == 4 && b == 0 ? inf : 0.01 * b;  // alpha of replicate 0 ran away
      x.se_log[q] = q == 3 && b == 5 ? 0.0 : 0.01;    // mu_I of replicate 5 has no se
    }
    ++b;
    return x;
  });
  // k = floor(0.025 x 40) = 1: the smallest and the largest t*.
  CHECK(r.used[0] == 39);
  CHECK(r.t_lo[0] == Approx(0).margin(1e-12));
  CHECK(r.t_hi[0] == Approx(38).epsilon(1e-12));
  CHECK(r.used[3] == 38);
  CHECK(r.t_hi[4] == inf);  // the runaway replicate is the largest alpha
  CHECK(r.t_lo[4] == Approx(1).epsilon(1e-12));
  // I_K: 20 replicates, k = floor(0.025 x 21) = 0: no order statistic, the interval is unbounded.
  CHECK(r.used[1] == 20);
  CHECK(r.t_lo[1] == -inf);
  CHECK(r.t_hi[1] == inf);
}

TEST_CASE("bootstrap silos take the data's depth and section spacing and well-mixed seeds", "[estimation][bootstrap]") {
  CrossSections s;
  for (int j = 1; j <= 189; ++j) s.add(0.05 * j, 0.1 * j);
  const SyntheticSiloOptions o = bootstrap_silo_options(s, 0.7, 0.15, 0.412, 0.528);
  CHECK(o.section_spacing == Approx(0.05));
  CHECK(o.depth == Approx(9.45));
  CHECK(o.kappa_K == 0.7);
  CHECK(o.mu_I == 0.528);
  CrossSections few;
  for (int j = 1; j <= 5; ++j) few.add(0.05 * j, 0.1 * j);
  CHECK_THROWS_WITH(bootstrap_silo_options(few, 0.7, 0.15, 0.412, 0.528), Catch::Contains("sections"));
  std::set<std::uint64_t> seeds;
  for (std::uint64_t seed = 20260613; seed < 20260623; ++seed)
    for (int b = 0; b < 20; ++b) seeds.insert(bootstrap_seed(seed, b));
  CHECK(seeds.size() == 200);
  CHECK(bootstrap_seed(20260613, 0) > (1ULL << 40));  // far from the small consecutive silo seeds
}

TEST_CASE("estimate: the bootstrap-t intervals are reproducible from the seed and keep the estimates and se",
          "[estimation][bootstrap]") {
  const SyntheticSilo silo = shallow_silo(20260613);
  Options o = fast_options(39);
  const Summary a = estimate(silo.wall, silo.sections, o);
  const Summary b = estimate(silo.wall, silo.sections, o);
  o.intervals.seed += 1;
  const Summary c = estimate(silo.wall, silo.sections, o);
  o.intervals.method = IntervalMethod::jackknife;
  const Summary j = estimate(silo.wall, silo.sections, o);
  INFO(a.message);
  REQUIRE(a.have_parameters);
  CHECK(a.interval_method == IntervalMethod::bootstrap_t);
  CHECK(a.interval_bootstrap_samples == 39);
  CHECK(j.interval_method == IntervalMethod::jackknife);
  CHECK(j.interval_bootstrap_samples == 0);
  const Estimate Summary::*q[kQuantities] = {&Summary::kappa_K, &Summary::I_K,   &Summary::mu_m,      &Summary::mu_I,
                                             &Summary::alpha,   &Summary::kappa, &Summary::intensity, &Summary::lambda};
  int differ = 0;
  for (auto m : q) {
    const Estimate &ea = a.*m, &eb = b.*m, &ec = c.*m, &ej = j.*m;
    CHECK(ea.lower == eb.lower);  // same seed: bit-identical
    CHECK(ea.upper == eb.upper);
    differ += ea.lower != ec.lower || ea.upper != ec.upper;
    CHECK(ea.value == ej.value);  // the estimates and standard errors are the jackknife's
    CHECK(ea.se == ej.se);
    CHECK(ea.lower < ea.value);
    CHECK(ea.upper > ea.value);
  }
  CHECK(differ == kQuantities);
}

TEST_CASE("estimate: the jackknife interval method is the log-scale t interval at B - 1 degrees of freedom",
          "[estimation][bootstrap]") {
  const SyntheticSilo silo = shallow_silo(20260614);
  Options o = fast_options(19);
  o.intervals.method = IntervalMethod::jackknife;
  const Summary s = estimate(silo.wall, silo.sections, o);
  REQUIRE(s.have_parameters);
  // B = floor(10 / 0.7) = 14 blocks: t_13 = 2.160368652
  const double t = 2.160368652;
  for (const Estimate& e : {s.mu_m, s.alpha, s.kappa, s.lambda}) {
    CHECK(e.lower == Approx(e.value * std::exp(-t * e.se / e.value)).epsilon(1e-8));
    CHECK(e.upper == Approx(e.value * std::exp(t * e.se / e.value)).epsilon(1e-8));
  }
}

TEST_CASE("IntervalOptions rejects fewer than 19 bootstrap samples naming the field", "[estimation][bootstrap]") {
  Options o;
  o.intervals.bootstrap_samples = 18;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("bootstrap_samples") && Catch::Contains("18"));
  o.intervals.bootstrap_samples = 199;
  o.intervals.cell = 0;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("cell"));
}

TEST_CASE("estimate: when no bootstrap silo can be drawn the jackknife intervals stay and a note says why",
          "[estimation][bootstrap]") {
  // Sections every 1.25 R over 10 R: fewer than 10 spacings, bootstrap_silo_options refuses.
  const SyntheticSilo full = shallow_silo(20260615);
  SyntheticSilo coarse{full.wall, {}};
  for (std::size_t j = 0; j < full.sections.size(); j += 25) coarse.sections.add(full.sections.x[j], full.sections.S[j]);
  const Summary s = estimate(coarse.wall, coarse.sections, fast_options(39));
  INFO(s.message);
  REQUIRE(s.have_parameters);
  CHECK(s.termination == Termination::success);
  CHECK(s.interval_method == IntervalMethod::jackknife);
  REQUIRE(s.notes.size() == 1);
  CHECK_THAT(s.notes[0], Catch::Contains("interval bootstrap") && Catch::Contains("jackknife"));
}

TEST_CASE("bootstrap_t_interval maps the t* order statistics back on the log scale", "[estimation][bootstrap]") {
  // value 2, se of log 0.8, t* order statistics -2.5 and 1.5: [2 exp(-1.2), 2 exp(2.0)].
  const std::array<double, 2> a = bootstrap_t_interval(2.0, 0.8, -2.5, 1.5);
  CHECK(a[0] == Approx(2 * std::exp(-1.2)).epsilon(1e-14));
  CHECK(a[1] == Approx(2 * std::exp(2.0)).epsilon(1e-14));
  // Symmetric t*: geometric symmetry (lower x upper = value^2), positive although t se > 1, so the
  // linear scale's value -/+ t se (lower end 1 - 1.6 < 0) would fail both checks.
  const std::array<double, 2> s = bootstrap_t_interval(1.0, 0.8, -2.0, 2.0);
  CHECK(s[0] > 0);
  CHECK(s[0] * s[1] == Approx(1.0).epsilon(1e-14));
  CHECK(s[1] - 1.0 > 1.0 - s[0]);
  const double inf = std::numeric_limits<double>::infinity();
  const std::array<double, 2> u = bootstrap_t_interval(1.0, 0.0, -inf, inf);  // no order statistic
  CHECK(u[0] == 0);
  CHECK(u[1] == inf);
}

TEST_CASE("estimate: at 5 R every bootstrap-t interval is positive and brackets the estimate; runaway replicates "
          "keep alpha's lower end above 0",
          "[estimation][bootstrap]") {
  SyntheticSiloOptions t;  // the paper's e = 4.00 values at depth 5 R (a cell of the coverage table)
  t.kappa_K = 0.86;
  t.I_K = 0.71;
  t.mu_m = 0.521;
  t.mu_I = 0.625;
  t.depth = 5;
  t.seed = 20260613;
  const SyntheticSilo silo = synthetic_silo(t);
  const Summary s = estimate(silo.wall, silo.sections, fast_options(39));
  INFO(s.message);
  REQUIRE(s.have_parameters);
  REQUIRE(s.interval_method == IntervalMethod::bootstrap_t);
  int wide = 0;
  for (const Estimate& e : {s.kappa_K, s.I_K, s.mu_m, s.mu_I, s.alpha, s.kappa, s.intensity, s.lambda}) {
    CHECK(e.lower > 0);
    CHECK(e.lower < e.value);
    CHECK(e.upper > e.value);
    CHECK(std::isfinite(e.upper));
    if (e.se > 0.5 * e.value) {
      // a linear-scale end value - t se would be below 0.5 value or negative for t > 1; the log
      // scale keeps value / lower = exp(t se / value) finite and > 1
      ++wide;
      CHECK(e.lower > 0);
    }
  }
  CHECK(wide >= 1);
  // At this depth (fit over 0-3 R against alpha = 2.9) replicate fits run away; entering them as
  // alpha* = +inf made t*_(39) infinite and alpha's lower end 0 here (and in 142 of the 394 silos of
  // this cell at B = 79, docs/estimation.md). With their own alpha* and se the end is > 0.
  CHECK(s.alpha.lower > 0);
  CHECK(std::isfinite(s.mu_m.upper));
  CHECK(std::isfinite(s.kappa.upper));
  CHECK(std::isfinite(s.lambda.upper));
}

TEST_CASE("estimate: the intensity's bootstrap-t interval is drawn from the shear world, mu_m = mean(G_h) / kappa_K",
          "[estimation][bootstrap]") {
  const SyntheticSilo silo = shallow_silo(20260616);
  Options o = fast_options(39);
  const Summary on = estimate(silo.wall, silo.sections, o);
  o.intervals.shear_world = false;
  const Summary off = estimate(silo.wall, silo.sections, o);
  INFO(on.message);
  REQUIRE(on.have_parameters);
  REQUIRE(on.interval_method == IntervalMethod::bootstrap_t);
  // Plateau::G_mean: the mean over the plateau h of the mean G window.
  ScanOptions scan = o.scan;
  scan.x_begin = on.x_min;
  scan.friction_ratio = on.plateau.mu_I_method;
  MovingAverageOptions m;
  m.x_begin = scan.x_begin;
  double G_mean = 0;
  for (double h : on.plateau.h_used) {
    const WindowSeries w = moving_averages(silo.wall, silo.sections, h, m);
    double sum = 0;
    for (double g : w.G) sum += g;
    G_mean += sum / static_cast<double>(w.size()) / static_cast<double>(on.plateau.h_used.size());
  }
  CHECK(on.plateau.G_mean == Approx(G_mean).epsilon(1e-12));
  const double kK = on.kappa_K.value, IK = on.I_K.value, muI = on.mu_I.value;
  CHECK(on.interval_shear_mu_m == Approx(G_mean / kK).epsilon(1e-12));
  CHECK(off.interval_shear_mu_m == 0);
  // The rule: the intensity's t* order statistics from B plateau-only replicates of the model at
  // (kappa_K, I_K, mu_m = G_mean / kappa_K, mu_I), seeds bootstrap_seed(seed, b), centred at the
  // estimate I = I_K mu_I^2 (the drawn model's own intensity).
  const double I = on.intensity.value, se_log = on.intensity.se / I;
  std::array<double, kQuantities> centre{};
  centre[6] = std::log(I);
  const BootstrapTResult t = bootstrap_t(bootstrap_silo_options(silo.sections, kK, IK, G_mean / kK, muI), 39,
                                         o.intervals.seed, centre, [&scan](const SyntheticSilo& x) {
                                           BootstrapReplicate r;
                                           const Plateau p = plateau_estimate(x.wall, x.sections, scan);
                                           const double v = p.I_K.value * p.mu_I.value * p.mu_I.value;
                                           const double var = p.cov[1][1] / (p.I_K.value * p.I_K.value) +
                                                              4 * p.cov[2][2] / (p.mu_I.value * p.mu_I.value) +
                                                              4 * p.cov[1][2] / (p.I_K.value * p.mu_I.value);
                                           r.ok[6] = true;
                                           r.log_value[6] = std::log(v);
                                           r.se_log[6] = std::sqrt(var);
                                           return r;
                                         });
  REQUIRE(t.used[6] >= 38);
  const std::array<double, 2> ends = bootstrap_t_interval(I, se_log, t.t_lo[6], t.t_hi[6]);
  CHECK(on.intensity.lower == Approx(ends[0]).epsilon(1e-9));
  CHECK(on.intensity.upper == Approx(ends[1]).epsilon(1e-9));
  CHECK((on.intensity.lower != off.intensity.lower && on.intensity.upper != off.intensity.upper));
  CHECK(on.intensity.value == off.intensity.value);
  CHECK(on.intensity.se == off.intensity.se);
  // The other seven keep the fitted model's intervals, bit for bit.
  for (auto q : {&Summary::kappa_K, &Summary::I_K, &Summary::mu_m, &Summary::mu_I, &Summary::alpha, &Summary::kappa,
                 &Summary::lambda}) {
    CHECK((on.*q).lower == (off.*q).lower);
    CHECK((on.*q).upper == (off.*q).upper);
  }
}
