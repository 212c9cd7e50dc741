#pragma once
// Counter-based random numbers (Random123 Philox4x64-10) and gamma variates.
//
// A RandomStream is keyed by (seed, stream id) and its counter holds (path index, substream,
// block number): the numbers drawn for one path depend on nothing else, so results do not depend
// on threads or scheduling. Each Philox block gives four 64-bit words; sixteen blocks at a time are
// buffered here (computed by the CPU's SIMD kernel, the same words on every CPU) and refilled by a
// non-inline call, so the public header does not need Random123.
#include <array>
#include <cstddef>
#include <cstdint>

namespace janssen::mc {

class RandomStream {
 public:
  RandomStream(std::uint64_t seed, std::uint64_t stream_id, std::uint64_t path_index,
               std::uint64_t substream = 0);

  // Uniform 64-bit word.
  std::uint64_t next_u64() {
    if (used_ == kBuffer) refill();
    return buffer_[used_++];
  }
  // The next n words, the same as n calls of next_u64 (whole Philox blocks straight into out).
  void fill_u64(std::uint64_t* out, std::size_t n);
  // Uniform on the open interval (0, 1): (k + 1/2) 2^-53, k uniform in 0..2^53-1.
  double uniform() { return (static_cast<double>(next_u64() >> 11) + 0.5) * 0x1.0p-53; }
  // Exp(1) = -log U, always finite and > 0.
  double exponential();
  // Standard normal (Marsaglia polar method).
  double normal();

  std::uint64_t blocks_drawn() const { return block_; }  // Philox blocks computed so far

 private:
  static constexpr int kBuffer = 64;  // words: 16 blocks
  void refill();
  std::array<std::uint64_t, 2> key_;
  std::uint64_t path_, substream_, block_ = 0;
  std::array<std::uint64_t, kBuffer> buffer_;  // valid from used_ on
  int used_ = kBuffer;
  bool has_spare_normal_ = false;
  double spare_normal_ = 0;
};

// Gamma(shape, 1) variates by Marsaglia and Tsang (2000) for shape >= 1; for shape < 1 the
// boost X = Y U^{1/shape}, Y ~ Gamma(shape + 1), is carried in log space:
// log X = log Y + log(U) / shape, so shapes down to 1e-300 never underflow to log X = -inf.
// Constants are precomputed per shape; shape finite and > 0 (std::invalid_argument otherwise).
class GammaSampler {
 public:
  explicit GammaSampler(double shape);
  double shape() const { return shape_; }
  // log X, X ~ Gamma(shape, 1).
  double sample_log(RandomStream& rng) const;
  // X ~ Gamma(shape, 1); may be exactly 0 when log X < -745 (tiny shapes).
  double sample(RandomStream& rng) const;

 private:
  double shape_, d_, c_;
  bool small_;
};

}  // namespace janssen::mc
