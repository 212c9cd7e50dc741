// Compiled with -mavx512f -mavx2 -mfma; run only after the check in simd_kernels.cpp. Only
// intrinsics, SLEEF and the anonymous-namespace templates of simd_lanes.hpp are used, so no
// AVX-512 code can stand in for a baseline definition at link time.
#include <immintrin.h>
#include <sleef.h>

#include "simd_kernels.hpp"
#include "simd_lanes.hpp"

namespace janssen::mc::detail {

namespace {

using V = __m512i;

// The ops of simd_lanes.hpp over 8 lanes.
struct Avx512 {
  using V = __m512i;
  using D = __m512d;
  static constexpr int kLanes = 8;
  static V set1(std::uint64_t x) { return _mm512_set1_epi64(static_cast<long long>(x)); }
  static V iota() { return _mm512_setr_epi64(0, 1, 2, 3, 4, 5, 6, 7); }
  static V zero() { return _mm512_setzero_si512(); }
  static V add(V a, V b) { return _mm512_add_epi64(a, b); }
  static V mul_epu32(V a, V b) { return _mm512_mul_epu32(a, b); }
  static V srl32(V a) { return _mm512_srli_epi64(a, 32); }
  static V sll32(V a) { return _mm512_slli_epi64(a, 32); }
  static V and_(V a, V b) { return _mm512_and_si512(a, b); }
  static V or_(V a, V b) { return _mm512_or_si512(a, b); }
  static V xor_(V a, V b) { return _mm512_xor_si512(a, b); }
  static D set1_pd(double x) { return _mm512_set1_pd(x); }
  static D add_pd(D a, D b) { return _mm512_add_pd(a, b); }
  static D sub_pd(D a, D b) { return _mm512_sub_pd(a, b); }
  static D mul_pd(D a, D b) { return _mm512_mul_pd(a, b); }
  static D as_pd(V a) { return _mm512_castsi512_pd(a); }
  static V as_int(D a) { return _mm512_castpd_si512(a); }
  static void storeu_pd(double* p, D a) { _mm512_storeu_pd(p, a); }
  static D log(D a) { return Sleef_finz_logd8_u10avx512f(a); }
  static D exp(D a) { return Sleef_finz_expd8_u10avx512f(a); }
  static D expm1(D a) { return Sleef_finz_expm1d8_u10avx512f(a); }
  static bool all_above(D a, double t) { return _mm512_cmp_pd_mask(a, _mm512_set1_pd(t), _CMP_GT_OQ) == 0xff; }
};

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

// Philox4x64-10 of 16 blocks, two sets of 8 in the lanes; out[4 i + k] = word k of block first_block + i.
void philox_avx512(std::uint64_t path, std::uint64_t substream, std::uint64_t first_block, std::uint64_t key0,
                   std::uint64_t key1, std::uint64_t* out) {
  static_assert(kPhiloxBlocks == 16, "two sets of 8 lanes");
  V xs[2][4];
  philox_lanes<Avx512, 2>(path, substream, first_block, key0, key1, xs);
  for (int s = 0; s < 2; ++s) {
    const V* x = xs[s];
    std::uint64_t* o = out + 32 * s;
    // Lanes to blocks, o[4 i + k] = x_k[i]: a, b, c, d hold (x0 x1) and (x2 x3) of even and odd
    // blocks in their 128-bit lanes; output vector m = blocks 2m, 2m + 1.
    const V a = _mm512_unpacklo_epi64(x[0], x[1]), b = _mm512_unpackhi_epi64(x[0], x[1]);
    const V c = _mm512_unpacklo_epi64(x[2], x[3]), d = _mm512_unpackhi_epi64(x[2], x[3]);
    const V low = _mm512_setr_epi64(0, 1, 8, 9, 2, 3, 10, 11), high = _mm512_setr_epi64(4, 5, 12, 13, 6, 7, 14, 15);
    const V ac_lo = _mm512_permutex2var_epi64(a, low, c), bd_lo = _mm512_permutex2var_epi64(b, low, d);
    const V ac_hi = _mm512_permutex2var_epi64(a, high, c), bd_hi = _mm512_permutex2var_epi64(b, high, d);
    _mm512_storeu_si512(o, _mm512_shuffle_i64x2(ac_lo, bd_lo, _MM_SHUFFLE(1, 0, 1, 0)));
    _mm512_storeu_si512(o + 8, _mm512_shuffle_i64x2(ac_lo, bd_lo, _MM_SHUFFLE(3, 2, 3, 2)));
    _mm512_storeu_si512(o + 16, _mm512_shuffle_i64x2(ac_hi, bd_hi, _MM_SHUFFLE(1, 0, 1, 0)));
    _mm512_storeu_si512(o + 24, _mm512_shuffle_i64x2(ac_hi, bd_hi, _MM_SHUFFLE(3, 2, 3, 2)));
  }
}

void jumps_avx512(const std::uint64_t* words, int n, const JumpLaw& law, JumpBatch& out) {
  // u[2 i] = high, u[2 i + 1] = low half of word i as uniforms.
  alignas(64) double u[3 * kJumpBatch];
  const V mask = _mm512_set1_epi64(0xffffffff);
  const V first = _mm512_setr_epi64(0, 8, 1, 9, 2, 10, 3, 11), second = _mm512_setr_epi64(4, 12, 5, 13, 6, 14, 7, 15);
  for (int i = 0; i < 3 * n / 2; i += 8) {
    const V w = _mm512_loadu_si512(words + i);
    const __m512d hi = uniform<Avx512>(_mm512_srli_epi64(w, 32)), lo = uniform<Avx512>(_mm512_and_si512(w, mask));
    _mm512_store_pd(u + 2 * i, _mm512_permutex2var_pd(hi, first, lo));
    _mm512_store_pd(u + 2 * i + 8, _mm512_permutex2var_pd(hi, second, lo));
  }
  const JumpConstants<Avx512> c(law);
  for (int b = 0; b < n; b += 8) {
    const double* ub = u + 3 * b;
    const __m512d v0 = _mm512_load_pd(ub), v1 = _mm512_load_pd(ub + 8), v2 = _mm512_load_pd(ub + 16);
    jumps_lanes<Avx512>(stride3(v0, v1, v2, 0), stride3(v0, v1, v2, 1), stride3(v0, v1, v2, 2), law, c, b, out);
  }
}

}  // namespace janssen::mc::detail
