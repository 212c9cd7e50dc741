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
  const __m256d r02 = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(&s[q[0]].xx)), _mm_loadu_pd(&s[q[2]].xx), 1);
  const __m256d r13 = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(&s[q[1]].xx)), _mm_loadu_pd(&s[q[3]].xx), 1);
  xx = _mm256_unpacklo_pd(r02, r13);
  xy = _mm256_unpackhi_pd(r02, r13);
  yy = _mm256_set_pd(s[q[3]].yy, s[q[2]].yy, s[q[1]].yy, s[q[0]].yy);
}

// Per 4-bit lane mask, the 32-bit permutation that moves the selected 64-bit lanes to the front in order.
struct CompressTable {
  alignas(32) std::int32_t idx[16][8];
};
constexpr CompressTable make_compress_table() {
  CompressTable t{};
  for (int m = 0; m < 16; ++m) {
    int o = 0;
    for (int l = 0; l < 4; ++l)
      if ((m >> l) & 1) {
        t.idx[m][2 * o] = 2 * l;
        t.idx[m][2 * o + 1] = 2 * l + 1;
        ++o;
      }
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
  enum Field { rx, ry, d2, l0, gxx, gxy, gyy, det, q, xi, yi, xj, yj, axx, axy, ayy, bxx, bxy, byy, fields };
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
  const __m256d separated =
      _mm256_cmp_pd(_mm256_mul_pd(_mm256_mul_pd(l0, _mm256_sub_pd(one, l0)), q), det, _CMP_GE_OQ);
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
  JANSSEN_OUT(rx), JANSSEN_OUT(ry), JANSSEN_OUT(d2), JANSSEN_OUT(l0), JANSSEN_OUT(gxx), JANSSEN_OUT(gxy);
  JANSSEN_OUT(gyy), JANSSEN_OUT(det), JANSSEN_OUT(q), JANSSEN_OUT(xi), JANSSEN_OUT(yi), JANSSEN_OUT(xj);
  JANSSEN_OUT(yj), JANSSEN_OUT(axx), JANSSEN_OUT(axy), JANSSEN_OUT(ayy), JANSSEN_OUT(bxx), JANSSEN_OUT(bxy);
  JANSSEN_OUT(byy);
#undef JANSSEN_OUT
  std::size_t o = n;
  for (int l = 0; l < 4; ++l) {
    s.k[o] = ak[l];
    o += static_cast<std::size_t>((bits >> l) & 1);
  }
  n = o;
}

// Pass 2 on the four survivors s[g .. g + 3] (distinct, or repeats within the four).
JANSSEN_AVX2 void contact4(const EllipsePairArrays& e, const Survivors& s, std::size_t g) {
  const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0), half = _mm256_set1_pd(0.5);
  const __m256d two = _mm256_set1_pd(2.0), minus_two = _mm256_set1_pd(-2.0);
  const __m256d ones = _mm256_castsi256_pd(_mm256_set1_epi64x(-1)), sign = _mm256_set1_pd(-0.0);
#define in(f) _mm256_load_pd(&s.v[f][g])
  const __m256d rx = in(Survivors::rx), ry = in(Survivors::ry), d2 = in(Survivors::d2);
  const __m256d axx = in(Survivors::axx), axy = in(Survivors::axy), ayy = in(Survivors::ayy);
  const __m256d bxx = in(Survivors::bxx), bxy = in(Survivors::bxy), byy = in(Survivors::byy);
  __m256d l = in(Survivors::l0), gxx = in(Survivors::gxx), gxy = in(Survivors::gxy), gyy = in(Survivors::gyy);
  __m256d det = in(Survivors::det), q = in(Survivors::q);

  // perram_wertheim_from: lanes iterate while `act`; each lane's outputs are those of its last iteration.
  const __m256d tol = _mm256_set1_pd(e.tolerance);
  __m256d lo = zero, hi = one, act = ones;
  __m256d out_l = half, out_next = half, out_F = zero, out_ux = zero, out_uy = zero;
  for (int it = 1; it <= e.max_iterations; ++it) {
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
    const __m256d gd = _mm256_sub_pd(_mm256_mul_pd(mm, uau), _mm256_mul_pd(ll, ubu));  // f'(l)
    const __m256d dx = _mm256_sub_pd(bux, aux), dy = _mm256_sub_pd(buy, auy);
    const __m256d upx = _mm256_mul_pd(neg(_mm256_sub_pd(_mm256_mul_pd(gyy, dx), _mm256_mul_pd(gxy, dy))), idet);
    const __m256d upy = _mm256_mul_pd(neg(_mm256_sub_pd(_mm256_mul_pd(gxx, dy), _mm256_mul_pd(gxy, dx))), idet);
    const __m256d wx = _mm256_sub_pd(_mm256_mul_pd(mm, aux), _mm256_mul_pd(ll, bux));
    const __m256d wy = _mm256_sub_pd(_mm256_mul_pd(mm, auy), _mm256_mul_pd(ll, buy));
    const __m256d gp = _mm256_add_pd(
        _mm256_sub_pd(_mm256_mul_pd(_mm256_mul_pd(minus_two, m), uau), _mm256_mul_pd(_mm256_mul_pd(two, l), ubu)),
        _mm256_mul_pd(two, _mm256_add_pd(_mm256_mul_pd(upx, wx), _mm256_mul_pd(upy, wy))));  // f''(l)
    const __m256d F = _mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(l, m), q), idet);
    out_l = _mm256_blendv_pd(out_l, l, act);
    out_next = _mm256_blendv_pd(out_next, l, act);
    out_F = _mm256_blendv_pd(out_F, F, act);
    out_ux = _mm256_blendv_pd(out_ux, ux, act);
    out_uy = _mm256_blendv_pd(out_uy, uy, act);
    // converged: gp < 0 and |f'| < tolerance (-gp); finished on the quadratic model when l + delta is in (0, 1)
    const __m256d gp_neg = _mm256_cmp_pd(gp, zero, _CMP_LT_OQ);
    const __m256d conv =
        _mm256_and_pd(act, _mm256_and_pd(gp_neg, _mm256_cmp_pd(abs(gd), _mm256_mul_pd(tol, neg(gp)), _CMP_LT_OQ)));
    const __m256d delta = _mm256_div_pd(neg(gd), gp);
    const __m256d ld = _mm256_add_pd(l, delta);
    const __m256d inside =
        _mm256_and_pd(conv, _mm256_and_pd(_mm256_cmp_pd(ld, zero, _CMP_GT_OQ), _mm256_cmp_pd(ld, one, _CMP_LT_OQ)));
    out_l = _mm256_blendv_pd(out_l, ld, inside);
    out_F = _mm256_blendv_pd(out_F, _mm256_add_pd(out_F, _mm256_mul_pd(_mm256_mul_pd(half, gd), delta)), inside);
    out_ux = _mm256_blendv_pd(out_ux, _mm256_add_pd(out_ux, _mm256_mul_pd(delta, upx)), inside);
    out_uy = _mm256_blendv_pd(out_uy, _mm256_add_pd(out_uy, _mm256_mul_pd(delta, upy)), inside);
    out_next = _mm256_blendv_pd(out_next, out_l, conv);
    act = _mm256_andnot_pd(conv, act);
    // not converged: shrink the bracket; stop when it is below tolerance
    const __m256d rising = _mm256_cmp_pd(gd, zero, _CMP_GT_OQ);
    lo = _mm256_blendv_pd(lo, l, _mm256_and_pd(act, rising));
    hi = _mm256_blendv_pd(hi, l, _mm256_andnot_pd(rising, act));
    act = _mm256_andnot_pd(_mm256_cmp_pd(_mm256_sub_pd(hi, lo), tol, _CMP_LT_OQ), act);
    if (_mm256_movemask_pd(act) == 0) break;
    // Newton step, or the bracket's midpoint when f'' >= 0 or the step leaves the bracket
    const __m256d mid = _mm256_mul_pd(half, _mm256_add_pd(lo, hi));
    __m256d next = _mm256_blendv_pd(mid, _mm256_sub_pd(l, _mm256_div_pd(gd, gp)), gp_neg);
    const __m256d ok = _mm256_and_pd(_mm256_cmp_pd(next, lo, _CMP_GT_OQ), _mm256_cmp_pd(next, hi, _CMP_LT_OQ));
    next = _mm256_blendv_pd(mid, next, ok);
    l = _mm256_blendv_pd(l, next, act);
    pw_matrix4(rx, ry, axx, axy, ayy, bxx, bxy, byy, l, gxx, gxy, gyy, det, q);
  }

  // ellipse_ellipse_contact_past_rejection: the finish, touching when F < 1
  const std::uint32_t* ak = &s.k[g];
  alignas(32) double lam[4];
  _mm256_store_pd(lam, out_next);
  for (int k = 0; k < 4; ++k) e.lambda[ak[k]] = lam[k];
  const __m256d touch = _mm256_cmp_pd(out_F, one, _CMP_LT_OQ);
  const int touching = _mm256_movemask_pd(touch);
  const __m256d xi = in(Survivors::xi), yi = in(Survivors::yi), xj = in(Survivors::xj), yj = in(Survivors::yj);
  const __m256d d = _mm256_sqrt_pd(d2), sF = _mm256_sqrt_pd(out_F);
  const __m256d su = _mm256_sqrt_pd(_mm256_add_pd(_mm256_mul_pd(out_ux, out_ux), _mm256_mul_pd(out_uy, out_uy)));
  const __m256d inv = _mm256_div_pd(one, _mm256_mul_pd(sF, su));
  const __m256d overlap = _mm256_mul_pd(d, _mm256_sub_pd(_mm256_mul_pd(su, inv), one));
  const __m256d mo = _mm256_sub_pd(one, out_l);
  const __m256d px = _mm256_mul_pd(mo, _mm256_add_pd(_mm256_mul_pd(axx, out_ux), _mm256_mul_pd(axy, out_uy)));
  const __m256d py = _mm256_mul_pd(mo, _mm256_add_pd(_mm256_mul_pd(axy, out_ux), _mm256_mul_pd(ayy, out_uy)));
  __m256d nx, ny, cx, cy;
  if (e.line_of_centres) {
    const __m256d id = _mm256_div_pd(one, d);
    nx = _mm256_mul_pd(rx, id);
    ny = _mm256_mul_pd(ry, id);
    const __m256d sp = _mm256_add_pd(_mm256_mul_pd(px, nx), _mm256_mul_pd(py, ny));
    cx = _mm256_add_pd(xi, _mm256_mul_pd(sp, nx));
    cy = _mm256_add_pd(yi, _mm256_mul_pd(sp, ny));
  } else {
    const __m256d un = _mm256_mul_pd(sF, inv);
    nx = _mm256_mul_pd(out_ux, un);
    ny = _mm256_mul_pd(out_uy, un);
    cx = _mm256_add_pd(xi, px);
    cy = _mm256_add_pd(yi, py);
  }

  // pair_force_from<EllipseLinear>
  std::uint32_t i[4], j[4];
  for (int k = 0; k < 4; ++k) {
    i[k] = e.pair_i[ak[k]];
    j[k] = e.pair_j[ak[k]];
  }
  const __m256d rix = _mm256_sub_pd(cx, xi), riy = _mm256_sub_pd(cy, yi);
  const __m256d rjx = _mm256_sub_pd(cx, xj), rjy = _mm256_sub_pd(cy, yj);
  const __m256d vxi = load4(e.vx, i), vyi = load4(e.vy, i), omi = load4(e.omega, i);
  const __m256d vxj = load4(e.vx, j), vyj = load4(e.vy, j), omj = load4(e.omega, j);
  const __m256d dvx = _mm256_sub_pd(_mm256_sub_pd(vxi, _mm256_mul_pd(omi, riy)), _mm256_sub_pd(vxj, _mm256_mul_pd(omj, rjy)));
  const __m256d dvy = _mm256_sub_pd(_mm256_add_pd(vyi, _mm256_mul_pd(omi, rix)), _mm256_add_pd(vyj, _mm256_mul_pd(omj, rjx)));
  const __m256d vn = _mm256_add_pd(_mm256_mul_pd(dvx, nx), _mm256_mul_pd(dvy, ny));
  const __m256d vt = _mm256_add_pd(_mm256_mul_pd(neg(dvx), ny), _mm256_mul_pd(dvy, nx));
  // LinearNormalLaw::force
  __m256d fn = _mm256_add_pd(_mm256_mul_pd(_mm256_set1_pd(e.k), overlap), _mm256_mul_pd(_mm256_set1_pd(e.nu), vn));
  if (e.clamp) fn = _mm256_blendv_pd(fn, zero, _mm256_cmp_pd(fn, zero, _CMP_LT_OQ));
  // TangentialLaw::force
  const __m256d gamma = _mm256_set1_pd(e.gamma), kt = _mm256_set1_pd(e.kt);
  __m256d xi_s = _mm256_add_pd(load4(e.spring, ak), _mm256_mul_pd(vt, _mm256_set1_pd(e.dt)));
  const __m256d trial = _mm256_sub_pd(_mm256_mul_pd(neg(kt), xi_s), _mm256_mul_pd(gamma, vt));
  const __m256d cap = _mm256_mul_pd(_mm256_set1_pd(e.mu), abs(fn));
  const __m256d within = _mm256_cmp_pd(abs(trial), cap, _CMP_LE_OQ);
  const __m256d capped = _mm256_or_pd(abs(cap), _mm256_and_pd(sign, trial));  // copysign(cap, trial)
  const __m256d ft = _mm256_blendv_pd(capped, trial, within);
  if (e.reset && e.kt > 0.0 && _mm256_movemask_pd(within) != 0xf)
    xi_s = _mm256_blendv_pd(_mm256_div_pd(neg(_mm256_add_pd(ft, _mm256_mul_pd(gamma, vt))), kt), xi_s, within);
  const __m256d fx = _mm256_sub_pd(_mm256_mul_pd(neg(fn), nx), _mm256_mul_pd(ft, ny));
  const __m256d fy = _mm256_add_pd(_mm256_mul_pd(neg(fn), ny), _mm256_mul_pd(ft, nx));
  const __m256d ti = _mm256_sub_pd(_mm256_mul_pd(rix, fy), _mm256_mul_pd(riy, fx));
  const __m256d tj = neg(_mm256_sub_pd(_mm256_mul_pd(rjx, fy), _mm256_mul_pd(rjy, fx)));
  wide::store_records(wide::PairRecords{e.spring, e.force, e.view, e.touch}, ak, false, touching, touch, xi_s, fx,
                      fy, ti, tj, nx, ny, cx, cy, overlap, fn, ft);
#undef in
}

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
  for (std::size_t g = 0; g < n; g += 4) contact4(e, s, g);
}

#else

void ellipse_linear_pairs_avx2(const EllipsePairArrays&, const std::uint32_t*, std::size_t) {
  throw std::logic_error("janssen::md: ellipse_linear_pairs_avx2 called on a build without the AVX2 kernel");
}

#endif

}  // namespace janssen::md::detail
