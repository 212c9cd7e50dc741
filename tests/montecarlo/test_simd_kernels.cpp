// The SIMD kernels of the Monte Carlo (janssen/src/mc/simd_kernels.hpp): every instruction set
// this CPU has gives Random123's Philox words and the same jump batches.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <Random123/philox.h>

#include "../../janssen/src/mc/simd_kernels.hpp"
#include "janssen/mc/random.hpp"

using namespace janssen::mc;

namespace {

std::vector<const detail::SimdKernels*> available() {
  std::vector<const detail::SimdKernels*> out;
  for (const char* name : {"scalar", "avx2", "avx512"})
    if (const auto* k = detail::simd_kernels_named(name)) out.push_back(k);
  return out;
}

// Relative difference in units of eps (0 when both are equal).
double eps_apart(double a, double b) {
  if (a == b) return 0;
  return std::abs(a - b) / std::max(std::abs(a), std::abs(b)) / std::numeric_limits<double>::epsilon();
}

}  // namespace

TEST_CASE("simd: the Philox kernels of every instruction set give Random123's Philox4x64-10 words",
          "[janssen][montecarlo]") {
  const std::uint64_t counters[][3] = {{0, 0, 0}, {7, 3, 1000}, {~0ull, ~0ull, ~0ull - 20}, {123456789, 0, 1ull << 40}};
  const std::uint64_t keys[][2] = {{1, 1}, {0, 0}, {~0ull, 0x9E3779B97F4A7C15ull}};
  for (const auto* k : available()) {
    INFO("kernel " << k->name);
    for (const auto& c : counters)
      for (const auto& key : keys) {
        std::uint64_t out[4 * detail::kPhiloxBlocks];
        k->philox(c[0], c[1], c[2], key[0], key[1], out);
        for (int i = 0; i < detail::kPhiloxBlocks; ++i) {
          const r123::Philox4x64::ctr_type ctr = {{c[0], c[1], c[2] + static_cast<std::uint64_t>(i), 0}};
          const r123::Philox4x64::ctr_type want = r123::Philox4x64()(ctr, {{key[0], key[1]}});
          for (int w = 0; w < 4; ++w) CHECK(out[4 * i + w] == want.v[w]);
        }
      }
  }
}

TEST_CASE("simd: fill_u64 gives the words of successive next_u64 calls, however the request is split",
          "[janssen][montecarlo]") {
  RandomStream a(5, 9, 11), b(5, 9, 11);
  std::vector<std::uint64_t> want(1000), got;
  for (auto& w : want) w = a.next_u64();
  for (std::size_t n : {1, 3, 24, 31, 32, 33, 100, 7, 769}) {
    std::vector<std::uint64_t> part(n);
    b.fill_u64(part.data(), n);
    got.insert(got.end(), part.begin(), part.end());
  }
  REQUIRE(got.size() == want.size());
  CHECK(got == want);
  // Interleaved with single words too.
  RandomStream c(5, 9, 11);
  std::vector<std::uint64_t> mixed;
  while (mixed.size() < 1000) {
    mixed.push_back(c.next_u64());
    std::uint64_t two[24];
    c.fill_u64(two, 24);
    mixed.insert(mixed.end(), two, two + 24);
  }
  mixed.resize(1000);
  CHECK(mixed == want);
}

TEST_CASE("simd: AVX2 and AVX-512 jump batches are bit-identical and the scalar one is within 8 eps of them, "
          "times (1 + |J|) for exp(-J)",
          "[janssen][montecarlo]") {
  const auto kernels = available();
  INFO(kernels.size() << " kernel sets on this CPU; chosen: " << detail::simd_kernels().name);
  detail::JumpLaw laws[3];
  laws[0] = {1 / 9.4, 4.85, 1 / 6.577, 0.0061, true};  // the paper point
  laws[1] = {1 / 3.0, 0.7, 100.0, 0.0, true};          // no drift compensation
  laws[2] = {1 / 50.0, 12.0, 0.5, 3e-6, false};        // jumps only
  RandomStream rng(3, 77, 0);
  for (const auto& law : laws) {
    double worst_scalar = 0;
    for (int rep = 0; rep < 200; ++rep) {
      std::uint64_t words[3 * detail::kJumpBatch / 2];
      rng.fill_u64(words, 3 * detail::kJumpBatch / 2);
      if (rep == 0) words[0] = 0;  // extreme uniforms: 2^-33 and 1 - 2^-33
      if (rep == 1) words[0] = ~0ull;
      std::vector<detail::JumpBatch> out(kernels.size());
      for (std::size_t k = 0; k < kernels.size(); ++k) kernels[k]->jumps(words, detail::kJumpBatch, law, out[k]);
      for (std::size_t k = 1; k < kernels.size(); ++k)
        for (int b = 0; b < detail::kJumpBatch; ++b) {
          INFO(kernels[k]->name << " jump " << b);
          const detail::JumpBatch &s = out[0], &v = out[k];
          CHECK(v.w[b] == s.w[b]);  // the uniforms are exact
          // exp(-J) carries J's relative rounding times J: scaled by 1 + J.
          const double scale = 1 + std::abs(std::log(s.keep[b]));
          worst_scalar = std::max({worst_scalar, eps_apart(v.spacing[b], s.spacing[b]), eps_apart(v.keep[b], s.keep[b]) / scale});
          if (law.steps)
            worst_scalar = std::max({worst_scalar, eps_apart(v.A[b], s.A[b]) / scale, eps_apart(v.B[b], s.B[b]) / scale});
          if (k == 2) {  // avx512 against avx2
            const detail::JumpBatch& a = out[1];
            CHECK(v.spacing[b] == a.spacing[b]);
            CHECK(v.keep[b] == a.keep[b]);
            if (law.steps) {
              CHECK(v.A[b] == a.A[b]);
              CHECK(v.B[b] == a.B[b]);
            }
          }
        }
    }
    INFO("largest scalar-SIMD difference " << worst_scalar << " eps");
    CHECK(worst_scalar <= 8);
  }
}
