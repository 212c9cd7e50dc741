#include "simd_kernels.hpp"

#include <cmath>
#include <cstring>

#include <Random123/philox.h>

namespace janssen::mc::detail {

void philox_scalar(std::uint64_t path, std::uint64_t substream, std::uint64_t first_block, std::uint64_t key0,
                   std::uint64_t key1, std::uint64_t* out) {
  using Philox = r123::Philox4x64;
  const Philox::key_type key = {{key0, key1}};
  for (int i = 0; i < kPhiloxBlocks; ++i) {
    const Philox::ctr_type counter = {{path, substream, first_block + static_cast<std::uint64_t>(i), 0}};
    const Philox::ctr_type r = Philox()(counter, key);
    for (int k = 0; k < 4; ++k) out[4 * i + k] = r.v[k];
  }
}

void jumps_scalar(const std::uint64_t* words, int n, const JumpLaw& law, JumpBatch& out) {
  double u[3 * kJumpBatch];
  for (int i = 0; i < 3 * n / 2; ++i) {
    u[2 * i] = (static_cast<double>(words[i] >> 32) + 0.5) * 0x1.0p-32;
    u[2 * i + 1] = (static_cast<double>(words[i] & 0xffffffffu) + 0.5) * 0x1.0p-32;
  }
  const double minus_inv_rate = -law.inv_rate, minus_ell = -law.ell;
  for (int b = 0; b < n; ++b) {
    out.spacing[b] = std::log(u[3 * b]) * minus_inv_rate;
    out.w[b] = u[3 * b + 1];
    out.keep[b] = std::exp(std::exp(minus_ell * u[3 * b + 1]) * std::log(u[3 * b + 2]) * law.inv_lambda);
  }
  if (!law.steps) return;
  if (law.drift > 0) {
    const double minus_drift = -law.drift, inv_drift = 1 / law.drift;
    for (int b = 0; b < n; ++b) {
      const double em1 = std::expm1(minus_drift * out.spacing[b]);
      out.A[b] = (1 + em1) * out.keep[b];
      out.B[b] = -em1 * inv_drift * out.keep[b];
    }
  } else {
    for (int b = 0; b < n; ++b) {
      out.A[b] = out.keep[b];
      out.B[b] = out.spacing[b] * out.keep[b];
    }
  }
}

namespace {

bool has_avx2() { return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"); }
bool has_avx512() { return has_avx2() && __builtin_cpu_supports("avx512f"); }

const SimdKernels kScalar{"scalar", philox_scalar, jumps_scalar};
const SimdKernels kAvx2{"avx2", philox_avx2, jumps_avx2};
const SimdKernels kAvx512{"avx512", philox_avx512, jumps_avx512};

}  // namespace

const SimdKernels& simd_kernels() {
  static const SimdKernels& k = has_avx512() ? kAvx512 : has_avx2() ? kAvx2 : kScalar;
  return k;
}

const SimdKernels* simd_kernels_named(const char* name) {
  if (std::strcmp(name, "avx512") == 0) return has_avx512() ? &kAvx512 : nullptr;
  if (std::strcmp(name, "avx2") == 0) return has_avx2() ? &kAvx2 : nullptr;
  if (std::strcmp(name, "scalar") == 0) return &kScalar;
  return nullptr;
}

}  // namespace janssen::mc::detail
