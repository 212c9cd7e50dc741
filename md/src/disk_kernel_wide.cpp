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
// The first three columns of the rows q[0..3]: c0 = (rows[q[0]].v[0], ..., rows[q[3]].v[0]), ...
__attribute__((target("avx2"), always_inline)) inline void columns(const Row4* rows, const std::uint32_t* q, __m256d& c0,
                                                                    __m256d& c1, __m256d& c2) {
  const __m256d r0 = _mm256_load_pd(rows[q[0]].v), r1 = _mm256_load_pd(rows[q[1]].v);
  const __m256d r2 = _mm256_load_pd(rows[q[2]].v), r3 = _mm256_load_pd(rows[q[3]].v);
  const __m256d t0 = _mm256_unpacklo_pd(r0, r1), t1 = _mm256_unpackhi_pd(r0, r1);  // c0 c0 c2 c2, c1 c1 c3 c3
  const __m256d t2 = _mm256_unpacklo_pd(r2, r3), t3 = _mm256_unpackhi_pd(r2, r3);
  c0 = _mm256_permute2f128_pd(t0, t2, 0x20);
  c1 = _mm256_permute2f128_pd(t1, t3, 0x20);
  c2 = _mm256_permute2f128_pd(t0, t2, 0x31);
}

// Four pairs active[0..3]; a pair may appear more than once (the same inputs give the same records).
__attribute__((target("avx2"), always_inline)) inline void pairs4(const DiskPairArrays& d, const std::uint32_t* active) {
  const __m128i kv = _mm_loadu_si128(reinterpret_cast<const __m128i*>(active));
  const std::uint32_t k0 = active[0];
  const __m128i run = _mm_add_epi32(_mm_set1_epi32(static_cast<int>(k0)), _mm_setr_epi32(0, 1, 2, 3));
  const bool contiguous = _mm_movemask_epi8(_mm_cmpeq_epi32(kv, run)) == 0xffff;
  __m256d xi_s;  // the springs
  if (contiguous) {
    xi_s = _mm256_loadu_pd(d.spring + k0);
  } else {
    xi_s = gather(d.spring, kv);
  }
  std::uint32_t i[4], j[4];
  for (int l = 0; l < 4; ++l) {
    i[l] = d.pair_i[active[l]];
    j[l] = d.pair_j[active[l]];
  }
  const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0), half = _mm256_set1_pd(0.5);
  const __m256d sign = _mm256_set1_pd(-0.0);

  // disk_disk_contact
  __m256d xi, yi, ai, xj, yj, aj, vxi, vyi, omi, vxj, vyj, omj;
  columns(d.pos, i, xi, yi, ai);
  columns(d.pos, j, xj, yj, aj);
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
  columns(d.vel, i, vxi, vyi, omi);
  columns(d.vel, j, vxj, vyj, omj);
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
  if (d.reset && d.kt > 0.0 && _mm256_movemask_pd(within) != 0xf)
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
  // Views of touching pairs; the lanes apart write theirs to a sink (no branch on touching).
  ContactView sink;
  ContactView* dst[4];
  for (int l = 0; l < 4; ++l) {  // select by a mask: GCC turns the ternary into an unpredictable branch
    const std::uintptr_t to = reinterpret_cast<std::uintptr_t>(&d.view[active[l]]);
    const std::uintptr_t away = reinterpret_cast<std::uintptr_t>(&sink);
    const std::uintptr_t m = 0u - static_cast<std::uintptr_t>((touching >> l) & 1);
    dst[l] = reinterpret_cast<ContactView*>(away ^ ((to ^ away) & m));
  }
  const __m256d u0 = _mm256_unpacklo_pd(nx, ny), u1 = _mm256_unpackhi_pd(nx, ny);  // nx0 ny0 nx2 ny2, nx1 ny1 nx3 ny3
  const __m256d u2 = _mm256_unpacklo_pd(cx, cy), u3 = _mm256_unpackhi_pd(cx, cy);
  const __m256d w0 = _mm256_unpacklo_pd(overlap, fn), w1 = _mm256_unpackhi_pd(overlap, fn);  // ov0 fn0 ov2 fn2, ...
  static_assert(sizeof(ContactView) == 7 * sizeof(double), "ContactView is seven doubles");
  alignas(32) double fts[4];
  _mm256_store_pd(fts, ft);
  const __m256d row[4] = {_mm256_permute2f128_pd(u0, u2, 0x20), _mm256_permute2f128_pd(u1, u3, 0x20),
                          _mm256_permute2f128_pd(u0, u2, 0x31), _mm256_permute2f128_pd(u1, u3, 0x31)};
  const __m128d tail[4] = {_mm256_castpd256_pd128(w0), _mm256_castpd256_pd128(w1), _mm256_extractf128_pd(w0, 1),
                           _mm256_extractf128_pd(w1, 1)};
  for (int l = 0; l < 4; ++l) {
    double* o = &dst[l]->nx;
    _mm256_storeu_pd(o, row[l]);      // nx ny cx cy
    _mm_storeu_pd(o + 4, tail[l]);    // overlap fn
    o[6] = fts[l];                    // ft
  }
}

}  // namespace

__attribute__((target("avx2"))) void disk_linear_pairs_avx2(const DiskPairArrays& d, const std::uint32_t* active,
                                                            std::size_t count) {
  std::size_t c = 0;
  for (; c + 4 <= count; c += 4) pairs4(d, active + c);
  if (c == count) return;
  std::uint32_t last[4];
  for (std::size_t l = 0; l < 4; ++l) last[l] = active[c + l < count ? c + l : count - 1];
  pairs4(d, last);
}

__attribute__((target("avx2"))) double disk_kick_drift_avx2(const DiskMoveArrays& m, std::size_t q0, std::size_t n4,
                                                            double my_max) {
  const __m256d dt = _mm256_set1_pd(m.dt), half = _mm256_set1_pd(m.half), zero = _mm256_setzero_pd();
  __m256d mx = _mm256_set1_pd(my_max);
  for (std::size_t c = 0; c < n4; ++c) {
    const std::size_t q = q0 + 4 * c;
    const __m256d im = _mm256_div_pd(half, _mm256_loadu_pd(m.mass + q));
    const __m256d vx = _mm256_add_pd(_mm256_loadu_pd(m.vx + q), _mm256_mul_pd(_mm256_loadu_pd(m.fx + q), im));
    const __m256d vy = _mm256_add_pd(_mm256_loadu_pd(m.vy + q), _mm256_mul_pd(_mm256_loadu_pd(m.fy + q), im));
    const __m256d om = _mm256_add_pd(_mm256_loadu_pd(m.omega + q),
                                     _mm256_mul_pd(_mm256_loadu_pd(m.torque + q),
                                                   _mm256_div_pd(half, _mm256_loadu_pd(m.inertia + q))));
    const __m256d x = _mm256_add_pd(_mm256_loadu_pd(m.x + q), _mm256_mul_pd(vx, dt));
    const __m256d y = _mm256_add_pd(_mm256_loadu_pd(m.y + q), _mm256_mul_pd(vy, dt));
    _mm256_storeu_pd(m.vx + q, vx);
    _mm256_storeu_pd(m.vy + q, vy);
    _mm256_storeu_pd(m.omega + q, om);
    _mm256_storeu_pd(m.x + q, x);
    _mm256_storeu_pd(m.y + q, y);
    _mm256_storeu_pd(m.angle + q, _mm256_add_pd(_mm256_loadu_pd(m.angle + q), _mm256_mul_pd(om, dt)));
    const __m256d dx = _mm256_sub_pd(x, _mm256_loadu_pd(m.x_build + q));
    const __m256d dy = _mm256_sub_pd(y, _mm256_loadu_pd(m.y_build + q));
    // std::max(my_max, d2): the running value unless d2 is larger (a NaN d2 is skipped)
    mx = _mm256_max_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)), mx);
    // rows: (x, y) into pos, (vx, vy, omega, 0) into vel
    const __m256d xy02 = _mm256_unpacklo_pd(x, y), xy13 = _mm256_unpackhi_pd(x, y);
    _mm_storeu_pd(m.pos[q].v, _mm256_castpd256_pd128(xy02));
    _mm_storeu_pd(m.pos[q + 1].v, _mm256_castpd256_pd128(xy13));
    _mm_storeu_pd(m.pos[q + 2].v, _mm256_extractf128_pd(xy02, 1));
    _mm_storeu_pd(m.pos[q + 3].v, _mm256_extractf128_pd(xy13, 1));
    const __m256d t0 = _mm256_unpacklo_pd(vx, vy), t1 = _mm256_unpackhi_pd(vx, vy);
    const __m256d t2 = _mm256_unpacklo_pd(om, zero), t3 = _mm256_unpackhi_pd(om, zero);
    _mm256_store_pd(m.vel[q].v, _mm256_permute2f128_pd(t0, t2, 0x20));
    _mm256_store_pd(m.vel[q + 1].v, _mm256_permute2f128_pd(t1, t3, 0x20));
    _mm256_store_pd(m.vel[q + 2].v, _mm256_permute2f128_pd(t0, t2, 0x31));
    _mm256_store_pd(m.vel[q + 3].v, _mm256_permute2f128_pd(t1, t3, 0x31));
  }
  alignas(32) double lanes[4];
  _mm256_store_pd(lanes, mx);
  for (const double v : lanes) my_max = my_max < v ? v : my_max;
  return my_max;
}

namespace {
// Columns fx, fy, ti, tj of the records force[k[0..3]].
__attribute__((target("avx2"), always_inline)) inline void force_columns(const PairForce* force, const std::uint32_t* k,
                                                                          __m256d& fx, __m256d& fy, __m256d& ti,
                                                                          __m256d& tj) {
  const __m256d r0 = _mm256_loadu_pd(&force[k[0]].fx), r1 = _mm256_loadu_pd(&force[k[1]].fx);
  const __m256d r2 = _mm256_loadu_pd(&force[k[2]].fx), r3 = _mm256_loadu_pd(&force[k[3]].fx);
  const __m256d t0 = _mm256_unpacklo_pd(r0, r1), t1 = _mm256_unpackhi_pd(r0, r1);  // fx fx ti ti, fy fy tj tj
  const __m256d t2 = _mm256_unpacklo_pd(r2, r3), t3 = _mm256_unpackhi_pd(r2, r3);
  fx = _mm256_permute2f128_pd(t0, t2, 0x20);
  fy = _mm256_permute2f128_pd(t1, t3, 0x20);
  ti = _mm256_permute2f128_pd(t0, t2, 0x31);
  tj = _mm256_permute2f128_pd(t1, t3, 0x31);
}
}  // namespace

__attribute__((target("avx2"))) void disk_pair_sums_avx2(const DiskSumArrays& s, std::size_t q0, std::size_t n4) {
  constexpr std::uint32_t G = 4;  // System::Impl::kGatherSlots
  const __m256d g = _mm256_set1_pd(s.gravity);
  for (std::size_t c = 0; c < n4; ++c) {
    const std::size_t q = q0 + 4 * c;
    const std::uint32_t* slot = s.slots + q * 2 * G;
    __m256d fx = _mm256_setzero_pd(), fy = fx, t = fx, a, b, ti, tj;
    for (std::uint32_t j = 0; j < G; ++j) {  // partners below: fx -= f.fx, fy -= f.fy, t += f.tj
      const std::uint32_t k[4] = {slot[j], slot[2 * G + j], slot[4 * G + j], slot[6 * G + j]};
      force_columns(s.force, k, a, b, ti, tj);
      fx = _mm256_sub_pd(fx, a);
      fy = _mm256_sub_pd(fy, b);
      t = _mm256_add_pd(t, tj);
    }
    bool more_below = false, more_above = false;
    for (std::size_t l = 0; l < 4; ++l) {
      more_below |= s.rev_start[q + l + 1] - s.rev_start[q + l] > G;
      more_above |= s.start[q + l + 1] - s.start[q + l] > G;
    }
    alignas(32) double lx[4], ly[4], lt[4];
    if (more_below) {  // the rest of the partners below, lane by lane
      _mm256_store_pd(lx, fx);
      _mm256_store_pd(ly, fy);
      _mm256_store_pd(lt, t);
      for (std::size_t l = 0; l < 4; ++l)
        for (std::uint32_t r = s.rev_start[q + l] + G; r < s.rev_start[q + l + 1]; ++r) {
          const PairForce& f = s.force[s.rev_pair[r]];
          lx[l] -= f.fx;
          ly[l] -= f.fy;
          lt[l] += f.tj;
        }
      fx = _mm256_load_pd(lx);
      fy = _mm256_load_pd(ly);
      t = _mm256_load_pd(lt);
    }
    for (std::uint32_t j = 0; j < G; ++j) {  // partners above: fx += f.fx, fy += f.fy, t += f.ti
      const std::uint32_t k[4] = {slot[G + j], slot[3 * G + j], slot[5 * G + j], slot[7 * G + j]};
      force_columns(s.force, k, a, b, ti, tj);
      fx = _mm256_add_pd(fx, a);
      fy = _mm256_add_pd(fy, b);
      t = _mm256_add_pd(t, ti);
    }
    if (more_above) {
      _mm256_store_pd(lx, fx);
      _mm256_store_pd(ly, fy);
      _mm256_store_pd(lt, t);
      for (std::size_t l = 0; l < 4; ++l)
        for (std::uint32_t k = s.start[q + l] + G; k < s.start[q + l + 1]; ++k) {
          const PairForce& f = s.force[k];
          lx[l] += f.fx;
          ly[l] += f.fy;
          lt[l] += f.ti;
        }
      fx = _mm256_load_pd(lx);
      fy = _mm256_load_pd(ly);
      t = _mm256_load_pd(lt);
    }
    fy = _mm256_sub_pd(fy, _mm256_mul_pd(_mm256_loadu_pd(s.mass + q), g));
    _mm256_storeu_pd(s.fx + q, fx);
    _mm256_storeu_pd(s.fy + q, fy);
    _mm256_storeu_pd(s.torque + q, t);
  }
}

__attribute__((target("avx2"))) void disk_kick_avx2(const DiskMoveArrays& m, std::size_t q0, std::size_t n4) {
  const __m256d half = _mm256_set1_pd(m.half), zero = _mm256_setzero_pd();
  for (std::size_t c = 0; c < n4; ++c) {
    const std::size_t q = q0 + 4 * c;
    const __m256d im = _mm256_div_pd(half, _mm256_loadu_pd(m.mass + q));
    const __m256d vx = _mm256_add_pd(_mm256_loadu_pd(m.vx + q), _mm256_mul_pd(_mm256_loadu_pd(m.fx + q), im));
    const __m256d vy = _mm256_add_pd(_mm256_loadu_pd(m.vy + q), _mm256_mul_pd(_mm256_loadu_pd(m.fy + q), im));
    const __m256d om = _mm256_add_pd(_mm256_loadu_pd(m.omega + q),
                                     _mm256_mul_pd(_mm256_loadu_pd(m.torque + q),
                                                   _mm256_div_pd(half, _mm256_loadu_pd(m.inertia + q))));
    _mm256_storeu_pd(m.vx + q, vx);
    _mm256_storeu_pd(m.vy + q, vy);
    _mm256_storeu_pd(m.omega + q, om);
    const __m256d t0 = _mm256_unpacklo_pd(vx, vy), t1 = _mm256_unpackhi_pd(vx, vy);
    const __m256d t2 = _mm256_unpacklo_pd(om, zero), t3 = _mm256_unpackhi_pd(om, zero);
    _mm256_store_pd(m.vel[q].v, _mm256_permute2f128_pd(t0, t2, 0x20));
    _mm256_store_pd(m.vel[q + 1].v, _mm256_permute2f128_pd(t1, t3, 0x20));
    _mm256_store_pd(m.vel[q + 2].v, _mm256_permute2f128_pd(t0, t2, 0x31));
    _mm256_store_pd(m.vel[q + 3].v, _mm256_permute2f128_pd(t1, t3, 0x31));
  }
}

#else

bool cpu_has_avx2() { return false; }
void disk_pair_sums_avx2(const DiskSumArrays&, std::size_t, std::size_t) {
  throw std::logic_error("janssen::md: disk_pair_sums_avx2 called on a build without the AVX2 kernel");
}
void disk_kick_avx2(const DiskMoveArrays&, std::size_t, std::size_t) {
  throw std::logic_error("janssen::md: disk_kick_avx2 called on a build without the AVX2 kernel");
}
double disk_kick_drift_avx2(const DiskMoveArrays&, std::size_t, std::size_t, double) {
  throw std::logic_error("janssen::md: disk_kick_drift_avx2 called on a build without the AVX2 kernel");
}
void disk_linear_pairs_avx2(const DiskPairArrays&, const std::uint32_t*, std::size_t) {
  throw std::logic_error("janssen::md: disk_linear_pairs_avx2 called on a build without the AVX2 kernel");
}

#endif

}  // namespace janssen::md::detail
