// The ellipse pair kernel of the linear law with AVX2 (ellipse_kernel_wide.hpp). Lane by lane the
// operations of pair_kernel<EllipseLinear>, ellipse_ellipse_contact_past_rejection,
// perram_wertheim_from and pair_force_from<EllipseLinear> in their order, branches as compares and
// blends; the target is "avx2" without "fma", so GCC cannot contract a * b + c.
#include "ellipse_kernel_wide.hpp"

#include <stdexcept>
#include <string>

#if defined(__GNUC__) && defined(__x86_64__)
#include <immintrin.h>
#define JANSSEN_MD_HAVE_AVX2_ELLIPSE_KERNEL 1
#include "wide_records.hpp"
#endif

namespace janssen::md::detail {

#if defined(JANSSEN_MD_HAVE_AVX2_ELLIPSE_KERNEL)

namespace {
using wide::abs;
using wide::neg;

#define JANSSEN_AVX2 __attribute__((target("avx2"), always_inline)) inline

// (base[q[0]], ..., base[q[3]])
JANSSEN_AVX2 __m256d load4(const double* base, const std::uint32_t* q) {
  return _mm256_set_pd(base[q[3]], base[q[2]], base[q[1]], base[q[0]]);
}

// The columns xx, xy, yy of the shape matrices s[q[0..3]].
JANSSEN_AVX2 void shape_columns(const ShapeMatrix* s, const std::uint32_t* q, __m256d& xx, __m256d& xy, __m256d& yy) {
  static_assert(sizeof(ShapeMatrix) == 3 * sizeof(double), "ShapeMatrix is three doubles");
  const __m256d r02 =
      _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(&s[q[0]].xx)), _mm_loadu_pd(&s[q[2]].xx), 1);
  const __m256d r13 =
      _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(&s[q[1]].xx)), _mm_loadu_pd(&s[q[3]].xx), 1);
  xx = _mm256_unpacklo_pd(r02, r13);
  xy = _mm256_unpackhi_pd(r02, r13);
  yy = _mm256_set_pd(s[q[3]].yy, s[q[2]].yy, s[q[1]].yy, s[q[0]].yy);
}

// Per 4-bit lane mask, the 32-bit permutation that moves the selected 64-bit lanes to the front in order.
// idx32: the same for four 32-bit lanes; count: the number of lanes selected.
struct CompressTable {
  alignas(32) std::int32_t idx[16][8];
  alignas(32) std::int32_t idx32[16][8];
  int count[16];
};
constexpr CompressTable make_compress_table() {
  CompressTable t{};
  for (int m = 0; m < 16; ++m) {
    int o = 0;
    for (int l = 0; l < 4; ++l)
      if ((m >> l) & 1) {
        t.idx[m][2 * o] = 2 * l;
        t.idx[m][2 * o + 1] = 2 * l + 1;
        t.idx32[m][o] = l;
        ++o;
      }
    t.count[m] = o;
  }
  return t;
}
constexpr CompressTable kCompress = make_compress_table();

// The lanes of v selected by perm's mask stored to dst[0..), four doubles written.
JANSSEN_AVX2 void compress_store(double* dst, __m256d v, __m256i perm) {
  _mm256_storeu_pd(dst, _mm256_castps_pd(_mm256_permutevar8x32_ps(_mm256_castpd_ps(v), perm)));
}

// The inputs of the pairs past the rejections (pass 1 -> pass 2), one entry per pair.
struct Survivors {
  static constexpr std::size_t N = kEllipseBlock + 4;
  enum Field { l0, xi, yi, xj, yj, axx, axy, ayy, bxx, bxy, byy, fields };  // r and G(l0) are formed again
  alignas(32) double v[fields][N];
  std::uint32_t k[N];
};

// pw_matrix lane by lane: G(l) = (1 - l) A + l B, det G, q = r^T adj(G) r.
JANSSEN_AVX2 void pw_matrix4(__m256d rx, __m256d ry, __m256d axx, __m256d axy, __m256d ayy, __m256d bxx, __m256d bxy,
                             __m256d byy, __m256d l, __m256d& gxx, __m256d& gxy, __m256d& gyy, __m256d& det,
                             __m256d& q) {
  const __m256d m = _mm256_sub_pd(_mm256_set1_pd(1.0), l);
  gxx = _mm256_add_pd(_mm256_mul_pd(m, axx), _mm256_mul_pd(l, bxx));
  gxy = _mm256_add_pd(_mm256_mul_pd(m, axy), _mm256_mul_pd(l, bxy));
  gyy = _mm256_add_pd(_mm256_mul_pd(m, ayy), _mm256_mul_pd(l, byy));
  det = _mm256_sub_pd(_mm256_mul_pd(gxx, gyy), _mm256_mul_pd(gxy, gxy));
  // gyy rx rx - 2 gxy rx ry + gxx ry ry, left to right
  q = _mm256_add_pd(_mm256_sub_pd(_mm256_mul_pd(_mm256_mul_pd(gyy, rx), rx),
                                  _mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(_mm256_set1_pd(2.0), gxy), rx), ry)),
                    _mm256_mul_pd(_mm256_mul_pd(gxx, ry), ry));
}

// Pass 1 on the four pairs ak[0..3], of which the first `valid` are the block's (the others repeat
// the last, and write the same records): the rejections of pair_kernel<EllipseLinear> and the
// records of the rejected pairs (spring 0, force 0, not touching; lambda 0.5 when the bounding
// circles are apart); the survivors' force and touch records are zeroed too, pass 2 rewrites them.
// The survivors' inputs are appended to s at n.
JANSSEN_AVX2 void reject4(const EllipsePairArrays& e, const std::uint32_t* ak, int valid, Survivors& s,
                          std::size_t& n) {
  const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0), half = _mm256_set1_pd(0.5);
  const __m128i kv = _mm_loadu_si128(reinterpret_cast<const __m128i*>(ak));
  const __m128i run = _mm_add_epi32(_mm_set1_epi32(static_cast<int>(ak[0])), _mm_setr_epi32(0, 1, 2, 3));
  const bool contiguous = _mm_movemask_epi8(_mm_cmpeq_epi32(kv, run)) == 0xffff;
  std::uint32_t i[4], j[4];
  for (int l = 0; l < 4; ++l) {
    i[l] = e.pair_i[ak[l]];
    j[l] = e.pair_j[ak[l]];
  }
  const __m256d xi = load4(e.x, i), yi = load4(e.y, i), ai = load4(e.a, i);
  const __m256d xj = load4(e.x, j), yj = load4(e.y, j), aj = load4(e.a, j);
  __m256d axx, axy, ayy, bxx, bxy, byy;
  shape_columns(e.shape, i, axx, axy, ayy);
  shape_columns(e.shape, j, bxx, bxy, byy);
  const __m256d rx = _mm256_sub_pd(xj, xi), ry = _mm256_sub_pd(yj, yi), rs = _mm256_add_pd(ai, aj);
  const __m256d d2 = _mm256_add_pd(_mm256_mul_pd(rx, rx), _mm256_mul_pd(ry, ry));
  const __m256d apart = _mm256_cmp_pd(d2, _mm256_mul_pd(rs, rs), _CMP_NLT_UQ);  // !(d2 < rs rs)
  const __m256d at_centre = _mm256_cmp_pd(d2, zero, _CMP_EQ_OQ);
  const __m256d lam = contiguous ? _mm256_loadu_pd(e.lambda + ak[0]) : load4(e.lambda, ak);
  const __m256d in_range = _mm256_and_pd(_mm256_cmp_pd(lam, zero, _CMP_GT_OQ), _mm256_cmp_pd(lam, one, _CMP_LT_OQ));
  const __m256d l0 = _mm256_blendv_pd(half, lam, in_range);
  __m256d gxx, gxy, gyy, det, q;
  pw_matrix4(rx, ry, axx, axy, ayy, bxx, bxy, byy, l0, gxx, gxy, gyy, det, q);
  // pw_separated: l (1 - l) q >= det
  const __m256d separated = _mm256_cmp_pd(_mm256_mul_pd(_mm256_mul_pd(l0, _mm256_sub_pd(one, l0)), q), det, _CMP_GE_OQ);
  const __m256d rejected = _mm256_or_pd(_mm256_or_pd(apart, at_centre), separated);
  const __m256d survive = _mm256_andnot_pd(rejected, _mm256_castsi256_pd(_mm256_set1_epi64x(-1)));
  // records
  const __m256d new_lambda = _mm256_blendv_pd(lam, half, apart);
  const __m256d sp = contiguous ? _mm256_loadu_pd(e.spring + ak[0]) : load4(e.spring, ak);
  const __m256d new_spring = _mm256_and_pd(sp, survive);  // rejected: +0.0
  static_assert(sizeof(PairForce) == 4 * sizeof(double), "PairForce is four doubles");
  if (contiguous) {
    _mm256_storeu_pd(e.lambda + ak[0], new_lambda);
    _mm256_storeu_pd(e.spring + ak[0], new_spring);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(e.touch + ak[0]), _mm_setzero_si128());
  } else {
    alignas(32) double ls[4], ss[4];
    _mm256_store_pd(ls, new_lambda);
    _mm256_store_pd(ss, new_spring);
    for (int l = 0; l < 4; ++l) {
      e.lambda[ak[l]] = ls[l];
      e.spring[ak[l]] = ss[l];
      e.touch[ak[l]] = 0;
    }
  }
  for (int l = 0; l < 4; ++l) _mm256_storeu_pd(&e.force[ak[l]].fx, zero);
  // compaction of the valid survivors
  const int bits = _mm256_movemask_pd(survive) & ((1 << valid) - 1);
  const __m256i perm = _mm256_load_si256(reinterpret_cast<const __m256i*>(kCompress.idx[bits]));
#define JANSSEN_OUT(f) compress_store(&s.v[Survivors::f][n], f, perm)
  JANSSEN_OUT(l0), JANSSEN_OUT(xi), JANSSEN_OUT(yi), JANSSEN_OUT(xj), JANSSEN_OUT(yj), JANSSEN_OUT(axx);
  JANSSEN_OUT(axy), JANSSEN_OUT(ayy), JANSSEN_OUT(bxx), JANSSEN_OUT(bxy), JANSSEN_OUT(byy);
#undef JANSSEN_OUT
  const __m256i k32 = _mm256_permutevar8x32_epi32(
      _mm256_castsi128_si256(kv), _mm256_load_si256(reinterpret_cast<const __m256i*>(kCompress.idx32[bits])));
  _mm_storeu_si128(reinterpret_cast<__m128i*>(&s.k[n]), _mm256_castsi256_si128(k32));
  n += static_cast<std::size_t>(kCompress.count[bits]);
}

// One Perram-Wertheim iteration (perram_wertheim_from's loop body up to its convergence test) on the
// lanes `act`: f'(l) = gd, f''(l) = gp at l with G = G(l); the outputs of the lanes in act become this
// point's (first: every lane, the outputs unset before), finished on the quadratic model where converged;
// conv: the lanes of act that converged.
struct PwOut {
  __m256d l, next, F, ux, uy;
};
template <bool first>
JANSSEN_AVX2 void pw_eval(__m256d rx, __m256d ry, __m256d axx, __m256d axy, __m256d ayy, __m256d bxx, __m256d bxy,
                          __m256d byy, __m256d l, __m256d gxx, __m256d gxy, __m256d gyy, __m256d det, __m256d q,
                          __m256d act, __m256d tol, PwOut& out, __m256d& gd, __m256d& gp, __m256d& conv) {
  const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0), half = _mm256_set1_pd(0.5);
  const __m256d m = _mm256_sub_pd(one, l);
  const __m256d idet = _mm256_div_pd(one, det);
  const __m256d ux = _mm256_mul_pd(_mm256_sub_pd(_mm256_mul_pd(gyy, rx), _mm256_mul_pd(gxy, ry)), idet);
  const __m256d uy = _mm256_mul_pd(_mm256_sub_pd(_mm256_mul_pd(gxx, ry), _mm256_mul_pd(gxy, rx)), idet);
  const __m256d aux = _mm256_add_pd(_mm256_mul_pd(axx, ux), _mm256_mul_pd(axy, uy));
  const __m256d auy = _mm256_add_pd(_mm256_mul_pd(axy, ux), _mm256_mul_pd(ayy, uy));
  const __m256d bux = _mm256_add_pd(_mm256_mul_pd(bxx, ux), _mm256_mul_pd(bxy, uy));
  const __m256d buy = _mm256_add_pd(_mm256_mul_pd(bxy, ux), _mm256_mul_pd(byy, uy));
  const __m256d uau = _mm256_add_pd(_mm256_mul_pd(ux, aux), _mm256_mul_pd(uy, auy));
  const __m256d ubu = _mm256_add_pd(_mm256_mul_pd(ux, bux), _mm256_mul_pd(uy, buy));
  const __m256d mm = _mm256_mul_pd(m, m), ll = _mm256_mul_pd(l, l);
  gd = _mm256_sub_pd(_mm256_mul_pd(mm, uau), _mm256_mul_pd(ll, ubu));  // f'(l)
  // f''(l) = -2 m uAu - 2 l uBu + 2 u'.w, u' = -G^-1 (B - A) u, w = m^2 A u - l^2 B u
  const __m256d dx = _mm256_sub_pd(bux, aux), dy = _mm256_sub_pd(buy, auy);
  const __m256d upx = _mm256_mul_pd(neg(_mm256_sub_pd(_mm256_mul_pd(gyy, dx), _mm256_mul_pd(gxy, dy))), idet);
  const __m256d upy = _mm256_mul_pd(neg(_mm256_sub_pd(_mm256_mul_pd(gxx, dy), _mm256_mul_pd(gxy, dx))), idet);
  const __m256d wx = _mm256_sub_pd(_mm256_mul_pd(mm, aux), _mm256_mul_pd(ll, bux));
  const __m256d wy = _mm256_sub_pd(_mm256_mul_pd(mm, auy), _mm256_mul_pd(ll, buy));
  gp = _mm256_add_pd(_mm256_sub_pd(_mm256_mul_pd(_mm256_mul_pd(_mm256_set1_pd(-2.0), m), uau),
                                   _mm256_mul_pd(_mm256_mul_pd(_mm256_set1_pd(2.0), l), ubu)),
                     _mm256_mul_pd(_mm256_set1_pd(2.0), _mm256_add_pd(_mm256_mul_pd(upx, wx), _mm256_mul_pd(upy, wy))));
  const __m256d F = _mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(l, m), q), idet);  // r^T u = q / det
  if constexpr (first) {
    out = PwOut{l, l, F, ux, uy};
  } else {
    out.l = _mm256_blendv_pd(out.l, l, act);
    out.next = _mm256_blendv_pd(out.next, l, act);
    out.F = _mm256_blendv_pd(out.F, F, act);
    out.ux = _mm256_blendv_pd(out.ux, ux, act);
    out.uy = _mm256_blendv_pd(out.uy, uy, act);
  }
  // converged: gp < 0 and |f'| < tolerance (-gp); finished on the quadratic model when l + delta is in (0, 1)
  conv = _mm256_and_pd(_mm256_cmp_pd(gp, zero, _CMP_LT_OQ),
                       _mm256_cmp_pd(abs(gd), _mm256_mul_pd(tol, neg(gp)), _CMP_LT_OQ));
  if constexpr (!first) conv = _mm256_and_pd(act, conv);
  const __m256d delta = _mm256_div_pd(neg(gd), gp);
  const __m256d ld = _mm256_add_pd(l, delta);
  const __m256d inside =
      _mm256_and_pd(conv, _mm256_and_pd(_mm256_cmp_pd(ld, zero, _CMP_GT_OQ), _mm256_cmp_pd(ld, one, _CMP_LT_OQ)));
  out.l = _mm256_blendv_pd(out.l, ld, inside);
  out.F = _mm256_blendv_pd(out.F, _mm256_add_pd(out.F, _mm256_mul_pd(_mm256_mul_pd(half, gd), delta)), inside);
  out.ux = _mm256_blendv_pd(out.ux, _mm256_add_pd(out.ux, _mm256_mul_pd(delta, upx)), inside);
  out.uy = _mm256_blendv_pd(out.uy, _mm256_add_pd(out.uy, _mm256_mul_pd(delta, upy)), inside);
  out.next = _mm256_blendv_pd(out.next, out.l, conv);
}

// The inputs of four survivors: r = c_j - c_i, the shape matrices A (of i) and B (of j).
struct PwIn {
  __m256d rx, ry, axx, axy, ayy, bxx, bxy, byy;
};

#define JANSSEN_EACH for (int u = 0; u < U; ++u)

// perram_wertheim_from on U groups of four lanes from l (l0, with G = G(l0) in gxx .. q): every lane
// evaluates at l0; the lanes not converged (act) go on, each lane's outputs those of its last evaluation.
template <int U>
JANSSEN_AVX2 void pw_lanes(const EllipsePairArrays& e, const PwIn (&p)[U], __m256d (&l)[U], __m256d (&gxx)[U],
                           __m256d (&gxy)[U], __m256d (&gyy)[U], __m256d (&det)[U], __m256d (&q)[U], PwOut (&out)[U]) {
  const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0), half = _mm256_set1_pd(0.5);
  const __m256d ones = _mm256_castsi256_pd(_mm256_set1_epi64x(-1)), tol = _mm256_set1_pd(e.tolerance);
  __m256d act[U], gd[U], gp[U], conv[U];
  int any = 0;
  JANSSEN_EACH {
    pw_eval<true>(p[u].rx, p[u].ry, p[u].axx, p[u].axy, p[u].ayy, p[u].bxx, p[u].bxy, p[u].byy, l[u], gxx[u], gxy[u],
                  gyy[u], det[u], q[u], ones, tol, out[u], gd[u], gp[u], conv[u]);
    act[u] = _mm256_andnot_pd(conv[u], ones);
    any |= _mm256_movemask_pd(act[u]);
  }
  if (any == 0 || e.max_iterations == 1) return;
  __m256d lo[U], hi[U];
  JANSSEN_EACH lo[u] = zero, hi[u] = one;
  for (int it = 1;; ++it) {
    // not converged at iteration it: shrink the bracket; stop when it is below tolerance
    any = 0;
    JANSSEN_EACH {
      const __m256d rising = _mm256_cmp_pd(gd[u], zero, _CMP_GT_OQ);
      lo[u] = _mm256_blendv_pd(lo[u], l[u], _mm256_and_pd(act[u], rising));
      hi[u] = _mm256_blendv_pd(hi[u], l[u], _mm256_andnot_pd(rising, act[u]));
      act[u] = _mm256_andnot_pd(_mm256_cmp_pd(_mm256_sub_pd(hi[u], lo[u]), tol, _CMP_LT_OQ), act[u]);
      any |= _mm256_movemask_pd(act[u]);
    }
    if (any == 0 || it == e.max_iterations) return;
    // Newton step, or the bracket's midpoint when f'' >= 0 or the step leaves the bracket
    any = 0;
    JANSSEN_EACH {
      const __m256d mid = _mm256_mul_pd(half, _mm256_add_pd(lo[u], hi[u]));
      const __m256d gp_neg = _mm256_cmp_pd(gp[u], zero, _CMP_LT_OQ);
      __m256d next = _mm256_blendv_pd(mid, _mm256_sub_pd(l[u], _mm256_div_pd(gd[u], gp[u])), gp_neg);
      const __m256d ok = _mm256_and_pd(_mm256_cmp_pd(next, lo[u], _CMP_GT_OQ), _mm256_cmp_pd(next, hi[u], _CMP_LT_OQ));
      next = _mm256_blendv_pd(mid, next, ok);
      l[u] = _mm256_blendv_pd(l[u], next, act[u]);
      pw_matrix4(p[u].rx, p[u].ry, p[u].axx, p[u].axy, p[u].ayy, p[u].bxx, p[u].bxy, p[u].byy, l[u], gxx[u], gxy[u],
                 gyy[u], det[u], q[u]);
      pw_eval<false>(p[u].rx, p[u].ry, p[u].axx, p[u].axy, p[u].ayy, p[u].bxx, p[u].bxy, p[u].byy, l[u], gxx[u], gxy[u],
                     gyy[u], det[u], q[u], act[u], tol, out[u], gd[u], gp[u], conv[u]);
      act[u] = _mm256_andnot_pd(conv[u], act[u]);
      any |= _mm256_movemask_pd(act[u]);
    }
    if (any == 0) return;
  }
}

// The geometry of four contacts (ContactGeometry lane by lane) and the centres.
struct Geometry4 {
  __m256d nx, ny, cx, cy, overlap, xi, yi, xj, yj;
};

// pair_force_from<EllipseLinear> for the four survivors ak[0..3] with geometry c; touching: their
// lanes with F < 1 (mask and bits). Writes their records.
JANSSEN_AVX2 void force_records4(const EllipsePairArrays& e, const std::uint32_t* ak, const Geometry4& c, __m256d touch,
                                 int touching) {
  const __m256d zero = _mm256_setzero_pd(), sign = _mm256_set1_pd(-0.0);
  const __m256d gamma = _mm256_set1_pd(e.gamma), kt = _mm256_set1_pd(e.kt);
  std::uint32_t i[4], j[4];
  for (int l = 0; l < 4; ++l) {
    i[l] = e.pair_i[ak[l]];
    j[l] = e.pair_j[ak[l]];
  }
  const __m256d rix = _mm256_sub_pd(c.cx, c.xi), riy = _mm256_sub_pd(c.cy, c.yi);
  const __m256d rjx = _mm256_sub_pd(c.cx, c.xj), rjy = _mm256_sub_pd(c.cy, c.yj);
  const __m256d vxi = load4(e.vx, i), vyi = load4(e.vy, i), omi = load4(e.omega, i);
  const __m256d vxj = load4(e.vx, j), vyj = load4(e.vy, j), omj = load4(e.omega, j);
  const __m256d dvx =
      _mm256_sub_pd(_mm256_sub_pd(vxi, _mm256_mul_pd(omi, riy)), _mm256_sub_pd(vxj, _mm256_mul_pd(omj, rjy)));
  const __m256d dvy =
      _mm256_sub_pd(_mm256_add_pd(vyi, _mm256_mul_pd(omi, rix)), _mm256_add_pd(vyj, _mm256_mul_pd(omj, rjx)));
  const __m256d vn = _mm256_add_pd(_mm256_mul_pd(dvx, c.nx), _mm256_mul_pd(dvy, c.ny));
  const __m256d vt = _mm256_add_pd(_mm256_mul_pd(neg(dvx), c.ny), _mm256_mul_pd(dvy, c.nx));
  // LinearNormalLaw::force
  __m256d fn = _mm256_add_pd(_mm256_mul_pd(_mm256_set1_pd(e.k), c.overlap), _mm256_mul_pd(_mm256_set1_pd(e.nu), vn));
  if (e.clamp) fn = _mm256_blendv_pd(fn, zero, _mm256_cmp_pd(fn, zero, _CMP_LT_OQ));
  // TangentialLaw::force
  __m256d xi_s = _mm256_add_pd(load4(e.spring, ak), _mm256_mul_pd(vt, _mm256_set1_pd(e.dt)));
  const __m256d trial = _mm256_sub_pd(_mm256_mul_pd(neg(kt), xi_s), _mm256_mul_pd(gamma, vt));
  const __m256d cap = _mm256_mul_pd(_mm256_set1_pd(e.mu), abs(fn));
  const __m256d within = _mm256_cmp_pd(abs(trial), cap, _CMP_LE_OQ);
  const __m256d capped = _mm256_or_pd(abs(cap), _mm256_and_pd(sign, trial));  // copysign(cap, trial)
  const __m256d ft = _mm256_blendv_pd(capped, trial, within);
  if (e.reset && e.kt > 0.0 && _mm256_movemask_pd(within) != 0xf)
    xi_s = _mm256_blendv_pd(_mm256_div_pd(neg(_mm256_add_pd(ft, _mm256_mul_pd(gamma, vt))), kt), xi_s, within);
  const __m256d fx = _mm256_sub_pd(_mm256_mul_pd(neg(fn), c.nx), _mm256_mul_pd(ft, c.ny));
  const __m256d fy = _mm256_add_pd(_mm256_mul_pd(neg(fn), c.ny), _mm256_mul_pd(ft, c.nx));
  const __m256d ti = _mm256_sub_pd(_mm256_mul_pd(rix, fy), _mm256_mul_pd(riy, fx));
  const __m256d tj = neg(_mm256_sub_pd(_mm256_mul_pd(rjx, fy), _mm256_mul_pd(rjy, fx)));
  wide::store_records(wide::PairRecords{e.spring, e.force, e.view, e.touch}, ak, false, touching, touch, xi_s, fx, fy,
                      ti, tj, c.nx, c.ny, c.cx, c.cy, c.overlap, fn, ft);
}

// Pass 2 on the U groups of four survivors s[g + 4u .. g + 4u + 3] (distinct, or repeats within a
// four). Every statement runs for each group in turn (the loops over u unroll), so that the groups'
// dependency chains (divisions, square roots) overlap in the out-of-order window.
template <int U>
JANSSEN_AVX2 void contact(const EllipsePairArrays& e, const Survivors& s, std::size_t g) {
  const __m256d one = _mm256_set1_pd(1.0);
#define in(f) _mm256_load_pd(&s.v[Survivors::f][g + 4 * u])
  PwIn p[U];
  Geometry4 c[U];
  __m256d l[U], gxx[U], gxy[U], gyy[U], det[U], q[U];
  JANSSEN_EACH {
    c[u].xi = in(xi), c[u].yi = in(yi), c[u].xj = in(xj), c[u].yj = in(yj);
    p[u] = PwIn{_mm256_sub_pd(c[u].xj, c[u].xi),
                _mm256_sub_pd(c[u].yj, c[u].yi),
                in(axx),
                in(axy),
                in(ayy),
                in(bxx),
                in(bxy),
                in(byy)};
    l[u] = in(l0);
    pw_matrix4(p[u].rx, p[u].ry, p[u].axx, p[u].axy, p[u].ayy, p[u].bxx, p[u].bxy, p[u].byy, l[u], gxx[u], gxy[u],
               gyy[u], det[u], q[u]);
  }
#undef in
  PwOut out[U];
  pw_lanes<U>(e, p, l, gxx, gxy, gyy, det, q, out);

  // ellipse_ellipse_contact_past_rejection: the finish, touching when F < 1
  JANSSEN_EACH {
    alignas(32) double lam[4];
    _mm256_store_pd(lam, out[u].next);
    for (int k = 0; k < 4; ++k) e.lambda[s.k[g + 4 * u + k]] = lam[k];
  }
  __m256d touch[U], d[U], sF[U], su[U], inv[U], px[U], py[U];
  JANSSEN_EACH touch[u] = _mm256_cmp_pd(out[u].F, one, _CMP_LT_OQ);
  JANSSEN_EACH d[u] = _mm256_sqrt_pd(_mm256_add_pd(_mm256_mul_pd(p[u].rx, p[u].rx), _mm256_mul_pd(p[u].ry, p[u].ry)));
  JANSSEN_EACH sF[u] = _mm256_sqrt_pd(out[u].F);
  JANSSEN_EACH su[u] =
      _mm256_sqrt_pd(_mm256_add_pd(_mm256_mul_pd(out[u].ux, out[u].ux), _mm256_mul_pd(out[u].uy, out[u].uy)));
  JANSSEN_EACH inv[u] = _mm256_div_pd(one, _mm256_mul_pd(sF[u], su[u]));
  JANSSEN_EACH c[u].overlap = _mm256_mul_pd(d[u], _mm256_sub_pd(_mm256_mul_pd(su[u], inv[u]), one));
  JANSSEN_EACH {
    const __m256d mo = _mm256_sub_pd(one, out[u].l);
    px[u] = _mm256_mul_pd(mo, _mm256_add_pd(_mm256_mul_pd(p[u].axx, out[u].ux), _mm256_mul_pd(p[u].axy, out[u].uy)));
    py[u] = _mm256_mul_pd(mo, _mm256_add_pd(_mm256_mul_pd(p[u].axy, out[u].ux), _mm256_mul_pd(p[u].ayy, out[u].uy)));
  }
  if (e.line_of_centres) {
    JANSSEN_EACH {
      const __m256d id = _mm256_div_pd(one, d[u]);
      c[u].nx = _mm256_mul_pd(p[u].rx, id);
      c[u].ny = _mm256_mul_pd(p[u].ry, id);
      const __m256d sp = _mm256_add_pd(_mm256_mul_pd(px[u], c[u].nx), _mm256_mul_pd(py[u], c[u].ny));
      c[u].cx = _mm256_add_pd(c[u].xi, _mm256_mul_pd(sp, c[u].nx));
      c[u].cy = _mm256_add_pd(c[u].yi, _mm256_mul_pd(sp, c[u].ny));
    }
  } else {
    JANSSEN_EACH {
      const __m256d un = _mm256_mul_pd(sF[u], inv[u]);
      c[u].nx = _mm256_mul_pd(out[u].ux, un);
      c[u].ny = _mm256_mul_pd(out[u].uy, un);
      c[u].cx = _mm256_add_pd(c[u].xi, px[u]);
      c[u].cy = _mm256_add_pd(c[u].yi, py[u]);
    }
  }
  JANSSEN_EACH force_records4(e, &s.k[g + 4 * u], c[u], touch[u], _mm256_movemask_pd(touch[u]));
}
#undef JANSSEN_EACH

#undef JANSSEN_AVX2
}  // namespace

__attribute__((target("avx2"))) void ellipse_linear_pairs_avx2(const EllipsePairArrays& e, const std::uint32_t* active,
                                                               std::size_t count) {
  if (count > kEllipseBlock)
    throw std::logic_error("janssen::md: ellipse_linear_pairs_avx2: count " + std::to_string(count) +
                           " > kEllipseBlock");
  Survivors s;
  std::size_t n = 0;
  std::size_t c = 0;
  for (; c + 4 <= count; c += 4) reject4(e, active + c, 4, s, n);
  if (c < count) {
    const int valid = static_cast<int>(count - c);
    std::uint32_t ak[4];
    for (int l = 0; l < 4; ++l) ak[l] = active[c + static_cast<std::size_t>(l < valid ? l : valid - 1)];
    reject4(e, ak, valid, s, n);
  }
  if (n == 0) return;
    // Repeat the last survivor in the next three entries (the rest of its four), without a branch.
#pragma GCC unroll 4
  for (std::size_t t = n; t < n + 3; ++t) {
#pragma GCC unroll 32
    for (int f = 0; f < Survivors::fields; ++f) s.v[f][t] = s.v[f][n - 1];
    s.k[t] = s.k[n - 1];
  }
  const std::size_t n4 = (n + 3) / 4 * 4;
  std::size_t g = 0;
  for (; g + 8 <= n4; g += 8) contact<2>(e, s, g);
  if (g < n4) contact<1>(e, s, g);
}

#else

void ellipse_linear_pairs_avx2(const EllipsePairArrays&, const std::uint32_t*, std::size_t) {
  throw std::logic_error("janssen::md: ellipse_linear_pairs_avx2 called on a build without the AVX2 kernel");
}

#endif

}  // namespace janssen::md::detail
