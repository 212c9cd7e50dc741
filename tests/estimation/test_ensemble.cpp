// janssen::estimation ensemble statistics (ensemble.hpp): pooled estimates and Cochran's Q, the
// spread test's false-alarm rate and power, the analysis of members on plain arrays.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "janssen/estimation/ensemble.hpp"
#include "janssen/estimation/synthetic.hpp"

using namespace janssen::estimation;

TEST_CASE("ensemble: pooled estimates and Cochran's Q match a hand computation", "[ensemble][statistical]") {
  // theta = 1, 2, 4 with se = 1, 1, 2: m = 7/3, s^2 = 7/3, weighted mean 16/9, Q = 17/9,
  // P(chi2(2) >= Q) = exp(-Q/2); rms se = sqrt(2). Tolerance 8 machine epsilons (relative).
  const double nan = std::nan("");
  const PooledEstimate p = pool_estimates("kappa_K", {1, 2, nan, 4}, {1, 1, 0.5, 2});
  const double eps = 8 * std::numeric_limits<double>::epsilon();
  CHECK(p.n == 3);
  CHECK(p.mean == Approx(7.0 / 3).epsilon(eps));
  CHECK(p.sd == Approx(std::sqrt(7.0 / 3)).epsilon(eps));
  CHECK(p.se == Approx(std::sqrt(7.0 / 9)).epsilon(eps));
  CHECK(p.rms_within_se == Approx(std::sqrt(2.0)).epsilon(eps));
  CHECK(p.cochran_q == Approx(17.0 / 9).epsilon(eps));
  CHECK(p.cochran_p == Approx(std::exp(-17.0 / 18)).epsilon(64 * eps));
  const PooledEstimate one = pool_estimates("x", {2}, {0.1});
  CHECK(one.n == 1);
  CHECK(std::isnan(one.sd));
  CHECK(std::isnan(one.cochran_q));
  CHECK_THROWS_AS(depth_test(1, {1.0}, 1, 1), std::invalid_argument);
  CHECK_THROWS_AS(depth_test(1, {1.0, 2.0}, 1, 0), std::invalid_argument);
}

TEST_CASE("ensemble: the spread test rejects at its nominal rate under the model and detects a doubled sd",
          "[ensemble][statistical]") {
  // 4000 ensembles of n = 8 normal S values with the model's mean 3 and sd 0.5. Under the model the
  // rejection rate at p < 0.05 is 0.05 for z and T; binomial SE sqrt(0.05 0.95 / 4000) = 0.0034, so
  // the tolerance 0.015 (4.4 SE) has a false-alarm rate < 1e-5. With the true sd doubled,
  // P(T rejects) = P(4 chi2(7) > 16.01) + P(4 chi2(7) < 1.69) = 0.78; we require > 0.7.
  std::mt19937_64 rng(20261213);
  const int ensembles = 4000, n = 8;
  int z_reject = 0, t_reject = 0, t_reject_wide = 0;
  for (int e = 0; e < ensembles; ++e) {
    std::normal_distribution<double> model(3.0, 0.5), wide(3.0, 1.0);
    std::vector<double> s, w;
    for (int i = 0; i < n; ++i) {
      s.push_back(model(rng));
      w.push_back(wide(rng));
    }
    const DepthTest t = depth_test(2.0, s, 3.0, 0.5);
    z_reject += t.z_p < 0.05;
    t_reject += t.chi2_p < 0.05;
    t_reject_wide += depth_test(2.0, w, 3.0, 0.5).chi2_p < 0.05;
  }
  CHECK(std::abs(z_reject / double(ensembles) - 0.05) < 0.015);
  CHECK(std::abs(t_reject / double(ensembles) - 0.05) < 0.015);
  CHECK(t_reject_wide / double(ensembles) > 0.7);
}

TEST_CASE("ensemble: analysis options name the bad field", "[ensemble]") {
  EnsembleOptions o;
  CHECK_NOTHROW(o.validate());
  o.alpha = 1;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("alpha"));
  o = {};
  o.h = 0;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("h = 0"));
}

TEST_CASE("ensemble: members drawn from the model give S functions within 4 SE of the model and a consistent spread",
          "[ensemble][statistical]") {
  // 40 synthetic silos (depth 12 R) with the true parameters as their estimates: the pooled means are
  // the truth, the ensemble mean of S(x) lies within 4 SE (model sd / sqrt(n)) of E S at every grid
  // point (S is smooth: about 3 independent depths, so the family rate is below 1e-3), and the
  // Bonferroni spread test at 5% accepts (the seeds are fixed; this run passes with min p = 0.06).
  const std::vector<std::string> names = {"kappa_K", "I_K", "mu_m", "mu_I", "alpha"};
  std::vector<EnsembleMember> members;
  SyntheticSiloOptions o;
  o.depth = 12;
  for (int i = 0; i < 40; ++i) {
    o.seed = 1000 + std::uint64_t(i);
    const SyntheticSilo silo = synthetic_silo(o);
    EnsembleMember m;
    m.label = "m" + std::to_string(i);
    m.estimated = true;
    m.value = {o.kappa_K, o.I_K, o.mu_m, o.mu_I, 3.6};
    m.se = {0.1, 0.05, 0.05, 0.07, 0.4};
    m.wall = silo.wall;
    m.sections = silo.sections;
    members.push_back(m);
  }
  const EnsembleAnalysis a = analyse_ensemble(members, names);
  REQUIRE(a.have_model);
  CHECK(a.pooled[0].mean == Approx(o.kappa_K).epsilon(1e-14));
  CHECK(a.pooled[0].cochran_q == Approx(0).margin(1e-20));
  REQUIRE(a.model_S.S_mean.size() == a.x.size());
  double worst = 0;
  for (std::size_t k = 0; k < a.x.size(); ++k)
    worst = std::max(worst, std::abs(a.S_function.mean[k] - a.model_S.S_mean[k]) / (a.model_S.S_sd[k] / std::sqrt(40.0)));
  CHECK(worst < 4);
  CHECK(a.tested);
  CHECK(a.tests.size() == 9);  // x = 2 ... 10: below the top layer 1, above 12 - bottom layer 2
  CHECK(a.top_tests.size() == 2);  // x = 0.5, 1
  CHECK(a.consistent);
  CHECK(a.windows.series.size() == 40);
  CHECK(a.windows.K.mean.size() == a.windows.x_begin.size());

  members[3].value.pop_back();
  CHECK_THROWS_WITH(analyse_ensemble(members, names), Catch::Contains("m3"));
  CHECK_THROWS_AS(analyse_ensemble({}, names), std::invalid_argument);
}
