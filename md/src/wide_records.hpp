#pragma once
// AVX2 helpers shared by the wide pair kernels (disk_kernel_wide.cpp, ellipse_kernel_wide.cpp),
// private to janssen::md: include only in files whose functions carry target("avx2") (without
// "fma", so that GCC cannot contract a * b + c).
#include <cstdint>

#include <immintrin.h>

#include "system_impl.hpp"

namespace janssen::md::detail::wide {

__attribute__((target("avx2"), always_inline)) inline __m256d neg(__m256d v) {
  return _mm256_xor_pd(v, _mm256_set1_pd(-0.0));
}
__attribute__((target("avx2"), always_inline)) inline __m256d abs(__m256d v) {
  return _mm256_andnot_pd(_mm256_set1_pd(-0.0), v);
}

// The pair arrays the record stores write (System::Impl's spring, pair_force, pair_view, pair_touch).
struct PairRecords {
  double* spring;
  PairForce* force;
  ContactView* view;
  std::uint32_t* touch;
};

// The records of four pairs ak[0..3] (contiguous: ak[l] = ak[0] + l): pairs apart get spring 0,
// force 0 (+0.0 bits, as clear_pair) and keep their view; touching: the bit l of `touching`, the
// lanes of the mask `touch`.
__attribute__((target("avx2"), always_inline)) inline void store_records(const PairRecords& d, const std::uint32_t* ak,
                                                                         bool contiguous, int touching, __m256d touch,
                                                                         __m256d xi_s, __m256d fx, __m256d fy,
                                                                         __m256d ti, __m256d tj, __m256d nx, __m256d ny,
                                                                         __m256d cx, __m256d cy, __m256d overlap,
                                                                         __m256d fn, __m256d ft) {
  static_assert(sizeof(PairForce) == 4 * sizeof(double), "PairForce is four doubles");
  static_assert(sizeof(ContactView) == 7 * sizeof(double), "ContactView is seven doubles");
  const __m256d m = touch;
  xi_s = _mm256_and_pd(xi_s, m);
  const __m256d fxm = _mm256_and_pd(fx, m), fym = _mm256_and_pd(fy, m);
  const __m256d tim = _mm256_and_pd(ti, m), tjm = _mm256_and_pd(tj, m);
  const __m256d t0 = _mm256_unpacklo_pd(fxm, fym), t1 = _mm256_unpackhi_pd(fxm, fym);  // fx0 fy0 fx2 fy2, ...
  const __m256d t2 = _mm256_unpacklo_pd(tim, tjm), t3 = _mm256_unpackhi_pd(tim, tjm);
  _mm256_storeu_pd(&d.force[ak[0]].fx, _mm256_permute2f128_pd(t0, t2, 0x20));
  _mm256_storeu_pd(&d.force[ak[1]].fx, _mm256_permute2f128_pd(t1, t3, 0x20));
  _mm256_storeu_pd(&d.force[ak[2]].fx, _mm256_permute2f128_pd(t0, t2, 0x31));
  _mm256_storeu_pd(&d.force[ak[3]].fx, _mm256_permute2f128_pd(t1, t3, 0x31));
  alignas(32) double sp[4];
  _mm256_store_pd(sp, xi_s);
  if (contiguous) _mm256_storeu_pd(d.spring + ak[0], xi_s);
  for (int l = 0; l < 4; ++l) {
    if (!contiguous) d.spring[ak[l]] = sp[l];
    d.touch[ak[l]] = static_cast<std::uint32_t>((touching >> l) & 1);
  }
  // Views of touching pairs; the lanes apart write theirs to a sink (no branch on touching).
  ContactView sink;
  ContactView* dst[4];
  for (int l = 0; l < 4; ++l) {  // select by a mask: GCC turns the ternary into an unpredictable branch
    const std::uintptr_t to = reinterpret_cast<std::uintptr_t>(&d.view[ak[l]]);
    const std::uintptr_t away = reinterpret_cast<std::uintptr_t>(&sink);
    const std::uintptr_t sel = 0u - static_cast<std::uintptr_t>((touching >> l) & 1);
    dst[l] = reinterpret_cast<ContactView*>(away ^ ((to ^ away) & sel));
  }
  const __m256d u0 = _mm256_unpacklo_pd(nx, ny), u1 = _mm256_unpackhi_pd(nx, ny);
  const __m256d u2 = _mm256_unpacklo_pd(cx, cy), u3 = _mm256_unpackhi_pd(cx, cy);
  const __m256d w0 = _mm256_unpacklo_pd(overlap, fn), w1 = _mm256_unpackhi_pd(overlap, fn);
  alignas(32) double fts[4];
  _mm256_store_pd(fts, ft);
  const __m256d row[4] = {_mm256_permute2f128_pd(u0, u2, 0x20), _mm256_permute2f128_pd(u1, u3, 0x20),
                          _mm256_permute2f128_pd(u0, u2, 0x31), _mm256_permute2f128_pd(u1, u3, 0x31)};
  const __m128d tail[4] = {_mm256_castpd256_pd128(w0), _mm256_castpd256_pd128(w1), _mm256_extractf128_pd(w0, 1),
                           _mm256_extractf128_pd(w1, 1)};
  for (int l = 0; l < 4; ++l) {
    double* o = &dst[l]->nx;
    _mm256_storeu_pd(o, row[l]);    // nx ny cx cy
    _mm_storeu_pd(o + 4, tail[l]);  // overlap fn
    o[6] = fts[l];                  // ft
  }
}

}  // namespace janssen::md::detail::wide
