// Philox streams and gamma variates.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/special_functions/digamma.hpp>
#include <boost/math/special_functions/gamma.hpp>
#include <boost/math/special_functions/trigamma.hpp>

#include "janssen/mc/cvode.hpp"
#include "janssen/mc/estimators.hpp"
#include "janssen/mc/grid.hpp"
#include "janssen/mc/jump_series.hpp"
#include "janssen/mc/random.hpp"
#include "janssen/random_streams.hpp"

using namespace janssen;
using namespace janssen::mc;

TEST_CASE("streams: the same (seed, stream, path) gives the same words and any change gives others",
          "[janssen][montecarlo]") {
  RandomStream a(7, streams::kTestStreams, 3), b(7, streams::kTestStreams, 3);
  RandomStream c(8, streams::kTestStreams, 3), d(7, streams::kTestStreams, 4), e(7, streams::kTestStreams, 3, 1);
  for (int i = 0; i < 100; ++i) {
    const auto w = a.next_u64();
    CHECK(w == b.next_u64());
    CHECK(w != c.next_u64());
    CHECK(w != d.next_u64());
    CHECK(w != e.next_u64());
  }
  RandomStream u(1, streams::kTestStreams, 0);
  for (int i = 0; i < 100000; ++i) {
    const double x = u.uniform();
    REQUIRE(x > 0);
    REQUIRE(x < 1);
  }
}

namespace {
bool identical(const MonteCarloResult& a, const MonteCarloResult& b) {
  auto same = [](const std::vector<Estimate>& x, const std::vector<Estimate>& y) {
    if (x.size() != y.size()) return false;
    for (std::size_t i = 0; i < x.size(); ++i)
      if (x[i].value != y[i].value || x[i].se != y[i].se) return false;
    return true;
  };
  return a.paths == b.paths && same(a.mean, b.mean) && same(a.variance, b.variance) &&
         same(a.window_mean[0], b.window_mean[0]) && same(a.window_variance[0], b.window_variance[0]);
}
// The paper point (e = 1.21) and depths 1, 5 with the window h = 0.5.
const NoiseParameters kPaperPoint = NoiseParameters::from_kappa_lambda(0.297, 6.577162629757786);
MomentRequest depths_1_5_window() {
  MomentRequest req;
  req.depths = {1, 5};
  req.windows = {0.5};
  return req;
}
RunOptions chunked(std::uint64_t paths, std::uint64_t seed) {
  RunOptions o;
  o.max_paths = paths;
  o.chunk_paths = 256;
  o.seed = seed;
  return o;
}
}  // namespace

TEST_CASE("streams: 1-thread and 2-thread runs give bit-identical estimates for every solver",
          "[janssen][montecarlo]") {
  const auto& p = kPaperPoint;
  const MomentRequest req = depths_1_5_window();
  RunOptions one = chunked(20000, 11);
  RunOptions two = one;
  two.threads = 2;
  const auto obs = req.observation_depths();
  JumpSeriesSolver series(p, obs);
  CHECK(identical(run_monte_carlo(series, req, one), run_monte_carlo(series, req, two)));
  // Streaming estimators: chunk accumulators merged in path order.
  CHECK(identical(run_monte_carlo_streaming(series, req, one), run_monte_carlo_streaming(series, req, two)));
  CHECK(identical(run_control_variate(series, req, one), run_control_variate(series, req, two)));
  CHECK(identical(run_randomized_truncation(series, req, one), run_randomized_truncation(series, req, two)));
  GridSolver grid(p, obs, GridOptions{0.25});
  CHECK(identical(run_monte_carlo(grid, req, one), run_monte_carlo(grid, req, two)));
  CHECK(identical(run_richardson(grid, req, one), run_richardson(grid, req, two)));
  // CVODE: one SUNDIALS workspace per thread; a path's result must not depend on which one.
  CvodeOptions co;
  co.cell = 0.25;
  co.rtol = 1e-6;
  const CvodeSolver cvode(p, obs, co);
  RunOptions c1 = one, c2 = two;
  c1.max_paths = c2.max_paths = 600;
  c1.chunk_paths = c2.chunk_paths = 16;
  CHECK(identical(run_monte_carlo(cvode, req, c1), run_monte_carlo(cvode, req, c2)));
  MlmcOptions ml;
  ml.target_rmse = 5e-3;
  ml.pilot_paths = 500;
  one.max_paths = two.max_paths = 1000000;
  const auto m1 = run_mlmc(p, req, ml, one), m2 = run_mlmc(p, req, ml, two);
  CHECK(identical(m1, m2));
  CHECK(m1.level_paths == m2.level_paths);
}

namespace {
// An all-reduce (elementwise sum) among `ranks` threads that stand in for MPI processes.
class ThreadAllReduce {
 public:
  explicit ThreadAllReduce(int ranks) : ranks_(ranks) {}
  void sum(double* data, std::size_t n) {
    std::unique_lock<std::mutex> lock(mutex_);
    const std::uint64_t generation = generation_;
    if (arrived_ == 0) buffer_.assign(n, 0.0);
    for (std::size_t i = 0; i < n; ++i) buffer_[i] += data[i];
    if (++arrived_ == ranks_) {
      result_ = buffer_;
      arrived_ = 0;
      ++generation_;
      done_.notify_all();
    } else {
      done_.wait(lock, [&] { return generation_ != generation; });
    }
    std::copy(result_.begin(), result_.end(), data);
  }

 private:
  int ranks_, arrived_ = 0;
  std::uint64_t generation_ = 0;
  std::vector<double> buffer_, result_;
  std::mutex mutex_;
  std::condition_variable done_;
};

// run(options) on `ranks` cooperating threads; the result of each rank.
template <class Run>
std::vector<MonteCarloResult> on_ranks(int ranks, const RunOptions& base, Run run) {
  ThreadAllReduce reduce(ranks);
  std::vector<MonteCarloResult> out(static_cast<std::size_t>(ranks));
  std::vector<std::thread> workers;
  for (int r = 0; r < ranks; ++r)
    workers.emplace_back([&, r] {
      RunOptions o = base;
      o.rank = r;
      o.ranks = ranks;
      o.sum_across_ranks = [&reduce](double* d, std::size_t n) { reduce.sum(d, n); };
      out[static_cast<std::size_t>(r)] = run(o);
    });
  for (auto& w : workers) w.join();
  return out;
}

// A solver whose path `bad` throws (the others are zero).
class FailingSolver : public PathSolver {
 public:
  FailingSolver(std::vector<double> depths, std::uint64_t bad) : PathSolver("FailingSolver", std::move(depths)), bad_(bad) {}
  std::string name() const override { return "failing"; }
  void solve_path(PathWorkspace&, std::uint64_t, std::uint64_t path, double* out) const override {
    if (path == bad_) throw SolverError("path " + std::to_string(path) + " failed", "TEST_FLAG", 1.0);
    for (std::size_t j = 0; j < depths().size(); ++j) out[j] = static_cast<double>(path % 7) * depths()[j];
  }

 private:
  std::uint64_t bad_;
};
}  // namespace

TEST_CASE("ranks: 2 and 3 cooperating processes give estimates bit-identical to one process for every estimator",
          "[janssen][montecarlo]") {
  const auto& p = kPaperPoint;
  MomentRequest req = depths_1_5_window();
  req.covariance = true;
  const RunOptions one = chunked(12000, 5);  // 47 chunks: not a multiple of 2 or 3
  const auto obs = req.observation_depths();
  const JumpSeriesSolver series(p, obs);
  const GridSolver grid(p, obs, GridOptions{0.25});
  auto check_all = [&](const std::function<MonteCarloResult(const RunOptions&)>& run) {
    const MonteCarloResult ref = run(one);
    for (int ranks : {2, 3})
      for (const MonteCarloResult& r : on_ranks(ranks, one, run)) {
        CHECK(identical(ref, r));
        CHECK(r.covariance[0][1].value == ref.covariance[0][1].value);
        CHECK(r.message == ref.message);
      }
  };
  check_all([&](const RunOptions& o) { return run_monte_carlo(series, req, o); });
  check_all([&](const RunOptions& o) { return run_monte_carlo_streaming(series, req, o); });
  check_all([&](const RunOptions& o) { return run_control_variate(series, req, o); });
  check_all([&](const RunOptions& o) { return run_randomized_truncation(series, req, o); });
  check_all([&](const RunOptions& o) { return run_richardson(grid, req, o); });
  // A stopping rule: every rank must take the same decisions round after round.
  RunOptions target = one;
  target.max_paths = 1000000;
  target.target_se = 2e-3;
  target.target = TargetQuantity::variance;
  const MonteCarloResult ref = run_control_variate(series, req, target);
  REQUIRE(ref.reason == StopReason::target_reached);
  for (const MonteCarloResult& r : on_ranks(2, target, [&](const RunOptions& o) { return run_control_variate(series, req, o); }))
    CHECK(identical(ref, r));
  MomentRequest mreq = req;
  mreq.covariance = false;
  MlmcOptions ml;
  ml.target_rmse = 5e-3;
  ml.pilot_paths = 500;
  const MonteCarloResult m1 = run_mlmc(p, mreq, ml, target);
  for (const MonteCarloResult& r : on_ranks(2, target, [&](const RunOptions& o) { return run_mlmc(p, mreq, ml, o); })) {
    CHECK(identical(m1, r));
    CHECK(r.level_paths == m1.level_paths);
  }
}

TEST_CASE("ranks: a path that fails on one process makes every process throw, naming the failing one",
          "[janssen][montecarlo]") {
  MomentRequest req;
  req.depths = {1};
  RunOptions opt;
  opt.max_paths = 4096;
  opt.chunk_paths = 256;
  // Path 300 is in chunk 1 (process 1 of 2), path 700 in chunk 2 (process 0).
  for (const std::uint64_t bad : {300u, 700u}) {
    const FailingSolver solver({1.0}, bad);
    const int owner = static_cast<int>((bad / 256) % 2);
    ThreadAllReduce reduce(2);
    std::string what[2];
    bool solver_error[2] = {false, false};
    std::vector<std::thread> workers;
    for (int r = 0; r < 2; ++r)
      workers.emplace_back([&, r] {
        RunOptions o = opt;
        o.rank = r;
        o.ranks = 2;
        o.sum_across_ranks = [&reduce](double* d, std::size_t n) { reduce.sum(d, n); };
        try {
          run_monte_carlo_streaming(solver, req, o);
        } catch (const SolverError& e) {
          solver_error[r] = true;
          what[r] = e.what();
        } catch (const std::exception& e) {
          what[r] = e.what();
        }
      });
    for (auto& w : workers) w.join();
    CHECK(solver_error[owner]);
    CHECK(what[owner] == "path " + std::to_string(bad) + " failed");
    CHECK_FALSE(solver_error[1 - owner]);
    CHECK(what[1 - owner].find("failed on process " + std::to_string(owner) + " of 2") != std::string::npos);
  }
  RunOptions bad_rank = opt;
  bad_rank.ranks = 2;
  bad_rank.rank = 2;
  bad_rank.sum_across_ranks = [](double*, std::size_t) {};
  CHECK_THROWS_WITH(bad_rank.validate(), Catch::Contains("rank") && Catch::Contains("0..ranks - 1"));
  RunOptions no_reduce = opt;
  no_reduce.ranks = 2;
  CHECK_THROWS_WITH(no_reduce.validate(), Catch::Contains("sum_across_ranks"));
}

namespace {
// log of the p-quantile of Gamma(shape, 1). Boost's quantile where it is a normal double; below
// that the CDF is P(X <= x) = x^a / Gamma(a + 1) (1 + O(x)) to double precision, so
// log x_p = (log p + lgamma(a + 1)) / a.
double log_gamma_quantile(double a, double p) {
  const double x = boost::math::gamma_p_inv(a, p);
  if (x > 1e-280) return std::log(x);
  return (std::log(p) + std::lgamma(a + 1)) / a;
}
}  // namespace

TEST_CASE("gamma: variates pass a chi-square goodness-of-fit test against Boost's CDF for shapes 1e-6 to 100",
          "[janssen][montecarlo][statistical]") {
  // 64 equiprobable bins in log X (edges from the Boost quantile), 2e5 variates per shape;
  // reject at the chi-square(63) quantile 1 - 1e-6 (false-alarm rate 1e-6 per shape).
  constexpr int kBins = 64;
  constexpr int kN = 200000;
  const double limit = boost::math::quantile(boost::math::chi_squared(kBins - 1), 1 - 1e-6);
  for (double a : {1e-6, 1e-3, 0.05, 0.3, 0.999, 1.0, 2.5, 10.0, 100.0}) {
    std::vector<double> edges;
    for (int k = 1; k < kBins; ++k) edges.push_back(log_gamma_quantile(a, static_cast<double>(k) / kBins));
    GammaSampler g(a);
    RandomStream rng(2024, streams::kTestGamma, static_cast<std::uint64_t>(a * 1e6));
    std::vector<double> counts(kBins, 0);
    for (int i = 0; i < kN; ++i) {
      const double lx = g.sample_log(rng);
      REQUIRE(std::isfinite(lx));
      counts[std::upper_bound(edges.begin(), edges.end(), lx) - edges.begin()] += 1;
    }
    const double expected = static_cast<double>(kN) / kBins;
    double chi2 = 0;
    for (double c : counts) chi2 += (c - expected) * (c - expected) / expected;
    INFO("shape " << a << ": chi2 = " << chi2 << ", limit " << limit);
    CHECK(chi2 < limit);
  }
}

TEST_CASE("gamma: E log X equals digamma(shape) within 5 standard errors for shapes 1e-6 to 100",
          "[janssen][montecarlo][statistical]") {
  // Var log X = trigamma(shape); 5 SE is a two-sided false-alarm rate of 5.7e-7 per shape.
  constexpr int kN = 200000;
  for (double a : {1e-6, 1e-4, 0.01, 0.2, 1.0, 3.0, 30.0, 100.0}) {
    GammaSampler g(a);
    RandomStream rng(99, streams::kTestGamma, 1000 + static_cast<std::uint64_t>(a * 1e6));
    double s = 0;
    for (int i = 0; i < kN; ++i) s += g.sample_log(rng);
    const double m = s / kN, se = std::sqrt(boost::math::trigamma(a) / kN);
    INFO("shape " << a << ": mean log X " << m << ", digamma " << boost::math::digamma(a) << ", SE " << se);
    CHECK(std::abs(m - boost::math::digamma(a)) < 5 * se);
  }
}

TEST_CASE("gamma: a shape of 1e-300 gives finite log-variates and plain variates of exactly 0, never NaN",
          "[janssen][montecarlo]") {
  GammaSampler g(1e-300);
  RandomStream rng(5, streams::kTestGamma, 0);
  for (int i = 0; i < 1000; ++i) {
    const double lx = g.sample_log(rng);
    REQUIRE(std::isfinite(lx));
    REQUIRE(lx < 0);
    REQUIRE(g.sample(rng) >= 0);
  }
  CHECK_THROWS_AS(GammaSampler(0.0), std::invalid_argument);
  CHECK_THROWS_AS(GammaSampler(-1.0), std::invalid_argument);
  CHECK_THROWS_AS(GammaSampler(std::nan("")), std::invalid_argument);
}
