// Compiled with -mavx2 -mfma; run only after the check in simd_kernels.cpp. Only intrinsics and
// SLEEF are used (no inline functions of other headers), so no AVX2 code can stand in for a
// baseline definition at link time. Same operations, in the same order, as the AVX-512 kernels.
#include <immintrin.h>
#include <sleef.h>

#include "simd_kernels.hpp"

namespace janssen::mc::detail {

namespace {

using V = __m256i;

// (hi, lo) of the 128-bit products a b, a = a1 2^32 + a0 (a0, a1 in the low halves of the lanes).
inline V mulhilo(V a0, V a1, V b, V& hi) {
  const V mask = _mm256_set1_epi64x(0xffffffff);
  const V b1 = _mm256_srli_epi64(b, 32);
  const V ll = _mm256_mul_epu32(a0, b), lh = _mm256_mul_epu32(a0, b1);
  const V hl = _mm256_mul_epu32(a1, b), hh = _mm256_mul_epu32(a1, b1);
  const V t = _mm256_add_epi64(hl, _mm256_srli_epi64(ll, 32));
  const V u = _mm256_add_epi64(lh, _mm256_and_si256(t, mask));
  hi = _mm256_add_epi64(_mm256_add_epi64(hh, _mm256_srli_epi64(t, 32)), _mm256_srli_epi64(u, 32));
  return _mm256_or_si256(_mm256_slli_epi64(u, 32), _mm256_and_si256(ll, mask));
}

// (h + 1/2) 2^-32 for h < 2^32 in each lane (exact: 2^52 + h as bits, minus 2^52).
inline __m256d uniform(V h) {
  const __m256d two52 = _mm256_set1_pd(0x1.0p52);
  const __m256d d = _mm256_sub_pd(_mm256_castsi256_pd(_mm256_or_si256(h, _mm256_castpd_si256(two52))), two52);
  return _mm256_mul_pd(_mm256_add_pd(d, _mm256_set1_pd(0.5)), _mm256_set1_pd(0x1.0p-32));
}

// Philox4x64-10 of 4 blocks in the lanes; out[4 i + k] = word k of block first_block + i.
void philox4(std::uint64_t path, std::uint64_t substream, std::uint64_t first_block, std::uint64_t key0,
             std::uint64_t key1, std::uint64_t* out) {
  constexpr std::uint64_t kM0 = 0xD2E7470EE14C6C93ULL, kM1 = 0xCA5A826395121157ULL;
  constexpr std::uint64_t kW0 = 0x9E3779B97F4A7C15ULL, kW1 = 0xBB67AE8584CAA73BULL;
  const V m0_lo = _mm256_set1_epi64x(static_cast<long long>(kM0 & 0xffffffff));
  const V m0_hi = _mm256_set1_epi64x(static_cast<long long>(kM0 >> 32));
  const V m1_lo = _mm256_set1_epi64x(static_cast<long long>(kM1 & 0xffffffff));
  const V m1_hi = _mm256_set1_epi64x(static_cast<long long>(kM1 >> 32));
  V x0 = _mm256_set1_epi64x(static_cast<long long>(path));
  V x1 = _mm256_set1_epi64x(static_cast<long long>(substream));
  V x2 = _mm256_add_epi64(_mm256_set1_epi64x(static_cast<long long>(first_block)), _mm256_setr_epi64x(0, 1, 2, 3));
  V x3 = _mm256_setzero_si256();
  std::uint64_t k0 = key0, k1 = key1;
  for (int r = 0; r < 10; ++r) {
    if (r > 0) {
      k0 += kW0;
      k1 += kW1;
    }
    V hi0, hi1;
    const V lo0 = mulhilo(m0_lo, m0_hi, x0, hi0);
    const V lo1 = mulhilo(m1_lo, m1_hi, x2, hi1);
    const V y0 = _mm256_xor_si256(_mm256_xor_si256(hi1, x1), _mm256_set1_epi64x(static_cast<long long>(k0)));
    const V y2 = _mm256_xor_si256(_mm256_xor_si256(hi0, x3), _mm256_set1_epi64x(static_cast<long long>(k1)));
    x0 = y0;
    x1 = lo1;
    x2 = y2;
    x3 = lo0;
  }
  // 4 x 4 transpose: lanes to blocks.
  const V a = _mm256_unpacklo_epi64(x0, x1), b = _mm256_unpackhi_epi64(x0, x1);  // (x0 x1) of blocks 0,2 / 1,3
  const V c = _mm256_unpacklo_epi64(x2, x3), d = _mm256_unpackhi_epi64(x2, x3);
  _mm256_storeu_si256(reinterpret_cast<V*>(out), _mm256_permute2x128_si256(a, c, 0x20));
  _mm256_storeu_si256(reinterpret_cast<V*>(out + 4), _mm256_permute2x128_si256(b, d, 0x20));
  _mm256_storeu_si256(reinterpret_cast<V*>(out + 8), _mm256_permute2x128_si256(a, c, 0x31));
  _mm256_storeu_si256(reinterpret_cast<V*>(out + 12), _mm256_permute2x128_si256(b, d, 0x31));
}

}  // namespace

void philox_avx2(std::uint64_t path, std::uint64_t substream, std::uint64_t first_block, std::uint64_t key0,
                 std::uint64_t key1, std::uint64_t* out) {
  philox4(path, substream, first_block, key0, key1, out);
  philox4(path, substream, first_block + 4, key0, key1, out + 16);
}

void jumps_avx2(const std::uint64_t* words, const JumpLaw& law, JumpBatch& out) {
  // u[2 i] = high, u[2 i + 1] = low half of word i as uniforms.
  alignas(32) double u[3 * kJumpBatch];
  const V mask = _mm256_set1_epi64x(0xffffffff);
  for (int i = 0; i < 3 * kJumpBatch / 2; i += 4) {
    const V w = _mm256_loadu_si256(reinterpret_cast<const V*>(words + i));
    const __m256d hi = uniform(_mm256_srli_epi64(w, 32)), lo = uniform(_mm256_and_si256(w, mask));
    const __m256d a = _mm256_unpacklo_pd(hi, lo), b = _mm256_unpackhi_pd(hi, lo);  // words 0,2 / 1,3
    _mm256_store_pd(u + 2 * i, _mm256_permute2f128_pd(a, b, 0x20));
    _mm256_store_pd(u + 2 * i + 4, _mm256_permute2f128_pd(a, b, 0x31));
  }
  const __m128i stride3 = _mm_setr_epi32(0, 3, 6, 9);
  const __m256d minus_inv_rate = _mm256_set1_pd(-law.inv_rate), minus_ell = _mm256_set1_pd(-law.ell);
  const __m256d inv_lambda = _mm256_set1_pd(law.inv_lambda);
  const __m256d minus_drift = _mm256_set1_pd(-law.drift), minus_inv_drift = _mm256_set1_pd(-1 / law.drift);
  for (int b = 0; b < kJumpBatch; b += 4) {
    const double* ub = u + 3 * b;
    const __m256d u0 = _mm256_i32gather_pd(ub, stride3, 8), w = _mm256_i32gather_pd(ub + 1, stride3, 8);
    const __m256d u2 = _mm256_i32gather_pd(ub + 2, stride3, 8);
    const __m256d spacing = _mm256_mul_pd(Sleef_finz_logd4_u10avx2(u0), minus_inv_rate);
    const __m256d t = Sleef_finz_expd4_u10avx2(_mm256_mul_pd(minus_ell, w));
    const __m256d keep = Sleef_finz_expd4_u10avx2(_mm256_mul_pd(_mm256_mul_pd(t, Sleef_finz_logd4_u10avx2(u2)), inv_lambda));
    _mm256_storeu_pd(out.spacing + b, spacing);
    _mm256_storeu_pd(out.w + b, w);
    _mm256_storeu_pd(out.keep + b, keep);
    if (!law.steps) continue;
    if (law.drift > 0) {
      const __m256d em1 = Sleef_finz_expm1d4_u10avx2(_mm256_mul_pd(minus_drift, spacing));
      _mm256_storeu_pd(out.A + b, _mm256_mul_pd(_mm256_add_pd(_mm256_set1_pd(1.0), em1), keep));
      _mm256_storeu_pd(out.B + b, _mm256_mul_pd(_mm256_mul_pd(em1, minus_inv_drift), keep));
    } else {
      _mm256_storeu_pd(out.A + b, keep);
      _mm256_storeu_pd(out.B + b, _mm256_mul_pd(spacing, keep));
    }
  }
}

}  // namespace janssen::mc::detail
