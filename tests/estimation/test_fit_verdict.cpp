// The verdict on the Janssen fit (fit_verdict.hpp) and the runaway fit (procedure.hpp).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "janssen/estimation/fit_verdict.hpp"
#include "janssen/estimation/procedure.hpp"
#include "janssen/estimation/synthetic.hpp"

using namespace janssen::estimation;

namespace {

Options fast_options() {
  Options o;
  o.gof_h = {};
  o.prediction_points = 2;
  o.top_layer = 0;  // synthetic silos have no hydrostatic top layer
  o.verdict.bootstrap_samples = 49;
  o.intervals.method = IntervalMethod::jackknife;  // the intervals are not tested here
  return o;
}

SyntheticSilo silo(std::uint64_t seed, double depth) {
  SyntheticSiloOptions o;
  o.seed = seed;
  o.depth = depth;
  return synthetic_silo(o);
}

}  // namespace

TEST_CASE("verdict: p-values on silos drawn from the model are uniform (Kolmogorov-Smirnov at a 1% false-alarm rate)",
          "[estimation][statistical]") {
  // 60 silos of depth 12 R, 49 bootstrap profiles each. Under the model the p-values are uniform on
  // the grid k / 50; the KS distance to the uniform law of 60 values exceeds 1.63 / sqrt(60) = 0.210
  // with probability 1% (the grid's step 0.02 adds at most 0.02). Seeds fixed.
  const Options o = fast_options();
  std::vector<double> p;
  for (std::uint64_t seed = 500; seed < 560; ++seed) {
    const SyntheticSilo s = silo(seed, 12);
    const Summary r = estimate(s.wall, s.sections, o);
    REQUIRE(r.verdict.tested);
    p.push_back(r.verdict.p_value);
  }
  std::sort(p.begin(), p.end());
  double D = 0;
  const double n = static_cast<double>(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) D = std::max({D, p[i] - i / n, (i + 1) / n - p[i]});
  INFO("KS distance " << D);
  CHECK(D < 0.21 + 0.02);
  const long rejected = std::count_if(p.begin(), p.end(), [](double v) { return v <= 0.02; });
  CHECK(rejected <= 4);  // p <= 0.02 has probability 0.02 per silo; P(Binomial(60, 0.02) > 4) = 0.008
}

TEST_CASE("verdict: a profile with a linear trend added to S is rejected", "[estimation][statistical]") {
  // S + 0.3 x keeps rising by 0.3 per R below the saturation the model predicts: with 99 bootstrap
  // profiles every one of 5 silos (depth 12 R) must be rejected (p <= 0.01: no bootstrap profile as
  // extreme), while the same silos without the trend are rejected at most once (rate 1% each).
  Options o = fast_options();
  o.verdict.bootstrap_samples = 99;
  int rejected = 0, rejected_clean = 0;
  for (std::uint64_t seed = 700; seed < 705; ++seed) {
    SyntheticSilo s = silo(seed, 12);
    const Summary clean = estimate(s.wall, s.sections, o);
    rejected_clean += clean.verdict.verdict == "rejected";
    for (std::size_t j = 0; j < s.sections.size(); ++j) s.sections.S[j] += 0.3 * s.sections.x[j];
    const Summary r = estimate(s.wall, s.sections, o);
    INFO("seed " << seed << ": p = " << r.verdict.p_value << ", T = " << r.verdict.statistic);
    CHECK(r.verdict.verdict == "rejected");
    rejected += r.verdict.verdict == "rejected";
  }
  CHECK(rejected == 5);
  CHECK(rejected_clean <= 1);
}

TEST_CASE("runaway: a profile above the hydrostatic line leaves mu_m, kappa and lambda undefined with the reason",
          "[estimation]") {
  // S = 1.02 x (the floor carries more than the weight): the fit runs away; the wall group and the
  // intensity stay estimated, the termination is partial and says why.
  SyntheticSilo s = silo(800, 12);
  for (std::size_t j = 0; j < s.sections.size(); ++j) s.sections.S[j] = 1.02 * s.sections.x[j];
  const Summary r = estimate(s.wall, s.sections, fast_options());
  CHECK(r.runaway);
  CHECK_FALSE(r.have_parameters);
  CHECK(r.have_plateau);
  CHECK(r.have_intensity);
  CHECK(r.termination == Termination::partial);
  CHECK(r.verdict.verdict == "runaway");
  CHECK_THAT(r.message, Catch::Contains("runaway"));
  CHECK_FALSE(r.runaway_reason.empty());
  CHECK(std::isfinite(r.intensity.value));
}

TEST_CASE("verdict: bad options name the field", "[estimation]") {
  FitVerdictOptions v;
  v.bootstrap_samples = 5;
  CHECK_THROWS_WITH(v.validate(), Catch::Contains("bootstrap_samples"));
  v = {};
  v.level = 1;
  CHECK_THROWS_WITH(v.validate(), Catch::Contains("level"));
}
