// Compiled with -mavx2 -mfma; run only after the check in simd_kernels.cpp. Only intrinsics, SLEEF
// and the anonymous-namespace templates of simd_lanes.hpp are used, so no AVX2 code can stand in
// for a baseline definition at link time. Same operations, in the same order, as the AVX-512 kernels.
#include <immintrin.h>
#include <sleef.h>

#include "simd_kernels.hpp"
#include "simd_lanes.hpp"

namespace janssen::mc::detail {

namespace {

using V = __m256i;

// The ops of simd_lanes.hpp over 4 lanes.
struct Avx2 {
  using V = __m256i;
  using D = __m256d;
  static constexpr int kLanes = 4;
  static V set1(std::uint64_t x) { return _mm256_set1_epi64x(static_cast<long long>(x)); }
  static V iota() { return _mm256_setr_epi64x(0, 1, 2, 3); }
  static V zero() { return _mm256_setzero_si256(); }
  static V add(V a, V b) { return _mm256_add_epi64(a, b); }
  static V mul_epu32(V a, V b) { return _mm256_mul_epu32(a, b); }
  static V srl32(V a) { return _mm256_srli_epi64(a, 32); }
  static V sll32(V a) { return _mm256_slli_epi64(a, 32); }
  static V and_(V a, V b) { return _mm256_and_si256(a, b); }
  static V or_(V a, V b) { return _mm256_or_si256(a, b); }
  static V xor_(V a, V b) { return _mm256_xor_si256(a, b); }
  static D set1_pd(double x) { return _mm256_set1_pd(x); }
  static D add_pd(D a, D b) { return _mm256_add_pd(a, b); }
  static D sub_pd(D a, D b) { return _mm256_sub_pd(a, b); }
  static D mul_pd(D a, D b) { return _mm256_mul_pd(a, b); }
  static D as_pd(V a) { return _mm256_castsi256_pd(a); }
  static V as_int(D a) { return _mm256_castpd_si256(a); }
  static void storeu_pd(double* p, D a) { _mm256_storeu_pd(p, a); }
  static D log(D a) { return Sleef_finz_logd4_u10avx2(a); }
  static D exp(D a) { return Sleef_finz_expd4_u10avx2(a); }
  static D expm1(D a) { return Sleef_finz_expm1d4_u10avx2(a); }
  static bool all_above(D a, double t) { return _mm256_movemask_pd(_mm256_cmp_pd(a, _mm256_set1_pd(t), _CMP_GT_OQ)) == 0xf; }
};

// Philox4x64-10 of 8 blocks, two sets of 4 in the lanes; out[4 i + k] = word k of block first_block + i.
void philox8(std::uint64_t path, std::uint64_t substream, std::uint64_t first_block, std::uint64_t key0,
             std::uint64_t key1, std::uint64_t* out) {
  V xs[2][4];
  philox_lanes<Avx2, 2>(path, substream, first_block, key0, key1, xs);
  for (int s = 0; s < 2; ++s) {
    const V* x = xs[s];
    std::uint64_t* o = out + 16 * s;
    // 4 x 4 transpose: lanes to blocks.
    const V a = _mm256_unpacklo_epi64(x[0], x[1]), b = _mm256_unpackhi_epi64(x[0], x[1]);  // (x0 x1) of blocks 0,2 / 1,3
    const V c = _mm256_unpacklo_epi64(x[2], x[3]), d = _mm256_unpackhi_epi64(x[2], x[3]);
    _mm256_storeu_si256(reinterpret_cast<V*>(o), _mm256_permute2x128_si256(a, c, 0x20));
    _mm256_storeu_si256(reinterpret_cast<V*>(o + 4), _mm256_permute2x128_si256(b, d, 0x20));
    _mm256_storeu_si256(reinterpret_cast<V*>(o + 8), _mm256_permute2x128_si256(a, c, 0x31));
    _mm256_storeu_si256(reinterpret_cast<V*>(o + 12), _mm256_permute2x128_si256(b, d, 0x31));
  }
}

}  // namespace

void philox_avx2(std::uint64_t path, std::uint64_t substream, std::uint64_t first_block, std::uint64_t key0,
                 std::uint64_t key1, std::uint64_t* out) {
  static_assert(kPhiloxBlocks == 16, "two calls of 8 blocks");
  philox8(path, substream, first_block, key0, key1, out);
  philox8(path, substream, first_block + 8, key0, key1, out + 32);
}

void jumps_avx2(const std::uint64_t* words, int n, const JumpLaw& law, JumpBatch& out) {
  // u[2 i] = high, u[2 i + 1] = low half of word i as uniforms.
  alignas(32) double u[3 * kJumpBatch];
  const V mask = _mm256_set1_epi64x(0xffffffff);
  for (int i = 0; i < 3 * n / 2; i += 4) {
    const V w = _mm256_loadu_si256(reinterpret_cast<const V*>(words + i));
    const __m256d hi = uniform<Avx2>(_mm256_srli_epi64(w, 32)), lo = uniform<Avx2>(_mm256_and_si256(w, mask));
    const __m256d a = _mm256_unpacklo_pd(hi, lo), b = _mm256_unpackhi_pd(hi, lo);  // words 0,2 / 1,3
    _mm256_store_pd(u + 2 * i, _mm256_permute2f128_pd(a, b, 0x20));
    _mm256_store_pd(u + 2 * i + 4, _mm256_permute2f128_pd(a, b, 0x31));
  }
  const __m128i stride3 = _mm_setr_epi32(0, 3, 6, 9);
  const JumpConstants<Avx2> c(law);
  for (int b = 0; b < n; b += 4) {
    const double* ub = u + 3 * b;
    const __m256d u0 = _mm256_i32gather_pd(ub, stride3, 8), w = _mm256_i32gather_pd(ub + 1, stride3, 8);
    const __m256d u2 = _mm256_i32gather_pd(ub + 2, stride3, 8);
    jumps_lanes<Avx2>(u0, w, u2, law, c, b, out);
  }
}

}  // namespace janssen::mc::detail
