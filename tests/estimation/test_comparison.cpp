// Paired comparisons across common seeds and the Holm correction (comparison.hpp).
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "janssen/estimation/comparison.hpp"

using namespace janssen::estimation;

TEST_CASE("paired difference: a known set of pairs gives the t statistic and p of Student's t with n - 1 df",
          "[estimation]") {
  // d = (0.5, 1, 1.5): mean 1, sd 0.5, SE 0.5 / sqrt 3, t = 2 sqrt 3; for 2 df the tail is
  // P(T > t) = (1 - t / sqrt(t^2 + 2)) / 2, so p = 1 - sqrt(12 / 14).
  const PairedDifference d = paired_difference({1.0, 2.0, 4.0}, {0.5, 1.0, 2.5});
  CHECK(d.n == 3);
  CHECK(d.difference == Approx(1.0).epsilon(1e-15));
  CHECK(d.sd == Approx(0.5).epsilon(1e-14));
  CHECK(d.se == Approx(0.5 / std::sqrt(3.0)).epsilon(1e-14));
  CHECK(d.t == Approx(2 * std::sqrt(3.0)).epsilon(1e-14));
  CHECK(d.p == Approx(1 - std::sqrt(12.0 / 14.0)).epsilon(1e-12));
}

TEST_CASE("paired difference: a pair with a non-finite value is dropped, fewer than 2 pairs give no SE",
          "[estimation]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const PairedDifference d = paired_difference({1.0, nan, 4.0, 3.0}, {0.5, 1.0, 2.5, nan});
  CHECK(d.n == 2);
  CHECK(d.difference == Approx(1.0));
  const PairedDifference one = paired_difference({1.0, nan}, {0.0, 0.0});
  CHECK(one.n == 1);
  CHECK(one.difference == 1.0);
  CHECK(std::isnan(one.se));
  CHECK(std::isnan(one.p));
  const PairedDifference same = paired_difference({1.0, 2.0}, {1.0, 2.0});
  CHECK(same.difference == 0);
  CHECK(same.p == 1);
  CHECK_THROWS_AS(paired_difference({1.0}, {1.0, 2.0}), std::invalid_argument);
}

TEST_CASE("paired difference: under no difference the test rejects at its nominal rate", "[estimation]") {
  // 4000 studies of 6 pairs, a_i = common_i + noise, b_i = common_i + noise: P(p < 0.05) = 0.05,
  // binomial SE sqrt(0.05 0.95 / 4000) = 0.0034; accept within 4 SE.
  std::mt19937_64 rng(20240615);
  std::normal_distribution<double> common(0, 10), noise(0, 1);
  int rejected = 0;
  const int studies = 4000;
  for (int s = 0; s < studies; ++s) {
    std::vector<double> a, b;
    for (int i = 0; i < 6; ++i) {
      const double c = common(rng);
      a.push_back(c + noise(rng));
      b.push_back(c + noise(rng));
    }
    rejected += paired_difference(a, b).p < 0.05 ? 1 : 0;
  }
  CHECK(std::abs(double(rejected) / studies - 0.05) < 4 * std::sqrt(0.05 * 0.95 / studies));
}

TEST_CASE("Holm: a known list of p-values gets the step-down adjustment, non-finite entries stay out",
          "[estimation]") {
  // sorted 0.005, 0.01, 0.03, 0.04 (m = 4): 4 x 0.005 = 0.02, 3 x 0.01 = 0.03, 2 x 0.03 = 0.06,
  // max(0.06, 1 x 0.04) = 0.06.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<double> adj = holm_adjust({0.01, 0.04, nan, 0.03, 0.005});
  REQUIRE(adj.size() == 5);
  CHECK(adj[0] == Approx(0.03).epsilon(1e-14));
  CHECK(adj[1] == Approx(0.06).epsilon(1e-14));
  CHECK(std::isnan(adj[2]));
  CHECK(adj[3] == Approx(0.06).epsilon(1e-14));
  CHECK(adj[4] == Approx(0.02).epsilon(1e-14));
  CHECK(holm_adjust({0.6, 0.9}) == std::vector<double>{1.0, 1.0});
  CHECK_THROWS_AS(holm_adjust({1.5}), std::invalid_argument);
}
