#include "janssen/mc/random.hpp"

#include <algorithm>
#include <cmath>

#include "janssen/check.hpp"
#include "simd_kernels.hpp"

namespace janssen::mc {

RandomStream::RandomStream(std::uint64_t seed, std::uint64_t stream_id, std::uint64_t path_index,
                           std::uint64_t substream)
    : key_{seed, stream_id}, path_(path_index), substream_(substream) {}

static_assert(4 * detail::kPhiloxBlocks == 64, "RandomStream::kBuffer: the words of one Philox kernel call");

void RandomStream::refill() {
  detail::simd_kernels().philox(path_, substream_, block_, key_[0], key_[1], buffer_.data());
  block_ += detail::kPhiloxBlocks;
  used_ = 0;
}

void RandomStream::fill_u64(std::uint64_t* out, std::size_t n) {
  while (n > 0) {
    if (used_ == kBuffer) refill();
    const std::size_t m = std::min(n, static_cast<std::size_t>(kBuffer - used_));
    std::copy_n(buffer_.begin() + used_, m, out);
    used_ += static_cast<int>(m);
    out += m;
    n -= m;
  }
}

double RandomStream::exponential() { return -std::log(uniform()); }

double RandomStream::normal() {
  if (has_spare_normal_) {
    has_spare_normal_ = false;
    return spare_normal_;
  }
  double u, v, s;
  do {
    u = 2 * uniform() - 1;
    v = 2 * uniform() - 1;
    s = u * u + v * v;
  } while (s >= 1 || s == 0);
  const double f = std::sqrt(-2 * std::log(s) / s);
  spare_normal_ = v * f;
  has_spare_normal_ = true;
  return u * f;
}

GammaSampler::GammaSampler(double shape) : shape_(shape) {
  check::positive("janssen::mc::GammaSampler", "shape", shape);
  small_ = shape < 1;
  d_ = (small_ ? shape + 1 : shape) - 1.0 / 3.0;
  c_ = 1 / std::sqrt(9 * d_);
}

double GammaSampler::sample_log(RandomStream& rng) const {
  // Marsaglia-Tsang: v = (1 + c z)^3, accept d v when log U < z^2/2 + d - d v + d log v.
  double log_y;
  for (;;) {
    const double z = rng.normal();
    const double t = 1 + c_ * z;
    if (t <= 0) continue;
    const double v = t * t * t;
    const double u = rng.uniform();
    const double z2 = z * z;
    if (u < 1 - 0.0331 * z2 * z2) {  // squeeze
      log_y = std::log(d_ * v);
      break;
    }
    const double log_v = std::log(v);
    if (std::log(u) < 0.5 * z2 + d_ * (1 - v + log_v)) {
      log_y = std::log(d_) + log_v;
      break;
    }
  }
  if (!small_) return log_y;
  return log_y + std::log(rng.uniform()) / shape_;
}

double GammaSampler::sample(RandomStream& rng) const { return std::exp(sample_log(rng)); }

}  // namespace janssen::mc
