#pragma once
// SIMD kernels of the Monte Carlo (internal to janssen::core): Philox4x64-10 blocks and the
// jump series' batched transcendentals. One set per instruction set, chosen once at run time:
// AVX-512 and AVX2 (+ FMA) evaluate SLEEF's deterministic "finz" functions (1 ulp; the same bits
// on every CPU with FMA); other x86-64 CPUs the C library's log, exp and expm1 (whose last bits
// differ). The Philox words are the same on every path (integer arithmetic).
#include <cstdint>

namespace janssen::mc::detail {

constexpr int kPhiloxBlocks = 16;  // Philox4x64 blocks per call: 64 words
constexpr int kJumpBatch = 64;    // most jumps per jump-kernel call (96 Philox words)
constexpr int kJumpStep = 16;     // the count of jumps per call is a multiple of this (24 words)

// Words of blocks first_block .. first_block + kPhiloxBlocks - 1 of Philox4x64-10 with key (key0, key1) and
// counter (path, substream, block, 0): out[4 i + k] = word k of block first_block + i.
using PhiloxKernel = void (*)(std::uint64_t path, std::uint64_t substream, std::uint64_t first_block,
                              std::uint64_t key0, std::uint64_t key1, std::uint64_t* out);

// Compound Poisson jumps: rate 1 / inv_rate, mark W, J = exp(-ell W) V / lambda, drift c between jumps.
struct JumpLaw {
  double inv_rate = 1, ell = 0, inv_lambda = 1, drift = 0;
  bool steps = false;  // also A, B below
};

struct JumpBatch {
  double spacing[kJumpBatch], w[kJumpBatch], keep[kJumpBatch], A[kJumpBatch], B[kJumpBatch];
};

// From the 3 n / 2 words of n jumps (n a multiple of kJumpStep, at most kJumpBatch): uniforms u_k = (h_k + 1/2) 2^-32, h_2i and h_2i+1 the
// high and low 32 bits of word i; jump b takes (U0, W, U2) = (u_3b, u_3b+1, u_3b+2):
//   spacing = -log(U0) inv_rate, keep = exp(exp(-ell W) log(U2) inv_lambda),
//   with steps: em1 = expm1(-drift spacing), A = (1 + em1) keep, B = -em1 / drift keep
//   (drift 0: A = keep, B = spacing keep), so that S A + B is the drift over the spacing and the jump.
using JumpKernel = void (*)(const std::uint64_t* words, int n, const JumpLaw& law, JumpBatch& out);

struct SimdKernels {
  const char* name;  // "avx512", "avx2", "scalar"
  PhiloxKernel philox;
  JumpKernel jumps;
};

// The kernels of this CPU (AVX-512, else AVX2 + FMA, else scalar).
const SimdKernels& simd_kernels();
// The kernels of one instruction set by name, null when this CPU lacks it (tests, benchmarks).
const SimdKernels* simd_kernels_named(const char* name);

void philox_scalar(std::uint64_t path, std::uint64_t substream, std::uint64_t first_block, std::uint64_t key0,
                   std::uint64_t key1, std::uint64_t* out);
void philox_avx2(std::uint64_t path, std::uint64_t substream, std::uint64_t first_block, std::uint64_t key0,
                 std::uint64_t key1, std::uint64_t* out);
void philox_avx512(std::uint64_t path, std::uint64_t substream, std::uint64_t first_block, std::uint64_t key0,
                   std::uint64_t key1, std::uint64_t* out);
void jumps_scalar(const std::uint64_t* words, int n, const JumpLaw& law, JumpBatch& out);
void jumps_avx2(const std::uint64_t* words, int n, const JumpLaw& law, JumpBatch& out);
void jumps_avx512(const std::uint64_t* words, int n, const JumpLaw& law, JumpBatch& out);

}  // namespace janssen::mc::detail
