// `janssen ensemble`: realization seeds and scenes, the rank split, pooled estimates and the
// consistency test's false-alarm rate (the end-to-end runs are in check_ensemble.py).
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <set>
#include <stdexcept>

#include "ensemble.hpp"
#include "ensemble_analysis.hpp"
#include "scene.hpp"

using namespace janssen::cli;

TEST_CASE("ensemble: realization seeds are distinct 63-bit numbers that depend on the scene seed and the index",
          "[ensemble]") {
  std::set<std::uint64_t> seen;
  for (std::uint64_t i = 0; i < 10000; ++i) {
    const std::uint64_t s = realization_seed(1, i);
    CHECK(s < (std::uint64_t(1) << 63));
    seen.insert(s);
  }
  CHECK(seen.size() == 10000);
  CHECK(realization_seed(1, 5) == realization_seed(1, 5));  // no hidden state: the same whoever asks, when
  CHECK(realization_seed(2, 5) != realization_seed(1, 5));
  CHECK(realization_label(7) == "r0007");
  CHECK(realization_label(12345) == "r12345");
}

TEST_CASE("ensemble: a realization's scene is the base scene with only seed and name replaced", "[ensemble]") {
  const Scene base = load_scene("tiny");
  const std::string text = realization_scene_text(base, 3);
  const Scene r = parse_scene(text, "r0003/scene.toml", "scene");
  CHECK(r.name == "tiny-r0003");
  CHECK(r.fill.seed == realization_seed(base.fill.seed, 3));
  CHECK(r.fill.particles == base.fill.particles);
  CHECK(r.fill.aspect == base.fill.aspect);
  CHECK(r.fill.half_width == base.fill.half_width);
  CHECK(r.fill.fill_time_step == base.fill.fill_time_step);
  CHECK(r.material.friction == base.material.friction);
  CHECK(r.material.normal_stiffness == base.material.normal_stiffness);
  CHECK(text.find("# Tiny scene for end-to-end tests") != std::string::npos);  // comments kept
  CHECK(realization_scene_text(base, 3) == text);

  // Without seed and name keys, both are inserted before the first table.
  const Scene bare = parse_scene("[silo]\nwidth = 0.1\n", "bare.toml", "bare");
  const Scene rb = parse_scene(realization_scene_text(bare, 0), "r0000/scene.toml", "scene");
  CHECK(rb.name == "bare-r0000");
  CHECK(rb.fill.seed == realization_seed(1, 0));
  CHECK(rb.fill.half_width == 0.05);
  // A seed line with a trailing comment is replaced whole.
  const Scene commented = parse_scene("seed = 42   # my seed\n[silo]\nwidth = 0.1\n", "c.toml", "c");
  CHECK(parse_scene(realization_scene_text(commented, 1), "s.toml", "s").fill.seed == realization_seed(42, 1));
}

TEST_CASE("ensemble: the ranks together run every realization exactly once", "[ensemble]") {
  for (int size : {1, 2, 3, 7}) {
    std::multiset<int> all;
    for (int rank = 0; rank < size; ++rank)
      for (int i : realizations_of_rank(10, rank, size)) all.insert(i);
    CHECK(all.size() == 10);
    for (int i = 0; i < 10; ++i) CHECK(all.count(i) == 1);
  }
}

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
  EnsembleAnalysisOptions o;
  CHECK_NOTHROW(o.validate());
  o.alpha = 1;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("alpha"));
  o = {};
  o.h = 0;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("h = 0"));
}
