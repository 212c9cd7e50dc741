// The disk pair kernel of the linear law, four pairs per call with AVX2 (disk_kernel_wide.hpp).
// Lane by lane the operations of disk_disk_contact and pair_force_from<DiskLinear> in their order;
// the target is "avx2" without "fma", so GCC cannot contract a * b + c.
#include "disk_kernel_wide.hpp"

#include <stdexcept>

#if defined(__GNUC__) && defined(__x86_64__)
#include <immintrin.h>
#define JANSSEN_MD_HAVE_AVX2_KERNEL 1
#endif

namespace janssen::md::detail {

#if defined(JANSSEN_MD_HAVE_AVX2_KERNEL)

bool cpu_has_avx2() {
  static const bool has = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") != 0;  // libgcc also checks that the OS saves the YMM state
  }();
  return has;
}

namespace {
__attribute__((target("avx2"))) inline __m256d neg(__m256d v) { return _mm256_xor_pd(v, _mm256_set1_pd(-0.0)); }
__attribute__((target("avx2"))) inline __m256d abs(__m256d v) { return _mm256_andnot_pd(_mm256_set1_pd(-0.0), v); }
// _mm256_i32gather_pd with an explicit source and mask (GCC 12 warns on the plain form's undefined source).
__attribute__((target("avx2"))) inline __m256d gather(const double* base, __m128i index) {
  return _mm256_mask_i32gather_pd(_mm256_setzero_pd(), base, index, _mm256_castsi256_pd(_mm256_set1_epi64x(-1)), 8);
}
__attribute__((target("avx2"))) inline __m128i gather(const std::uint32_t* base, __m128i index) {
  return _mm_mask_i32gather_epi32(_mm_setzero_si128(), reinterpret_cast<const int*>(base), index, _mm_set1_epi32(-1), 4);
}
}  // namespace

__attribute__((target("avx2"))) void disk_linear_pairs4_avx2(const DiskPairArrays& d, const std::uint32_t* active) {
  const __m128i kv = _mm_loadu_si128(reinterpret_cast<const __m128i*>(active));
  const std::uint32_t k0 = active[0];
  const __m128i run = _mm_add_epi32(_mm_set1_epi32(static_cast<int>(k0)), _mm_setr_epi32(0, 1, 2, 3));
  const bool contiguous = _mm_movemask_epi8(_mm_cmpeq_epi32(kv, run)) == 0xffff;
  __m128i iv, jv;
  __m256d xi_s;  // the springs
  if (contiguous) {
    iv = _mm_loadu_si128(reinterpret_cast<const __m128i*>(d.pair_i + k0));
    jv = _mm_loadu_si128(reinterpret_cast<const __m128i*>(d.pair_j + k0));
    xi_s = _mm256_loadu_pd(d.spring + k0);
  } else {
    iv = gather(d.pair_i, kv);
    jv = gather(d.pair_j, kv);
    xi_s = gather(d.spring, kv);
  }
  const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0), half = _mm256_set1_pd(0.5);
  const __m256d sign = _mm256_set1_pd(-0.0);

  // disk_disk_contact
  const __m256d xi = gather(d.x, iv), yi = gather(d.y, iv);
  const __m256d xj = gather(d.x, jv), yj = gather(d.y, jv);
  const __m256d ai = gather(d.a, iv), aj = gather(d.a, jv);
  const __m256d rx = _mm256_sub_pd(xj, xi), ry = _mm256_sub_pd(yj, yi);
  const __m256d d2 = _mm256_add_pd(_mm256_mul_pd(rx, rx), _mm256_mul_pd(ry, ry)), rs = _mm256_add_pd(ai, aj);
  const __m256d apart = _mm256_or_pd(_mm256_cmp_pd(d2, _mm256_mul_pd(rs, rs), _CMP_GE_OQ),
                                     _mm256_cmp_pd(d2, zero, _CMP_EQ_OQ));
  const int touching = ~_mm256_movemask_pd(apart) & 0xf;
  const __m256d touch = _mm256_xor_pd(apart, _mm256_castsi256_pd(_mm256_set1_epi64x(-1)));
  const __m256d dist = _mm256_sqrt_pd(d2), inv = _mm256_div_pd(one, dist);
  const __m256d overlap = _mm256_sub_pd(rs, dist);
  const __m256d nx = _mm256_mul_pd(rx, inv), ny = _mm256_mul_pd(ry, inv);
  const __m256d arm = _mm256_sub_pd(ai, _mm256_mul_pd(half, overlap));
  const __m256d cx = _mm256_add_pd(xi, _mm256_mul_pd(arm, nx)), cy = _mm256_add_pd(yi, _mm256_mul_pd(arm, ny));

  // pair_force_from
  const __m256d rix = _mm256_sub_pd(cx, xi), riy = _mm256_sub_pd(cy, yi);
  const __m256d rjx = _mm256_sub_pd(cx, xj), rjy = _mm256_sub_pd(cy, yj);
  const __m256d vxi = gather(d.vx, iv), vyi = gather(d.vy, iv);
  const __m256d vxj = gather(d.vx, jv), vyj = gather(d.vy, jv);
  const __m256d omi = gather(d.omega, iv), omj = gather(d.omega, jv);
  const __m256d dvx = _mm256_sub_pd(_mm256_sub_pd(vxi, _mm256_mul_pd(omi, riy)), _mm256_sub_pd(vxj, _mm256_mul_pd(omj, rjy)));
  const __m256d dvy = _mm256_sub_pd(_mm256_add_pd(vyi, _mm256_mul_pd(omi, rix)), _mm256_add_pd(vyj, _mm256_mul_pd(omj, rjx)));
  const __m256d vn = _mm256_add_pd(_mm256_mul_pd(dvx, nx), _mm256_mul_pd(dvy, ny));
  const __m256d vt = _mm256_add_pd(_mm256_mul_pd(neg(dvx), ny), _mm256_mul_pd(dvy, nx));
  // LinearNormalLaw::force
  __m256d fn = _mm256_add_pd(_mm256_mul_pd(_mm256_set1_pd(d.k), overlap), _mm256_mul_pd(_mm256_set1_pd(d.nu), vn));
  if (d.clamp) fn = _mm256_blendv_pd(fn, zero, _mm256_cmp_pd(fn, zero, _CMP_LT_OQ));
  // TangentialLaw::force
  const __m256d gamma = _mm256_set1_pd(d.gamma), kt = _mm256_set1_pd(d.kt);
  xi_s = _mm256_add_pd(xi_s, _mm256_mul_pd(vt, _mm256_set1_pd(d.dt)));
  const __m256d trial = _mm256_sub_pd(_mm256_mul_pd(neg(kt), xi_s), _mm256_mul_pd(gamma, vt));
  const __m256d cap = _mm256_mul_pd(_mm256_set1_pd(d.mu), abs(fn));
  const __m256d within = _mm256_cmp_pd(abs(trial), cap, _CMP_LE_OQ);
  const __m256d capped = _mm256_or_pd(abs(cap), _mm256_and_pd(sign, trial));  // copysign(cap, trial)
  const __m256d ft = _mm256_blendv_pd(capped, trial, within);
  if (d.reset && d.kt > 0.0)
    xi_s = _mm256_blendv_pd(_mm256_div_pd(neg(_mm256_add_pd(ft, _mm256_mul_pd(gamma, vt))), kt), xi_s, within);
  const __m256d fx = _mm256_sub_pd(_mm256_mul_pd(neg(fn), nx), _mm256_mul_pd(ft, ny));
  const __m256d fy = _mm256_add_pd(_mm256_mul_pd(neg(fn), ny), _mm256_mul_pd(ft, nx));
  const __m256d ti = _mm256_sub_pd(_mm256_mul_pd(rix, fy), _mm256_mul_pd(riy, fx));
  const __m256d tj = neg(_mm256_sub_pd(_mm256_mul_pd(rjx, fy), _mm256_mul_pd(rjy, fx)));

  // Records: pairs apart get spring 0, force 0 (+0.0 bits, as clear_pair) and keep their view.
  xi_s = _mm256_and_pd(xi_s, touch);
  const __m256d t0 = _mm256_unpacklo_pd(_mm256_and_pd(fx, touch), _mm256_and_pd(fy, touch));  // fx0 fy0 fx2 fy2
  const __m256d t1 = _mm256_unpackhi_pd(_mm256_and_pd(fx, touch), _mm256_and_pd(fy, touch));  // fx1 fy1 fx3 fy3
  const __m256d t2 = _mm256_unpacklo_pd(_mm256_and_pd(ti, touch), _mm256_and_pd(tj, touch));
  const __m256d t3 = _mm256_unpackhi_pd(_mm256_and_pd(ti, touch), _mm256_and_pd(tj, touch));
  static_assert(sizeof(PairForce) == 4 * sizeof(double), "PairForce is four doubles");
  _mm256_storeu_pd(&d.force[active[0]].fx, _mm256_permute2f128_pd(t0, t2, 0x20));
  _mm256_storeu_pd(&d.force[active[1]].fx, _mm256_permute2f128_pd(t1, t3, 0x20));
  _mm256_storeu_pd(&d.force[active[2]].fx, _mm256_permute2f128_pd(t0, t2, 0x31));
  _mm256_storeu_pd(&d.force[active[3]].fx, _mm256_permute2f128_pd(t1, t3, 0x31));
  alignas(32) double s[4];
  _mm256_store_pd(s, xi_s);
  if (contiguous) _mm256_storeu_pd(d.spring + k0, xi_s);
  for (int l = 0; l < 4; ++l) {
    if (!contiguous) d.spring[active[l]] = s[l];
    d.touch[active[l]] = static_cast<std::uint32_t>((touching >> l) & 1);
  }
  if (touching == 0) return;
  alignas(32) double v[7][4];
  _mm256_store_pd(v[0], nx);
  _mm256_store_pd(v[1], ny);
  _mm256_store_pd(v[2], cx);
  _mm256_store_pd(v[3], cy);
  _mm256_store_pd(v[4], overlap);
  _mm256_store_pd(v[5], fn);
  _mm256_store_pd(v[6], ft);
  for (int l = 0; l < 4; ++l)
    if ((touching >> l) & 1) d.view[active[l]] = ContactView{v[0][l], v[1][l], v[2][l], v[3][l], v[4][l], v[5][l], v[6][l]};
}

#else

bool cpu_has_avx2() { return false; }
void disk_linear_pairs4_avx2(const DiskPairArrays&, const std::uint32_t*) {
  throw std::logic_error("janssen::md: disk_linear_pairs4_avx2 called on a build without the AVX2 kernel");
}

#endif

}  // namespace janssen::md::detail
