// Path solvers and estimators against closed forms. Statistical checks use k = 5 standard errors
// (two-sided false-alarm rate 5.7e-7 per comparison); seeds are fixed.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include <boost/math/quadrature/gauss_kronrod.hpp>

#include "janssen/mc/cvode.hpp"
#include "janssen/mc/estimators.hpp"
#include "janssen/mc/grid.hpp"
#include "janssen/mc/jump_series.hpp"
#include "janssen/random_streams.hpp"
#include "../janssen/reference_table.hpp"

using namespace janssen;
using namespace janssen::mc;

namespace {
constexpr double kK = 5;  // standard errors

// Rows of /work/shared/reference/ref_public.csv (mpmath, 1e-40): lambda, kappa, x, dx, h and
// E S(x), Var S(x), Cov[S(x), S(x+dx)], E M_h(x), Var M_h(x).
struct Row {
  double lambda, kappa, x, dx, h, mean, var, cov, ma_mean, ma_var;
};
const Row kRows[] = {
    {1.0, 1.0, 1.0, 1.0, 1.0, 7.21347520444481693502e-1, 4.45466542855368075049e-2, 2.22733271427684037524e-2,
     6.39326239777759153249e-1, 1.75435776649890323720e-1},
    {10.0, 0.3, 10.0, 0.1, 0.5, 3.29692466091313818310, 4.41873764460691653699e-1, 4.29418164490433906799e-1,
     9.46599573499244617558e-1, 5.25646986210906996817e-1},
    {6.577162629757786, 0.297, 5.0, 0.5, 0.5, 2.70915782819763828471, 3.01888173180469898682e-1,
     2.62911597818327624765e-1, 7.65596535702162350745e-1, 5.00567152362963674328e-1},
};

MomentRequest request_for(const Row& r) {
  MomentRequest q;
  q.depths = {r.x, r.x + r.dx};
  q.windows = {r.h};
  q.covariance = true;
  return q;
}

void check_against_row(const MonteCarloResult& m, const Row& r, double k = kK) {
  auto z = [](const Estimate& e, double exact) { return (e.value - exact) / e.se; };
  INFO(m.solver << " lambda " << r.lambda << " kappa " << r.kappa << " x " << r.x << ", " << m.paths << " paths");
  INFO("mean " << m.mean[0].value << " +- " << m.mean[0].se << " exact " << r.mean);
  CHECK(std::abs(z(m.mean[0], r.mean)) < k);
  INFO("var " << m.variance[0].value << " +- " << m.variance[0].se << " exact " << r.var);
  CHECK(std::abs(z(m.variance[0], r.var)) < k);
  INFO("cov " << m.covariance[0][1].value << " +- " << m.covariance[0][1].se << " exact " << r.cov);
  CHECK(std::abs(z(m.covariance[0][1], r.cov)) < k);
  const Estimate& wm = m.window_mean[0][0];
  const Estimate& wv = m.window_variance[0][0];
  INFO("ma_mean " << wm.value << " +- " << wm.se << " exact " << r.ma_mean);
  CHECK(std::abs(z(wm, r.ma_mean)) < k);
  INFO("ma_var " << wv.value << " +- " << wv.se << " exact " << r.ma_var);
  CHECK(std::abs(z(wv, r.ma_var)) < k);
}
}  // namespace

namespace {
// A run of `paths` paths on 2 threads (RunOptions' defaults otherwise: seed 1, no target).
RunOptions two_threads(std::uint64_t paths, std::uint64_t seed = 1) {
  RunOptions o;
  o.max_paths = paths;
  o.threads = 2;
  o.seed = seed;
  return o;
}
}  // namespace

TEST_CASE("series: subordinator moment helpers reproduce the 40-digit mean and variance to 1e-13",
          "[janssen][montecarlo]") {
  for (const Row& r : kRows) {
    const auto p = NoiseParameters::from_kappa_lambda(r.kappa, r.lambda);
    CHECK(std::abs(subordinator_mean(p.P1(), r.x) / r.mean - 1) < 1e-13);
    CHECK(std::abs(subordinator_variance(p.P1(), p.P2(), p.D(), r.x) / r.var - 1) < 1e-13);
  }
}

// The variance for P1 x < 1 is a sum of nonnegative terms (no m2 - m1^2 cancellation, which lost
// all digits at small D x); the D-form above has at most a few ulps of rounding.
TEST_CASE("series: the subordinator variance is within 8 eps of the 40-digit tables at every point",
          "[janssen][montecarlo]") {
  for (const char* file : {"ref_public.csv", "ref_branches.csv", "ref_random.csv"}) {
    janssen_test::ErrorStats small_x, large_x;  // P1 x < 1 (moment chain), >= 1 (D-form)
    for (const auto& r : janssen_test::read_table(file)) {
      const auto p = NoiseParameters::from_kappa_lambda(r.at("kappa"), r.at("lambda"));
      if (p.deterministic()) continue;
      const double x = r.at("x");
      (p.P1() * x < 1 ? small_x : large_x)
          .add(subordinator_variance(p.P1(), p.P2(), p.D(), x), r.at("var"), janssen_test::describe(r));
    }
    INFO(small_x.summary(std::string(file) + " P1 x < 1"));
    INFO(large_x.summary(std::string(file) + " P1 x >= 1"));
    CHECK(small_x.count > 0);
    CHECK(small_x.peak <= 8);
    CHECK(large_x.peak <= 8);
  }
}

TEST_CASE("series: the chosen truncation keeps the exact bias of mean and variance within the tolerance",
          "[janssen][montecarlo]") {
  const auto p = NoiseParameters::from_kappa_lambda(0.297, 6.577162629757786);
  for (double tol : {1e-2, 1e-4, 1e-6}) {
    JumpSeriesOptions o;
    o.bias_tolerance = tol;
    JumpSeriesSolver s(p, {0.1, 1, 10, 20}, o);
    for (double x : {0.1, 1.0, 10.0, 20.0}) {
      const double m = subordinator_mean(p.P1(), x), v = subordinator_variance(p.P1(), p.P2(), p.D(), x);
      CHECK(std::abs(s.simulated_mean(x) / m - 1) <= tol);
      CHECK(std::abs(s.simulated_variance(x) / v - 1) <= tol);
    }
  }
  // Without compensation the mean bias is first order in r, so more jumps are needed.
  JumpSeriesOptions plain;
  plain.drift_compensation = false;
  CHECK(JumpSeriesSolver(p, {10}, plain).jump_rate() > JumpSeriesSolver(p, {10}).jump_rate());
}

TEST_CASE("series: mean, variance, covariance and window moments match the 40-digit closed forms",
          "[janssen][montecarlo][statistical]") {
  const RunOptions o = two_threads(100000, 20261213);
  for (const Row& r : kRows) {
    const auto p = NoiseParameters::from_kappa_lambda(r.kappa, r.lambda);
    const MomentRequest q = request_for(r);
    JumpSeriesSolver s(p, q.observation_depths());
    check_against_row(run_monte_carlo(s, q, o), r);
  }
}

TEST_CASE("estimators: streaming plain Monte Carlo gives the stored-sample estimates and SEs to 1e-10",
          "[janssen][montecarlo]") {
  const Row& r = kRows[2];
  const auto p = NoiseParameters::from_kappa_lambda(r.kappa, r.lambda);
  const MomentRequest q = request_for(r);
  const JumpSeriesSolver s(p, q.observation_depths());
  const RunOptions o = two_threads(30000);
  const MonteCarloResult a = run_monte_carlo(s, q, o), b = run_monte_carlo_streaming(s, q, o);
  REQUIRE(a.paths == b.paths);
  auto close = [](const Estimate& x, const Estimate& y) {
    INFO(x.value << " +- " << x.se << " against " << y.value << " +- " << y.se);
    CHECK(std::abs(x.value - y.value) <= 1e-10 * std::abs(x.value));
    CHECK(std::abs(x.se - y.se) <= 1e-6 * x.se);  // delta-method SE: same influence, 1/N vs 1/(N-1) terms
  };
  for (std::size_t j = 0; j < 2; ++j) {
    close(a.mean[j], b.mean[j]);
    close(a.variance[j], b.variance[j]);
    close(a.window_mean[0][j], b.window_mean[0][j]);
    close(a.window_variance[0][j], b.window_variance[0][j]);
  }
  close(a.covariance[0][1], b.covariance[0][1]);
}

TEST_CASE("series: the control-variate path is the plain path, and its control has the coarser truncation's moments",
          "[janssen][montecarlo][statistical]") {
  const Row& r = kRows[2];
  const auto p = NoiseParameters::from_kappa_lambda(r.kappa, r.lambda);
  const MomentRequest q = request_for(r);
  const JumpSeriesSolver s(p, q.observation_depths());
  const std::size_t n = s.depths().size();
  std::vector<double> plain(n), out(n), control(n);
  PathWorkspace ws;
  double sum = 0, sum2 = 0;
  const int paths = 20000;
  for (int i = 0; i < paths; ++i) {
    s.solve_path(ws, 5, i, plain.data());
    s.solve_path_control(5, i, out.data(), control.data());
    REQUIRE(out == plain);
    sum += control[0];
    sum2 += control[0] * control[0];
  }
  // The control process alone: its sample mean against control_mean within 5 SE.
  const double m = sum / paths, se = std::sqrt((sum2 / paths - m * m) / (paths - 1));
  INFO("control mean " << m << " +- " << se << " exact " << s.control_mean(s.depths()[0]));
  CHECK(std::abs(m - s.control_mean(s.depths()[0])) < kK * se);
  CHECK(s.control_mean(r.x) != s.simulated_mean(r.x));
}

TEST_CASE("series: the control-variate estimator matches the closed forms within 5 SE with a smaller SE than plain",
          "[janssen][montecarlo][statistical]") {
  const RunOptions o = two_threads(50000, 20261213);
  for (const Row& r : kRows) {
    const auto p = NoiseParameters::from_kappa_lambda(r.kappa, r.lambda);
    const MomentRequest q = request_for(r);
    const JumpSeriesSolver s(p, q.observation_depths());  // bias tolerance 1e-4, far below the SEs
    const MonteCarloResult cv = run_control_variate(s, q, o);
    check_against_row(cv, r);
    const MonteCarloResult plain = run_monte_carlo(s, q, o);
    INFO("SE of the variance: control variate " << cv.variance[0].se << ", plain " << plain.variance[0].se);
    CHECK(cv.variance[0].se < plain.variance[0].se);
    CHECK(cv.mean[0].se < plain.mean[0].se);
  }
}

TEST_CASE("series: randomized truncation is unbiased where the coarse truncation it starts from is not",
          "[janssen][montecarlo][statistical]") {
  const RunOptions o = two_threads(100000, 20261214);
  const Row& r = kRows[2];
  const auto p = NoiseParameters::from_kappa_lambda(r.kappa, r.lambda);
  const MomentRequest q = request_for(r);
  JumpSeriesOptions so;
  so.bias_tolerance = 5e-2;  // level 0 alone: relative bias up to 5 %
  const JumpSeriesSolver s(p, q.observation_depths(), so);
  const MonteCarloResult rg = run_randomized_truncation(s, q, o);
  check_against_row(rg, r);
  // The level-0 truncation's exact bias is more than 5 SE of the randomized estimate.
  const double bias_mean = std::abs(s.simulated_mean(r.x) - r.mean), bias_var = std::abs(s.simulated_variance(r.x) - r.var);
  INFO("level-0 bias: mean " << bias_mean << " (SE " << rg.mean[0].se << "), var " << bias_var << " (SE "
                             << rg.variance[0].se << ")");
  CHECK((bias_mean > kK * rg.mean[0].se || bias_var > kK * rg.variance[0].se));
  // Level draw: P(N >= k) = q^k.
  CHECK(s.level_probability(3) == 0.125);
}

TEST_CASE("grid: the Monte Carlo mean matches the scheme's exact expectation beta(d) E S(x)",
          "[janssen][montecarlo][statistical]") {
  // At d = 1 the first-order bias is visible: beta - 1 = -3.2e-3 at the paper point.
  const Row& r = kRows[2];
  const auto p = NoiseParameters::from_kappa_lambda(r.kappa, r.lambda);
  const double d = 1.0, beta = GridSolver::mean_bias_factor(p, d);
  MomentRequest q;
  q.depths = {5};
  GridSolver g(p, {5}, GridOptions{d});
  const RunOptions o = two_threads(200000);
  const auto m = run_monte_carlo(g, q, o);
  INFO("mean " << m.mean[0].value << " +- " << m.mean[0].se << ", beta E S " << beta * r.mean);
  CHECK(std::abs(m.mean[0].value - beta * r.mean) < kK * m.mean[0].se);
}

TEST_CASE("grid: beta(d) - 1 approaches its first-order coefficient times d", "[janssen][montecarlo]") {
  for (double lambda : {0.01, 1.0, 6.577162629757786, 1e4}) {
    const auto p = NoiseParameters::from_kappa_lambda(0.297, lambda);
    const double c = GridSolver::mean_bias_coefficient(p);
    // (beta(d) - 1)/d - c = O(d): the error at d/10 is about a tenth of that at d (allowing 0.2),
    // plus the rounding of beta - 1, about 8 eps / d.
    const double e1 = (GridSolver::mean_bias_factor(p, 1e-1) - 1) / 1e-1 - c;
    const double e2 = (GridSolver::mean_bias_factor(p, 1e-2) - 1) / 1e-2 - c;
    INFO("lambda " << lambda << " c " << c << " e1 " << e1 << " e2 " << e2);
    CHECK(std::abs(e2) <= 0.2 * std::abs(e1) + 8 * 2.2e-16 / 1e-2);
  }
  const auto paper = NoiseParameters::from_kappa_lambda(0.297, 6.577162629757786);
  CHECK(GridSolver::mean_bias_coefficient(paper) == Approx(-3.3e-3).epsilon(0.05));
}

TEST_CASE("grid: Richardson extrapolation removes the first-order bias that plain d = 1 cells show",
          "[janssen][montecarlo][statistical]") {
  const Row& r = kRows[1];  // lambda = 10, kappa = 0.3, x = 10
  const auto p = NoiseParameters::from_kappa_lambda(r.kappa, r.lambda);
  const MomentRequest q = request_for(r);
  const RunOptions o = two_threads(100000);
  GridSolver g(p, q.observation_depths(), GridOptions{0.5});
  const auto rich = run_richardson(g, q, o);
  check_against_row(rich, r);
  // The extrapolated mean's remaining bias is O(d^2): far below the first-order bias of d = 0.5.
  const double first_order = std::abs(GridSolver::mean_bias_factor(p, 0.5) - 1) * r.mean;
  INFO("first-order bias at d = 0.5: " << first_order << ", Richardson error " << std::abs(rich.mean[0].value - r.mean));
  CHECK(std::abs(rich.mean[0].value - r.mean) < kK * rich.mean[0].se);
}

TEST_CASE("mlmc: adaptive levels reach the target RMSE and the estimates agree with the closed forms",
          "[janssen][montecarlo][statistical]") {
  const Row& r = kRows[2];
  const auto p = NoiseParameters::from_kappa_lambda(r.kappa, r.lambda);
  MomentRequest q = request_for(r);
  MlmcOptions ml;
  ml.target_rmse = 4e-3;
  ml.target = TargetQuantity::variance;
  const RunOptions o = two_threads(5000000);
  const auto m = run_mlmc(p, q, ml, o);
  INFO(m.message);
  CHECK(m.reason == StopReason::target_reached);
  CHECK(m.level_paths.size() >= 3);
  // RMSE = sqrt(SE^2 + bias^2) <= target; compare with 5 x (SE + bias estimate).
  INFO("var " << m.variance[0].value << " +- " << m.variance[0].se << " bias " << m.bias_estimate);
  CHECK(m.variance[1].se <= ml.target_rmse);
  CHECK(std::abs(m.variance[0].value - r.var) < kK * (m.variance[0].se + m.bias_estimate));
  CHECK(std::abs(m.mean[0].value - r.mean) < kK * (m.mean[0].se + m.bias_estimate));
}

TEST_CASE("cvode: with the default right-hand side it reproduces the exact cell update path by path",
          "[janssen][montecarlo]") {
  const auto p = NoiseParameters::from_kappa_lambda(0.297, 6.577162629757786);
  const std::vector<double> depths = {0.5, 2, 5};
  CvodeOptions co;
  co.cell = 0.25;
  co.stream_id = streams::kGrid;  // same increments as the grid solver
  co.rtol = 1e-9;
  co.atol = 1e-14;
  CvodeSolver cv(p, depths, co);
  GridSolver grid(p, depths, GridOptions{0.25});
  auto ws = cv.make_workspace();
  PathWorkspace plain;
  double a[3], b[3];
  double worst = 0;
  for (std::uint64_t path = 0; path < 200; ++path) {
    cv.solve_path(*ws, 3, path, a);
    grid.solve_path(plain, 3, path, b);
    for (int j = 0; j < 3; ++j) worst = std::max(worst, std::abs(a[j] - b[j]) / b[j]);
  }
  INFO("worst relative difference " << worst);
  CHECK(worst < 1e-6);  // about 1000 rtol after 20 cells
}

TEST_CASE("cvode: a depth-dependent kappa(x) reproduces the deterministic solution by quadrature",
          "[janssen][montecarlo]") {
  // lambda = inf: G(x) = kappa(x) = k0 (1 + b x), S(x) = int_0^x exp(-int_u^x kappa) du.
  const double k0 = 0.3, b = 0.2;
  const auto p = NoiseParameters::from_kappa_lambda(k0, std::numeric_limits<double>::infinity());
  CvodeOptions co;
  co.cell = 0.5;
  co.rtol = 1e-10;
  co.atol = 1e-14;
  co.kappa_profile = [&](double x) { return k0 * (1 + b * x); };
  const std::vector<double> depths = {1, 4, 10};
  CvodeSolver cv(p, depths, co);
  auto ws = cv.make_workspace();
  double out[3];
  cv.solve_path(*ws, 1, 0, out);
  for (int j = 0; j < 3; ++j) {
    const double x = depths[j];
    auto f = [&](double u) { return std::exp(-(k0 * (x - u) + 0.5 * k0 * b * (x * x - u * u))); };
    const double exact = boost::math::quadrature::gauss_kronrod<double, 61>::integrate(f, 0.0, x, 10, 1e-14);
    INFO("x " << x << " cvode " << out[j] << " exact " << exact);
    CHECK(std::abs(out[j] / exact - 1) < 1e-7);
  }
}

TEST_CASE("cvode: kappa(x) = 2 kappa through the profile gives the moments of noise (2 kappa, lambda / 2)",
          "[janssen][montecarlo][statistical]") {
  // 2 Gamma_{a, lambda} is a gamma subordinator with shape rate a and rate lambda / 2, i.e.
  // kappa' = 2 kappa, lambda' = lambda / 2; the piecewise-constant field is the grid scheme, whose
  // mean is beta(d) E S exactly.
  const auto base = NoiseParameters::from_kappa_lambda(0.3, 10.0);
  const auto doubled = NoiseParameters::from_kappa_lambda(0.6, 5.0);
  CvodeOptions co;
  co.cell = 0.25;
  co.rtol = 1e-6;
  co.atol = 1e-10;
  co.kappa_profile = [](double) { return 0.6; };
  CvodeSolver cv(base, {2.0}, co);
  MomentRequest q;
  q.depths = {2.0};
  const RunOptions o = two_threads(3000);
  const auto m = run_monte_carlo(cv, q, o);
  const double exact_mean = GridSolver::mean_bias_factor(doubled, 0.25) * subordinator_mean(doubled.P1(), 2.0);
  const double exact_var = subordinator_variance(doubled.P1(), doubled.P2(), doubled.D(), 2.0);
  INFO("mean " << m.mean[0].value << " +- " << m.mean[0].se << " exact " << exact_mean);
  CHECK(std::abs(m.mean[0].value - exact_mean) < kK * m.mean[0].se);
  // The variance of the d = 0.25 scheme differs from the exact one by O(d); allow 2% of it.
  INFO("var " << m.variance[0].value << " +- " << m.variance[0].se << " exact " << exact_var);
  CHECK(std::abs(m.variance[0].value - exact_var) < kK * m.variance[0].se + 0.02 * exact_var);
}

TEST_CASE("cvode: a SUNDIALS failure throws SolverError with the flag name and the depth",
          "[janssen][montecarlo]") {
  const auto p = NoiseParameters::from_kappa_lambda(0.3, 10.0);
  CvodeOptions co;
  co.max_steps = 1;  // too little work allowed for the first cell
  co.cell = 1.0;
  CvodeSolver cv(p, {3.0}, co);
  auto ws = cv.make_workspace();
  double out[1];
  try {
    cv.solve_path(*ws, 1, 0, out);
    FAIL("no exception");
  } catch (const SolverError& e) {
    CHECK(e.flag_name() == "CV_TOO_MUCH_WORK");
    CHECK(e.depth() >= 0);
    CHECK(e.depth() < 1.0);
    CHECK(std::string(e.what()).find("CV_TOO_MUCH_WORK") != std::string::npos);
  }
  co.max_steps = 50000;
  co.kappa_profile = [](double x) { return x < 2 ? 0.3 : -1.0; };
  CvodeSolver bad(p, {3.0}, co);
  auto ws2 = bad.make_workspace();
  try {
    bad.solve_path(*ws2, 1, 0, out);
    FAIL("no exception");
  } catch (const SolverError& e) {
    CHECK(e.flag_name() == "kappa_profile");
    CHECK(e.depth() >= 2.0);
  }
  // The one numerical-error type of janssen::core catches it too, with the same flag.
  try {
    bad.solve_path(*ws2, 1, 0, out);
    FAIL("no exception");
  } catch (const janssen::NumericalError& e) {
    CHECK(e.flag() == "kappa_profile");
  }
}

namespace {
// Test solver: S = U(0,1) at every depth (quantiles known: q_p = p).
class UniformSolver : public PathSolver {
 public:
  UniformSolver() : PathSolver("UniformSolver", {1.0}) {}
  std::string name() const override { return "uniform"; }
  void solve_path(PathWorkspace&, std::uint64_t seed, std::uint64_t path, double* out) const override {
    RandomStream r(seed, streams::kTestStreams, path);
    out[0] = r.uniform();
  }
};
}  // namespace

TEST_CASE("estimators: quantile intervals cover the true quantiles and raw moments match theirs",
          "[janssen][montecarlo][statistical]") {
  UniformSolver s;
  MomentRequest q;
  q.depths = {1.0};
  q.quantile_levels = {0.01, 0.25, 0.5, 0.9};
  q.confidence = 1 - 1e-6;  // non-coverage 1e-6 per level
  q.max_raw_moment = 3;
  RunOptions o;
  o.max_paths = 50000;
  const auto m = run_monte_carlo(s, q, o);
  for (const auto& e : m.quantiles[0]) {
    INFO("p " << e.level << " [" << e.lower << ", " << e.upper << "]");
    CHECK(e.lower <= e.level);
    CHECK(e.level <= e.upper);
    CHECK(e.lower <= e.value);
    CHECK(e.value <= e.upper);
  }
  for (int n = 1; n <= 3; ++n) {
    const Estimate& e = m.raw_moments[static_cast<std::size_t>(n - 1)][0];
    CHECK(std::abs(e.value - 1.0 / (n + 1)) < kK * e.se);
  }
  // Variance of U(0,1) is 1/12 and its SE is sqrt((1/80 - 1/144) / N).
  CHECK(m.variance[0].se == Approx(std::sqrt((1.0 / 80 - 1.0 / 144) / 50000)).epsilon(0.02));
}

TEST_CASE("estimators: the stopping rule reports a reached target or a spent budget", "[janssen][montecarlo]") {
  UniformSolver s;
  MomentRequest q;
  q.depths = {1.0};
  RunOptions o;
  o.max_paths = 1000000;
  o.target_se = 1e-3;  // SE of the mean = 0.2887 / sqrt(N): N ~ 83000
  const auto m = run_monte_carlo(s, q, o);
  CHECK(m.reason == StopReason::target_reached);
  CHECK(m.mean[0].se <= 1e-3);
  CHECK(m.paths < 120000);  // rounds aimed at N (se / target)^2, not doubling
  o.max_paths = 5000;
  const auto b = run_monte_carlo(s, q, o);
  CHECK(b.reason == StopReason::budget_exhausted);
  CHECK(b.paths == 5000);
  CHECK(b.message.find("exhausted") != std::string::npos);
}

TEST_CASE("estimators and solvers: bad options throw invalid_argument or domain_error naming the field",
          "[janssen][montecarlo]") {
  const auto p = NoiseParameters::from_kappa_lambda(0.3, 10.0);
  auto message_of = [](auto&& f) {
    try {
      f();
    } catch (const std::logic_error& e) {  // std::invalid_argument or std::domain_error
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  CHECK(message_of([&] { GridSolver(p, {1.0}, GridOptions{-1.0}); }).find("cell") != std::string::npos);
  CHECK(message_of([&] { GridSolver(p, {-1.0}); }).find("depths") != std::string::npos);
  CHECK(message_of([&] { JumpSeriesOptions o; o.bias_tolerance = 2; JumpSeriesSolver(p, {1.0}, o); })
            .find("bias_tolerance") != std::string::npos);
  CHECK(message_of([&] { CvodeOptions o; o.rtol = 1; CvodeSolver(p, {1.0}, o); }).find("rtol") != std::string::npos);
  GridSolver g(p, {1.0});
  MomentRequest q;
  q.depths = {2.0};  // not observed by the solver
  CHECK(message_of([&] { run_monte_carlo(g, q, RunOptions{}); }).find("depth") != std::string::npos);
  q.depths = {1.0};
  RunOptions bad;
  bad.threads = 0;
  CHECK(message_of([&] { run_monte_carlo(g, q, bad); }).find("threads") != std::string::npos);
  MlmcOptions ml;
  ml.min_levels = 1;
  CHECK(message_of([&] { run_mlmc(p, q, ml, RunOptions{}); }).find("min_levels") != std::string::npos);
  CHECK(message_of([&] { JumpSeriesOptions o; o.control_fraction = 1; JumpSeriesSolver(p, {1.0}, o); })
            .find("control_fraction") != std::string::npos);
  CHECK(message_of([&] { JumpSeriesOptions o; o.level_survival = 0.2; JumpSeriesSolver(p, {1.0}, o); })
            .find("level_survival") != std::string::npos);
  const JumpSeriesSolver series(p, {1.0});
  MomentRequest qq = q;
  qq.quantile_levels = {0.5};
  CHECK(message_of([&] { run_control_variate(series, qq, RunOptions{}); }).find("quantile") != std::string::npos);
  qq.quantile_levels.clear();
  qq.max_raw_moment = 2;
  CHECK(message_of([&] { run_randomized_truncation(series, qq, RunOptions{}); }).find("max_raw_moment") !=
        std::string::npos);
}

TEST_CASE("grid: graded surface cells are about g x long, bisections halve every cell and keep the depths",
          "[janssen][montecarlo]") {
  const auto p = NoiseParameters::from_kappa_lambda(0.297, 6.577162629757786);
  GridOptions go;
  go.cell = 0.1;
  go.surface_grading = 0.05;
  const GridSolver g(p, {0.1, 0.3, 5}, go);
  const std::vector<double>& b = g.boundaries();
  for (std::size_t k = 1; k + 1 < b.size(); ++k) {
    const double L = b[k + 1] - b[k];
    REQUIRE(L > 0);
    REQUIRE(L <= std::max(0.05 * b[k + 1], 1e-5) * (1 + 1e-12) + 1e-15);
    REQUIRE(L <= 0.1 * (1 + 1e-12));
  }
  go.bisections = 2;
  const GridSolver g4(p, {0.1, 0.3, 5}, go);
  CHECK(g4.boundaries().size() - 1 == 4 * (b.size() - 1));
  for (std::size_t j = 0; j < 3; ++j) {
    const int c = g.depth_cells()[j], c4 = g4.depth_cells()[j];
    CHECK(g4.boundaries()[static_cast<std::size_t>(c4) + 1] == b[static_cast<std::size_t>(c) + 1]);
  }
}
