// Compiled with -mavx512f -mavx2 -mfma; run only after the check in simd_kernels.cpp. Only
// intrinsics and SLEEF are used (no inline functions of other headers), so no AVX-512 code can
// stand in for a baseline definition at link time.
#include <immintrin.h>
#include <sleef.h>

#include "simd_kernels.hpp"

namespace janssen::mc::detail {

namespace {

using V = __m512i;

// (hi, lo) of the 128-bit products a b, a = a1 2^32 + a0 (a0, a1 in the low halves of the lanes).
inline V mulhilo(V a0, V a1, V b, V& hi) {
  const V mask = _mm512_set1_epi64(0xffffffff);
  const V b1 = _mm512_srli_epi64(b, 32);
  const V ll = _mm512_mul_epu32(a0, b), lh = _mm512_mul_epu32(a0, b1);
  const V hl = _mm512_mul_epu32(a1, b), hh = _mm512_mul_epu32(a1, b1);
  const V t = _mm512_add_epi64(hl, _mm512_srli_epi64(ll, 32));
  const V u = _mm512_add_epi64(lh, _mm512_and_si512(t, mask));
  hi = _mm512_add_epi64(_mm512_add_epi64(hh, _mm512_srli_epi64(t, 32)), _mm512_srli_epi64(u, 32));
  return _mm512_or_si512(_mm512_slli_epi64(u, 32), _mm512_and_si512(ll, mask));
}

// (h + 1/2) 2^-32 for h < 2^32 in each lane (exact: 2^52 + h as bits, minus 2^52).
inline __m512d uniform(V h) {
  const __m512d two52 = _mm512_set1_pd(0x1.0p52);
  const __m512d d = _mm512_sub_pd(_mm512_castsi512_pd(_mm512_or_si512(h, _mm512_castpd_si512(two52))), two52);
  return _mm512_mul_pd(_mm512_add_pd(d, _mm512_set1_pd(0.5)), _mm512_set1_pd(0x1.0p-32));
}

}  // namespace

// Philox4x64-10 (Salmon et al. 2011; multipliers and Weyl constants as Random123's), 8 blocks
// in the lanes.
void philox_avx512(std::uint64_t path, std::uint64_t substream, std::uint64_t first_block, std::uint64_t key0,
                   std::uint64_t key1, std::uint64_t* out) {
  constexpr std::uint64_t kM0 = 0xD2E7470EE14C6C93ULL, kM1 = 0xCA5A826395121157ULL;
  constexpr std::uint64_t kW0 = 0x9E3779B97F4A7C15ULL, kW1 = 0xBB67AE8584CAA73BULL;
  const V m0_lo = _mm512_set1_epi64(static_cast<long long>(kM0 & 0xffffffff));
  const V m0_hi = _mm512_set1_epi64(static_cast<long long>(kM0 >> 32));
  const V m1_lo = _mm512_set1_epi64(static_cast<long long>(kM1 & 0xffffffff));
  const V m1_hi = _mm512_set1_epi64(static_cast<long long>(kM1 >> 32));
  V x0 = _mm512_set1_epi64(static_cast<long long>(path));
  V x1 = _mm512_set1_epi64(static_cast<long long>(substream));
  V x2 = _mm512_add_epi64(_mm512_set1_epi64(static_cast<long long>(first_block)), _mm512_setr_epi64(0, 1, 2, 3, 4, 5, 6, 7));
  V x3 = _mm512_setzero_si512();
  std::uint64_t k0 = key0, k1 = key1;
  for (int r = 0; r < 10; ++r) {
    if (r > 0) {
      k0 += kW0;
      k1 += kW1;
    }
    V hi0, hi1;
    const V lo0 = mulhilo(m0_lo, m0_hi, x0, hi0);
    const V lo1 = mulhilo(m1_lo, m1_hi, x2, hi1);
    const V y0 = _mm512_xor_si512(_mm512_xor_si512(hi1, x1), _mm512_set1_epi64(static_cast<long long>(k0)));
    const V y2 = _mm512_xor_si512(_mm512_xor_si512(hi0, x3), _mm512_set1_epi64(static_cast<long long>(k1)));
    x0 = y0;
    x1 = lo1;
    x2 = y2;
    x3 = lo0;
  }
  // Lanes to blocks, out[4 i + k] = x_k[i]: a, b, c, d hold (x0 x1) and (x2 x3) of even and odd
  // blocks in their 128-bit lanes; output vector m = blocks 2m, 2m + 1.
  const V a = _mm512_unpacklo_epi64(x0, x1), b = _mm512_unpackhi_epi64(x0, x1);
  const V c = _mm512_unpacklo_epi64(x2, x3), d = _mm512_unpackhi_epi64(x2, x3);
  const V low = _mm512_setr_epi64(0, 1, 8, 9, 2, 3, 10, 11), high = _mm512_setr_epi64(4, 5, 12, 13, 6, 7, 14, 15);
  const V ac_lo = _mm512_permutex2var_epi64(a, low, c), bd_lo = _mm512_permutex2var_epi64(b, low, d);
  const V ac_hi = _mm512_permutex2var_epi64(a, high, c), bd_hi = _mm512_permutex2var_epi64(b, high, d);
  _mm512_storeu_si512(out, _mm512_shuffle_i64x2(ac_lo, bd_lo, _MM_SHUFFLE(1, 0, 1, 0)));
  _mm512_storeu_si512(out + 8, _mm512_shuffle_i64x2(ac_lo, bd_lo, _MM_SHUFFLE(3, 2, 3, 2)));
  _mm512_storeu_si512(out + 16, _mm512_shuffle_i64x2(ac_hi, bd_hi, _MM_SHUFFLE(1, 0, 1, 0)));
  _mm512_storeu_si512(out + 24, _mm512_shuffle_i64x2(ac_hi, bd_hi, _MM_SHUFFLE(3, 2, 3, 2)));
}

namespace {

// Lanes j of u[3 j + c], j = 0..7, from u[0..23] in v0, v1, v2: lanes below 16 - c from (v0, v1),
// the rest from v2.
inline __m512d stride3(__m512d v0, __m512d v1, __m512d v2, int c) {
  const V from01 = _mm512_add_epi64(_mm512_setr_epi64(0, 3, 6, 9, 12, 15, 0, 0), _mm512_set1_epi64(c));
  const __m512d p = _mm512_permutex2var_pd(v0, from01, v1);
  const V from2 = c == 0   ? _mm512_setr_epi64(0, 1, 2, 3, 4, 5, 10, 13)
                  : c == 1 ? _mm512_setr_epi64(0, 1, 2, 3, 4, 8, 11, 14)
                           : _mm512_setr_epi64(0, 1, 2, 3, 4, 9, 12, 15);
  return _mm512_permutex2var_pd(p, from2, v2);
}

}  // namespace

void jumps_avx512(const std::uint64_t* words, const JumpLaw& law, JumpBatch& out) {
  // u[2 i] = high, u[2 i + 1] = low half of word i as uniforms.
  alignas(64) double u[3 * kJumpBatch];
  const V mask = _mm512_set1_epi64(0xffffffff);
  const V first = _mm512_setr_epi64(0, 8, 1, 9, 2, 10, 3, 11), second = _mm512_setr_epi64(4, 12, 5, 13, 6, 14, 7, 15);
  for (int i = 0; i < 3 * kJumpBatch / 2; i += 8) {
    const V w = _mm512_loadu_si512(words + i);
    const __m512d hi = uniform(_mm512_srli_epi64(w, 32)), lo = uniform(_mm512_and_si512(w, mask));
    _mm512_store_pd(u + 2 * i, _mm512_permutex2var_pd(hi, first, lo));
    _mm512_store_pd(u + 2 * i + 8, _mm512_permutex2var_pd(hi, second, lo));
  }
  const __m512d minus_inv_rate = _mm512_set1_pd(-law.inv_rate), minus_ell = _mm512_set1_pd(-law.ell);
  const __m512d inv_lambda = _mm512_set1_pd(law.inv_lambda);
  const __m512d minus_drift = _mm512_set1_pd(-law.drift), minus_inv_drift = _mm512_set1_pd(-1 / law.drift);
  for (int b = 0; b < kJumpBatch; b += 8) {
    const double* ub = u + 3 * b;
    const __m512d v0 = _mm512_load_pd(ub), v1 = _mm512_load_pd(ub + 8), v2 = _mm512_load_pd(ub + 16);
    const __m512d u0 = stride3(v0, v1, v2, 0), w = stride3(v0, v1, v2, 1), u2 = stride3(v0, v1, v2, 2);
    const __m512d spacing = _mm512_mul_pd(Sleef_finz_logd8_u10avx512f(u0), minus_inv_rate);
    const __m512d t = Sleef_finz_expd8_u10avx512f(_mm512_mul_pd(minus_ell, w));
    const __m512d keep = Sleef_finz_expd8_u10avx512f(_mm512_mul_pd(_mm512_mul_pd(t, Sleef_finz_logd8_u10avx512f(u2)), inv_lambda));
    _mm512_storeu_pd(out.spacing + b, spacing);
    _mm512_storeu_pd(out.w + b, w);
    _mm512_storeu_pd(out.keep + b, keep);
    if (!law.steps) continue;
    if (law.drift > 0) {
      const __m512d em1 = Sleef_finz_expm1d8_u10avx512f(_mm512_mul_pd(minus_drift, spacing));
      _mm512_storeu_pd(out.A + b, _mm512_mul_pd(_mm512_add_pd(_mm512_set1_pd(1.0), em1), keep));
      _mm512_storeu_pd(out.B + b, _mm512_mul_pd(_mm512_mul_pd(em1, minus_inv_drift), keep));
    } else {
      _mm512_storeu_pd(out.A + b, keep);
      _mm512_storeu_pd(out.B + b, _mm512_mul_pd(spacing, keep));
    }
  }
}

}  // namespace janssen::mc::detail
