// `janssen ensemble`: realization seeds and scenes and the rank split (the statistics are tested in
// tests/estimation/test_ensemble.cpp, the end-to-end runs in check_ensemble.py).
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <set>
#include <stdexcept>

#include "ensemble.hpp"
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
