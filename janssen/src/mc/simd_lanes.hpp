#pragma once
// The parts of the SIMD kernels (simd_kernels.hpp) that are the same over every vector width, as
// templates over a per-ISA ops struct O (O::V: 64-bit integer lanes, O::D: double lanes, kLanes).
// Included only by simd_kernels_avx2.cpp and simd_kernels_avx512.cpp: everything here is in an
// anonymous namespace, so each file compiles its own copy with its own -m flags and no vector code
// can stand in for a baseline symbol at link time.
#include <cstdint>

#include "simd_kernels.hpp"

namespace janssen::mc::detail {
namespace {

// (hi, lo) of the 128-bit products a b, a = a1 2^32 + a0 (a0, a1 in the low halves of the lanes).
template <class O>
inline typename O::V mulhilo(typename O::V a0, typename O::V a1, typename O::V b, typename O::V& hi) {
  using V = typename O::V;
  const V mask = O::set1(0xffffffff);
  const V b1 = O::srl32(b);
  const V ll = O::mul_epu32(a0, b), lh = O::mul_epu32(a0, b1);
  const V hl = O::mul_epu32(a1, b), hh = O::mul_epu32(a1, b1);
  const V t = O::add(hl, O::srl32(ll));
  const V u = O::add(lh, O::and_(t, mask));
  hi = O::add(O::add(hh, O::srl32(t)), O::srl32(u));
  return O::or_(O::sll32(u), O::and_(ll, mask));
}

// (h + 1/2) 2^-32 for h < 2^32 in each lane (exact: 2^52 + h as bits, minus 2^52).
template <class O>
inline typename O::D uniform(typename O::V h) {
  using D = typename O::D;
  const D two52 = O::set1_pd(0x1.0p52);
  const D d = O::sub_pd(O::as_pd(O::or_(h, O::as_int(two52))), two52);
  return O::mul_pd(O::add_pd(d, O::set1_pd(0.5)), O::set1_pd(0x1.0p-32));
}

// Philox4x64-10 (Salmon et al. 2011; multipliers and Weyl constants as Random123's) of NS O::kLanes
// blocks, NS independent sets interleaved round by round (the rounds are a latency chain): lane i of
// x[s][k] = word k of block first_block + s kLanes + i, counter (path, substream, block, 0).
template <class O, int NS>
inline void philox_lanes(std::uint64_t path, std::uint64_t substream, std::uint64_t first_block, std::uint64_t key0,
                         std::uint64_t key1, typename O::V x[NS][4]) {
  using V = typename O::V;
  constexpr std::uint64_t kM0 = 0xD2E7470EE14C6C93ULL, kM1 = 0xCA5A826395121157ULL;
  constexpr std::uint64_t kW0 = 0x9E3779B97F4A7C15ULL, kW1 = 0xBB67AE8584CAA73BULL;
  const V m0_lo = O::set1(kM0 & 0xffffffff), m0_hi = O::set1(kM0 >> 32);
  const V m1_lo = O::set1(kM1 & 0xffffffff), m1_hi = O::set1(kM1 >> 32);
  V x0[NS], x1[NS], x2[NS], x3[NS];
  for (int s = 0; s < NS; ++s) {
    x0[s] = O::set1(path);
    x1[s] = O::set1(substream);
    x2[s] = O::add(O::set1(first_block + static_cast<std::uint64_t>(s * O::kLanes)), O::iota());
    x3[s] = O::zero();
  }
  std::uint64_t k0 = key0, k1 = key1;
  for (int r = 0; r < 10; ++r) {
    if (r > 0) {
      k0 += kW0;
      k1 += kW1;
    }
    for (int s = 0; s < NS; ++s) {
      V hi0, hi1;
      const V lo0 = mulhilo<O>(m0_lo, m0_hi, x0[s], hi0);
      const V lo1 = mulhilo<O>(m1_lo, m1_hi, x2[s], hi1);
      const V y0 = O::xor_(O::xor_(hi1, x1[s]), O::set1(k0));
      const V y2 = O::xor_(O::xor_(hi0, x3[s]), O::set1(k1));
      x0[s] = y0;
      x1[s] = lo1;
      x2[s] = y2;
      x3[s] = lo0;
    }
  }
  for (int s = 0; s < NS; ++s) {
    x[s][0] = x0[s];
    x[s][1] = x1[s];
    x[s][2] = x2[s];
    x[s][3] = x3[s];
  }
}

// The law's constants in double lanes.
template <class O>
struct JumpConstants {
  typename O::D minus_inv_rate, minus_ell, inv_lambda, minus_drift, minus_inv_drift;
  explicit JumpConstants(const JumpLaw& law)
      : minus_inv_rate(O::set1_pd(-law.inv_rate)),
        minus_ell(O::set1_pd(-law.ell)),
        inv_lambda(O::set1_pd(law.inv_lambda)),
        minus_drift(O::set1_pd(-law.drift)),
        minus_inv_drift(O::set1_pd(-1 / law.drift)) {}
};

// expm1(x) for x <= 0: when every lane has x > -2^-5 (at the paper point drift x spacing is about
// -4e-4), the Taylor polynomial to x^8 by Horner (relative remainder below |x|^8 / 9! < 2^-40 / 362880
// = 2.5e-18, so the rounding of the nine steps decides: about 1 ulp); else SLEEF's expm1 for the vector.
template <class O>
inline typename O::D expm1_small(typename O::D x) {
  using D = typename O::D;
  if (!O::all_above(x, -0x1.0p-5)) return O::expm1(x);
  D p = O::add_pd(O::set1_pd(1.0 / 5040), O::mul_pd(x, O::set1_pd(1.0 / 40320)));
  p = O::add_pd(O::set1_pd(1.0 / 720), O::mul_pd(x, p));
  p = O::add_pd(O::set1_pd(1.0 / 120), O::mul_pd(x, p));
  p = O::add_pd(O::set1_pd(1.0 / 24), O::mul_pd(x, p));
  p = O::add_pd(O::set1_pd(1.0 / 6), O::mul_pd(x, p));
  p = O::add_pd(O::set1_pd(0.5), O::mul_pd(x, p));
  p = O::add_pd(O::set1_pd(1.0), O::mul_pd(x, p));
  return O::mul_pd(x, p);
}

// Jumps b .. b + kLanes - 1 from their uniforms (U0, W, U2) (the formulas of JumpKernel).
template <class O>
inline void jumps_lanes(typename O::D u0, typename O::D w, typename O::D u2, const JumpLaw& law,
                        const JumpConstants<O>& c, int b, JumpBatch& out) {
  using D = typename O::D;
  const D spacing = O::mul_pd(O::log(u0), c.minus_inv_rate);
  const D t = O::exp(O::mul_pd(c.minus_ell, w));
  const D keep = O::exp(O::mul_pd(O::mul_pd(t, O::log(u2)), c.inv_lambda));
  O::storeu_pd(out.spacing + b, spacing);
  O::storeu_pd(out.w + b, w);
  O::storeu_pd(out.keep + b, keep);
  if (!law.steps) return;
  if (law.drift > 0) {
    const D em1 = expm1_small<O>(O::mul_pd(c.minus_drift, spacing));
    O::storeu_pd(out.A + b, O::mul_pd(O::add_pd(O::set1_pd(1.0), em1), keep));
    O::storeu_pd(out.B + b, O::mul_pd(O::mul_pd(em1, c.minus_inv_drift), keep));
  } else {
    O::storeu_pd(out.A + b, keep);
    O::storeu_pd(out.B + b, O::mul_pd(spacing, keep));
  }
}

}  // namespace
}  // namespace janssen::mc::detail
