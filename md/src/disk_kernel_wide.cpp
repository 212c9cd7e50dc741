// The disk pair kernel of the linear law, four pairs per call with AVX2, and the per-particle sums,
// half-kicks and drift of any shape (disk_kernel_wide.hpp).
// Lane by lane the operations of disk_disk_contact and pair_force_from<DiskLinear> in their order;
// the target is "avx2" without "fma", so GCC cannot contract a * b + c.
#include "disk_kernel_wide.hpp"

#include <stdexcept>


#if defined(__GNUC__) && defined(__x86_64__)
#include <immintrin.h>
#define JANSSEN_MD_HAVE_AVX2_KERNEL 1
#include "wide_records.hpp"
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
using wide::abs;
using wide::neg;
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

// U groups of four pairs, active[4u .. 4u + 3]; a pair may appear more than once (the same inputs
// give the same records). Every statement runs for each group in turn (the loops over u unroll), so
// that the groups' long dependency chains (sqrt, division) overlap in the out-of-order window.
#define JANSSEN_EACH for (int u = 0; u < U; ++u)
template <int U>
__attribute__((target("avx2"), always_inline)) inline void pairs(const DiskPairArrays& d, const std::uint32_t* active) {
  const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0), half = _mm256_set1_pd(0.5);
  const __m256d sign = _mm256_set1_pd(-0.0), ones = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
  bool contiguous[U];
  __m256d xi_s[U];  // the springs
  std::uint32_t i[U][4], j[U][4];
  JANSSEN_EACH {
    const std::uint32_t* ak = active + 4 * u;
    const __m128i kv = _mm_loadu_si128(reinterpret_cast<const __m128i*>(ak));
    const __m128i run = _mm_add_epi32(_mm_set1_epi32(static_cast<int>(ak[0])), _mm_setr_epi32(0, 1, 2, 3));
    contiguous[u] = _mm_movemask_epi8(_mm_cmpeq_epi32(kv, run)) == 0xffff;
    xi_s[u] = contiguous[u] ? _mm256_loadu_pd(d.spring + ak[0]) : gather(d.spring, kv);
    for (int l = 0; l < 4; ++l) {
      i[u][l] = d.pair_i[ak[l]];
      j[u][l] = d.pair_j[ak[l]];
    }
  }
  // disk_disk_contact
  __m256d xi[U], yi[U], ai[U], xj[U], yj[U], aj[U], rx[U], ry[U], d2[U], rs[U], touch[U], dist[U], inv[U];
  __m256d overlap[U], nx[U], ny[U], arm[U], cx[U], cy[U];
  int touching[U];
  JANSSEN_EACH columns(d.pos, i[u], xi[u], yi[u], ai[u]);
  JANSSEN_EACH columns(d.pos, j[u], xj[u], yj[u], aj[u]);
  JANSSEN_EACH rx[u] = _mm256_sub_pd(xj[u], xi[u]);
  JANSSEN_EACH ry[u] = _mm256_sub_pd(yj[u], yi[u]);
  JANSSEN_EACH d2[u] = _mm256_add_pd(_mm256_mul_pd(rx[u], rx[u]), _mm256_mul_pd(ry[u], ry[u]));
  JANSSEN_EACH rs[u] = _mm256_add_pd(ai[u], aj[u]);
  JANSSEN_EACH {
    const __m256d apart = _mm256_or_pd(_mm256_cmp_pd(d2[u], _mm256_mul_pd(rs[u], rs[u]), _CMP_GE_OQ),
                                       _mm256_cmp_pd(d2[u], zero, _CMP_EQ_OQ));
    touching[u] = ~_mm256_movemask_pd(apart) & 0xf;
    touch[u] = _mm256_xor_pd(apart, ones);
  }
  JANSSEN_EACH dist[u] = _mm256_sqrt_pd(d2[u]);
  JANSSEN_EACH inv[u] = _mm256_div_pd(one, dist[u]);
  JANSSEN_EACH overlap[u] = _mm256_sub_pd(rs[u], dist[u]);
  JANSSEN_EACH nx[u] = _mm256_mul_pd(rx[u], inv[u]);
  JANSSEN_EACH ny[u] = _mm256_mul_pd(ry[u], inv[u]);
  JANSSEN_EACH arm[u] = _mm256_sub_pd(ai[u], _mm256_mul_pd(half, overlap[u]));
  JANSSEN_EACH cx[u] = _mm256_add_pd(xi[u], _mm256_mul_pd(arm[u], nx[u]));
  JANSSEN_EACH cy[u] = _mm256_add_pd(yi[u], _mm256_mul_pd(arm[u], ny[u]));

  // pair_force_from
  __m256d rix[U], riy[U], rjx[U], rjy[U], vxi[U], vyi[U], omi[U], vxj[U], vyj[U], omj[U], dvx[U], dvy[U];
  __m256d vn[U], vt[U], fn[U], trial[U], cap[U], within[U], ft[U], fx[U], fy[U], ti[U], tj[U];
  JANSSEN_EACH rix[u] = _mm256_sub_pd(cx[u], xi[u]);
  JANSSEN_EACH riy[u] = _mm256_sub_pd(cy[u], yi[u]);
  JANSSEN_EACH rjx[u] = _mm256_sub_pd(cx[u], xj[u]);
  JANSSEN_EACH rjy[u] = _mm256_sub_pd(cy[u], yj[u]);
  JANSSEN_EACH columns(d.vel, i[u], vxi[u], vyi[u], omi[u]);
  JANSSEN_EACH columns(d.vel, j[u], vxj[u], vyj[u], omj[u]);
  JANSSEN_EACH dvx[u] = _mm256_sub_pd(_mm256_sub_pd(vxi[u], _mm256_mul_pd(omi[u], riy[u])),
                                      _mm256_sub_pd(vxj[u], _mm256_mul_pd(omj[u], rjy[u])));
  JANSSEN_EACH dvy[u] = _mm256_sub_pd(_mm256_add_pd(vyi[u], _mm256_mul_pd(omi[u], rix[u])),
                                      _mm256_add_pd(vyj[u], _mm256_mul_pd(omj[u], rjx[u])));
  JANSSEN_EACH vn[u] = _mm256_add_pd(_mm256_mul_pd(dvx[u], nx[u]), _mm256_mul_pd(dvy[u], ny[u]));
  JANSSEN_EACH vt[u] = _mm256_add_pd(_mm256_mul_pd(neg(dvx[u]), ny[u]), _mm256_mul_pd(dvy[u], nx[u]));
  // LinearNormalLaw::force
  const __m256d k = _mm256_set1_pd(d.k), nu = _mm256_set1_pd(d.nu);
  JANSSEN_EACH fn[u] = _mm256_add_pd(_mm256_mul_pd(k, overlap[u]), _mm256_mul_pd(nu, vn[u]));
  if (d.clamp) JANSSEN_EACH fn[u] = _mm256_blendv_pd(fn[u], zero, _mm256_cmp_pd(fn[u], zero, _CMP_LT_OQ));
  // TangentialLaw::force
  const __m256d gamma = _mm256_set1_pd(d.gamma), kt = _mm256_set1_pd(d.kt), dt = _mm256_set1_pd(d.dt);
  const __m256d mu = _mm256_set1_pd(d.mu);
  JANSSEN_EACH xi_s[u] = _mm256_add_pd(xi_s[u], _mm256_mul_pd(vt[u], dt));
  JANSSEN_EACH trial[u] = _mm256_sub_pd(_mm256_mul_pd(neg(kt), xi_s[u]), _mm256_mul_pd(gamma, vt[u]));
  JANSSEN_EACH cap[u] = _mm256_mul_pd(mu, abs(fn[u]));
  JANSSEN_EACH within[u] = _mm256_cmp_pd(abs(trial[u]), cap[u], _CMP_LE_OQ);
  JANSSEN_EACH {
    const __m256d capped = _mm256_or_pd(abs(cap[u]), _mm256_and_pd(sign, trial[u]));  // copysign(cap, trial)
    ft[u] = _mm256_blendv_pd(capped, trial[u], within[u]);
  }
  if (d.reset && d.kt > 0.0)
    JANSSEN_EACH if (_mm256_movemask_pd(within[u]) != 0xf) xi_s[u] = _mm256_blendv_pd(
        _mm256_div_pd(neg(_mm256_add_pd(ft[u], _mm256_mul_pd(gamma, vt[u]))), kt), xi_s[u], within[u]);
  JANSSEN_EACH fx[u] = _mm256_sub_pd(_mm256_mul_pd(neg(fn[u]), nx[u]), _mm256_mul_pd(ft[u], ny[u]));
  JANSSEN_EACH fy[u] = _mm256_add_pd(_mm256_mul_pd(neg(fn[u]), ny[u]), _mm256_mul_pd(ft[u], nx[u]));
  JANSSEN_EACH ti[u] = _mm256_sub_pd(_mm256_mul_pd(rix[u], fy[u]), _mm256_mul_pd(riy[u], fx[u]));
  JANSSEN_EACH tj[u] = neg(_mm256_sub_pd(_mm256_mul_pd(rjx[u], fy[u]), _mm256_mul_pd(rjy[u], fx[u])));

  const wide::PairRecords rec{d.spring, d.force, d.view, d.touch};
  JANSSEN_EACH wide::store_records(rec, active + 4 * u, contiguous[u], touching[u], touch[u], xi_s[u], fx[u], fy[u], ti[u],
                             tj[u], nx[u], ny[u], cx[u], cy[u], overlap[u], fn[u], ft[u]);
}
#undef JANSSEN_EACH

}  // namespace

__attribute__((target("avx2"))) void disk_linear_pairs_avx2(const DiskPairArrays& d, const std::uint32_t* active,
                                                            std::size_t count) {
  constexpr int U = 2;  // interleaved groups (three: no faster, docs/benchmarks.md)
  std::size_t c = 0;
  for (; c + 4 * U <= count; c += 4 * U) pairs<U>(d, active + c);
  for (; c + 4 <= count; c += 4) pairs<1>(d, active + c);
  if (c == count) return;
  std::uint32_t last[4];
  for (std::size_t l = 0; l < 4; ++l) last[l] = active[c + l < count ? c + l : count - 1];
  pairs<1>(d, last);
}

namespace {
// The half-kick of particles q..q+3, the scalar one's operations: v += F (half / m),
// omega += torque (half / I); the new velocities are returned in vx, vy, om.
__attribute__((target("avx2"), always_inline)) inline void half_kick4(const MoveArrays& m, std::size_t q,
                                                                      __m256d half, __m256d& vx, __m256d& vy,
                                                                      __m256d& om) {
  const __m256d im = _mm256_div_pd(half, _mm256_loadu_pd(m.mass + q));
  vx = _mm256_add_pd(_mm256_loadu_pd(m.vx + q), _mm256_mul_pd(_mm256_loadu_pd(m.fx + q), im));
  vy = _mm256_add_pd(_mm256_loadu_pd(m.vy + q), _mm256_mul_pd(_mm256_loadu_pd(m.fy + q), im));
  om = _mm256_add_pd(_mm256_loadu_pd(m.omega + q),
                     _mm256_mul_pd(_mm256_loadu_pd(m.torque + q), _mm256_div_pd(half, _mm256_loadu_pd(m.inertia + q))));
}

// Rows (vx, vy, omega, 0) of particles q..q+3 into m.vel.
__attribute__((target("avx2"), always_inline)) inline void velocity_rows4(const MoveArrays& m, std::size_t q,
                                                                          __m256d vx, __m256d vy, __m256d om) {
  const __m256d zero = _mm256_setzero_pd();
  const __m256d t0 = _mm256_unpacklo_pd(vx, vy), t1 = _mm256_unpackhi_pd(vx, vy);
  const __m256d t2 = _mm256_unpacklo_pd(om, zero), t3 = _mm256_unpackhi_pd(om, zero);
  _mm256_store_pd(m.vel[q].v, _mm256_permute2f128_pd(t0, t2, 0x20));
  _mm256_store_pd(m.vel[q + 1].v, _mm256_permute2f128_pd(t1, t3, 0x20));
  _mm256_store_pd(m.vel[q + 2].v, _mm256_permute2f128_pd(t0, t2, 0x31));
  _mm256_store_pd(m.vel[q + 3].v, _mm256_permute2f128_pd(t1, t3, 0x31));
}
}  // namespace

__attribute__((target("avx2"))) double kick_drift_avx2(const MoveArrays& m, std::size_t q0, std::size_t n4,
                                                            double my_max) {
  const __m256d dt = _mm256_set1_pd(m.dt), half = _mm256_set1_pd(m.half);
  __m256d mx = _mm256_set1_pd(my_max);
  for (std::size_t c = 0; c < n4; ++c) {
    const std::size_t q = q0 + 4 * c;
    __m256d vx, vy, om;
    half_kick4(m, q, half, vx, vy, om);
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
    if (!m.pos) continue;
    // rows: (x, y) into pos, (vx, vy, omega, 0) into vel
    const __m256d xy02 = _mm256_unpacklo_pd(x, y), xy13 = _mm256_unpackhi_pd(x, y);
    _mm_storeu_pd(m.pos[q].v, _mm256_castpd256_pd128(xy02));
    _mm_storeu_pd(m.pos[q + 1].v, _mm256_castpd256_pd128(xy13));
    _mm_storeu_pd(m.pos[q + 2].v, _mm256_extractf128_pd(xy02, 1));
    _mm_storeu_pd(m.pos[q + 3].v, _mm256_extractf128_pd(xy13, 1));
    velocity_rows4(m, q, vx, vy, om);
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

__attribute__((target("avx2"))) void pair_sums_avx2(const SumArrays& s, std::size_t q0, std::size_t n4) {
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

// flatten: sin_cos_batch is inlined here and vectorised for AVX2 (without "fma": the same operations).
__attribute__((target("avx2"), flatten)) void sin_cos_batch8_avx2(const double* x, double* sin_x, double* cos_x) {
  sin_cos_batch<8>(x, sin_x, cos_x);
}

__attribute__((target("avx2"), flatten)) void shape_matrices8_avx2(const double* angle, const double* a, const double* b,
                                                                    ShapeMatrix* out) {
  double two_angle[8], s2[8], c2[8];
  for (int l = 0; l < 8; ++l) two_angle[l] = 2.0 * angle[l];
  sin_cos_batch<8>(two_angle, s2, c2);
  for (int l = 0; l < 8; ++l) out[l] = shape_matrix_from(a[l], b[l], s2[l], c2[l]);
}

__attribute__((target("avx2"))) void kick_avx2(const MoveArrays& m, std::size_t q0, std::size_t n4) {
  const __m256d half = _mm256_set1_pd(m.half);
  for (std::size_t c = 0; c < n4; ++c) {
    const std::size_t q = q0 + 4 * c;
    __m256d vx, vy, om;
    half_kick4(m, q, half, vx, vy, om);
    _mm256_storeu_pd(m.vx + q, vx);
    _mm256_storeu_pd(m.vy + q, vy);
    _mm256_storeu_pd(m.omega + q, om);
    if (!m.vel) continue;
    velocity_rows4(m, q, vx, vy, om);
  }
}

#else

bool cpu_has_avx2() { return false; }
void pair_sums_avx2(const SumArrays&, std::size_t, std::size_t) {
  throw std::logic_error("janssen::md: pair_sums_avx2 called on a build without the AVX2 kernel");
}
void shape_matrices8_avx2(const double*, const double*, const double*, ShapeMatrix*) {
  throw std::logic_error("janssen::md: shape_matrices8_avx2 called on a build without the AVX2 kernel");
}
void sin_cos_batch8_avx2(const double*, double*, double*) {
  throw std::logic_error("janssen::md: sin_cos_batch8_avx2 called on a build without the AVX2 kernel");
}
void kick_avx2(const MoveArrays&, std::size_t, std::size_t) {
  throw std::logic_error("janssen::md: kick_avx2 called on a build without the AVX2 kernel");
}
double kick_drift_avx2(const MoveArrays&, std::size_t, std::size_t, double) {
  throw std::logic_error("janssen::md: kick_drift_avx2 called on a build without the AVX2 kernel");
}
void disk_linear_pairs_avx2(const DiskPairArrays&, const std::uint32_t*, std::size_t) {
  throw std::logic_error("janssen::md: disk_linear_pairs_avx2 called on a build without the AVX2 kernel");
}

#endif

}  // namespace janssen::md::detail
