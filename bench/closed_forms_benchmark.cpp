// Nanoseconds per evaluation of the closed forms (janssen/moments.hpp), per evaluation branch.
// Each benchmark cycles through 1024 points drawn log-uniformly over lambda in [1e-3, 1e7],
// kappa in [0.05, 5], with x (and h) placed in the branch named by the benchmark:
//   large_x: P1 x in [2, 50] (closed D-form), small_x: P1 x in [1e-6, 2) (chain series).
// Run: build/bench/closed_forms_benchmark --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "janssen/moments.hpp"

namespace {

using janssen::NoiseParameters;

struct Point {
  NoiseParameters p;
  double x, y, h;
};

enum class Range { kSmall, kLarge, kAny };

// t = P1 x (or P1 h) in the range: small [1e-6, 2), large [2, 50], any: x log-uniform in [1e-6, 1e3].
double place(std::mt19937_64& rng, const NoiseParameters& p, Range r) {
  std::uniform_real_distribution<double> u(0, 1);
  switch (r) {
    case Range::kSmall:
      return 1e-6 * std::pow(2e6, u(rng)) / p.P1() * 0.999;
    case Range::kLarge:
      return (2 + 48 * u(rng)) / p.P1();
    default:
      return 1e-6 * std::pow(1e9, u(rng));
  }
}

std::vector<Point> points(Range xr, Range hr) {
  std::mt19937_64 rng(20260913);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Point> pts;
  while (pts.size() < 1024) {
    const auto p = NoiseParameters::from_kappa_lambda(0.05 * std::pow(100.0, u(rng)), 1e-3 * std::pow(1e10, u(rng)));
    const double x = place(rng, p, xr), h = place(rng, p, hr);
    pts.push_back({p, x, x + 1e-6 * std::pow(1e8, u(rng)), h});
  }
  return pts;
}

template <class F>
void run(benchmark::State& state, const std::vector<Point>& pts, F f) {
  std::size_t i = 0;
  for (auto _ : state) {
    const Point& pt = pts[i++ & 1023];
    benchmark::DoNotOptimize(f(pt));
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_mean(benchmark::State& s) {
  static const auto pts = points(Range::kAny, Range::kAny);
  run(s, pts, [](const Point& q) { return janssen::mean(q.p, q.x); });
}
void BM_variance_large_x(benchmark::State& s) {
  static const auto pts = points(Range::kLarge, Range::kAny);
  run(s, pts, [](const Point& q) { return janssen::variance(q.p, q.x); });
}
void BM_variance_small_x(benchmark::State& s) {
  static const auto pts = points(Range::kSmall, Range::kAny);
  run(s, pts, [](const Point& q) { return janssen::variance(q.p, q.x); });
}
void BM_covariance(benchmark::State& s) {
  static const auto pts = points(Range::kAny, Range::kAny);
  run(s, pts, [](const Point& q) { return janssen::covariance(q.p, q.x, q.y); });
}
void BM_window_mean(benchmark::State& s) {
  static const auto pts = points(Range::kAny, Range::kAny);
  run(s, pts, [](const Point& q) { return janssen::window_mean(q.p, q.x, q.h); });
}
// Window variance: P1 h >= 2 uses V(x + h) and V(x); P1 h < 2 the chain over the window,
// started from the closed state at x (large_x) or from the chain state at x (small_x).
void BM_window_variance_large_x_large_h(benchmark::State& s) {
  static const auto pts = points(Range::kLarge, Range::kLarge);
  run(s, pts, [](const Point& q) { return janssen::window_variance(q.p, q.x, q.h); });
}
void BM_window_variance_large_x_small_h(benchmark::State& s) {
  static const auto pts = points(Range::kLarge, Range::kSmall);
  run(s, pts, [](const Point& q) { return janssen::window_variance(q.p, q.x, q.h); });
}
void BM_window_variance_small_x_small_h(benchmark::State& s) {
  static const auto pts = points(Range::kSmall, Range::kSmall);
  run(s, pts, [](const Point& q) { return janssen::window_variance(q.p, q.x, q.h); });
}
void BM_window_variance_small_x_large_h(benchmark::State& s) {
  static const auto pts = points(Range::kSmall, Range::kLarge);
  run(s, pts, [](const Point& q) { return janssen::window_variance(q.p, q.x, q.h); });
}
// Raw moments: forward chain (Phi(1) x < 3) or E S(inf)^n - R_n by scaling and squaring.
void BM_raw_moment(benchmark::State& s) {
  static const auto pts = points(Range::kAny, Range::kAny);
  const int n = static_cast<int>(s.range(0));
  run(s, pts, [n](const Point& q) { return janssen::raw_moment(q.p, q.x, n); });
}

}  // namespace

BENCHMARK(BM_mean);
BENCHMARK(BM_variance_large_x);
BENCHMARK(BM_variance_small_x);
BENCHMARK(BM_covariance);
BENCHMARK(BM_window_mean);
BENCHMARK(BM_window_variance_large_x_large_h);
BENCHMARK(BM_window_variance_large_x_small_h);
BENCHMARK(BM_window_variance_small_x_small_h);
BENCHMARK(BM_window_variance_small_x_large_h);
BENCHMARK(BM_raw_moment)->Arg(2)->Arg(4)->Arg(8);

BENCHMARK_MAIN();
