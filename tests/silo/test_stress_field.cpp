// Coarse-grained fields (janssen/silo/stress_field.hpp): kernels, exact line integrals, a uniformly
// stressed lattice, the momentum balance and the width integral in a settled pile, convergence.
#include <catch2/catch.hpp>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "janssen/silo/measure.hpp"
#include "janssen/silo/stress_field.hpp"
#include "md_test_piles.hpp"

using namespace janssen::silo;
using janssen::md::ShapeKind;
using janssen::md::System;

namespace {

CgOptions options(CgKernel k, double w, bool reflect = true) {
  CgOptions o;
  o.kernel = k;
  o.width = w;
  o.reflect = reflect;
  return o;
}

// Composite Simpson rule with n (even) intervals.
template <class F>
double simpson(F&& f, double a, double b, int n) {
  const double h = (b - a) / n;
  double s = f(a) + f(b);
  for (int k = 1; k < n; ++k) s += (k % 2 ? 4 : 2) * f(a + k * h);
  return s * h / 3;
}

// A square lattice of n x n disks of radius r (spacing 2r) centred at the origin, every
// horizontal contact carrying normal force Fh and tangential force Th, every vertical contact Fv
// and Tv (compressive). Its stress is uniform: sxx = Fh/(2r), syx = Th/(2r), syy = Fv/(2r), sxy = Tv/(2r).
PileSnapshot lattice(int n, double r, double Fh, double Th, double Fv, double Tv) {
  PileSnapshot s;
  const double L = n * r;
  s.x_left = -L - 10 * r, s.x_right = L + 10 * r, s.floor_y = -L - 10 * r;
  s.particle_mass = 0.01, s.gravity = 9.82, s.particle_area = M_PI * r * r, s.particle_extent = r;
  auto id = [n](int i, int j) { return std::size_t(j * n + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      s.centre.push_back({-L + r + 2 * r * i, -L + r + 2 * r * j});
      s.top.push_back(s.centre.back().y() + r);
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d p = s.centre[id(i, j)];
      if (i + 1 < n) s.pairs.push_back({id(i, j), id(i + 1, j), p + Eigen::Vector2d(r, 0), {-Fh, -Th}});
      if (j + 1 < n) s.pairs.push_back({id(i, j), id(i, j + 1), p + Eigen::Vector2d(0, r), {-Tv, -Fv}});
    }
  return s;
}

}  // namespace

TEST_CASE("stress field: both kernels have unit integral and exact line integrals and marginals", "[md]") {
  for (CgKernel k : {CgKernel::gaussian, CgKernel::lucy}) {
    const CgOptions o = options(k, 0.013);
    const double R = kernel_support(o), peak = kernel_value(o, {0, 0});
    // Unit mass: int 2 pi r phi(r) dr (Simpson, 2e5 intervals; the Gaussian jumps by 1.1% of the
    // peak at the cut, so the rule is good to about jump x h / R ~ 1e-7).
    const double mass = simpson([&](double r) { return 2 * M_PI * r * kernel_value(o, {r, 0}); }, 0, R * (1 - 1e-12), 200000);
    CHECK(mass == Approx(1).margin(1e-6));
    // Second moment per coordinate: w^2 for Lucy, w^2 (1 - 4.5 e^-4.5 / (1 - e^-4.5)) for the cut Gaussian.
    const double m2 = simpson([&](double r) { return M_PI * r * r * r * kernel_value(o, {r, 0}); }, 0, R * (1 - 1e-12), 200000);
    const double cut = 1 - 4.5 * std::exp(-4.5) / -std::expm1(-4.5);
    CHECK(m2 / (o.width * o.width) == Approx(k == CgKernel::lucy ? 1.0 : cut).epsilon(1e-6));
    // Line integrals of segments crossing the cut, against Simpson on 2e6 intervals.
    const Eigen::Vector2d segs[][2] = {{{0.004, -0.002}, {0.03, 0.011}},
                                       {{-0.01, 0.02}, {0.002, -0.05}},
                                       {{0.001, 0.0}, {-0.006, 0.001}},
                                       {{0.02, 0.038}, {0.0, -0.01}}};
    for (const auto& sg : segs) {
      const Eigen::Vector2d d = sg[0], b = sg[1];
      const double exact = kernel_line_integral(o, d, b);
      const double quad = simpson([&](double s) { return kernel_value(o, d - s * b); }, 0, 1, 2000000);
      CHECK(std::abs(exact - quad) < 1e-7 * peak);
    }
    for (double v : {0.0, 0.3 * R, 0.77 * R, 0.999 * R, 1.2 * R}) {
      const double quad = simpson([&](double u) { return kernel_value(o, {u, v}); }, -R, R, 2000000);
      CHECK(std::abs(kernel_marginal(o, v) - quad) < 1e-7 * peak * R);
    }
  }
}

TEST_CASE("stress field: a uniformly stressed lattice gives the exact stress in its interior", "[md]") {
  const double r = 0.01, Fh = 3.0, Th = 0.4, Fv = 5.0, Tv = 0.7;
  const PileSnapshot s = lattice(40, r, Fh, Th, Fv, Tv);
  const double a = 2 * r;  // lattice spacing
  Eigen::Matrix2d exact;
  exact << Fh, Tv, Th, Fv;
  exact /= 2 * r;
  const double rho = s.particle_mass / (a * a), scale = Fv / (2 * r);
  // Pointwise, w = a: the full Gaussian's lattice ripple is exp(-2 pi^2 w^2 / a^2) = 2.7e-9; the cut
  // at 3w leaves a ripple bounded by the tail mass e^-4.5 = 1.1e-2 (measured 3.3e-3); the Lucy
  // kernel's (from its r^3 term) is below 1e-3 (measured 3.4e-4). The average over one lattice cell
  // (32 x 32 nodes, trapezoid rule of a periodic function) is the exact stress up to the kernel's
  // Fourier weight at 32 reciprocal vectors: 1e-5 for Lucy; 2e-4 for the cut Gaussian, whose jump at
  // 3w makes its transform decay only as k^-3/2 (measured 2e-5 for the stress, 6.6e-5 for rho).
  const struct {
    CgKernel k;
    double tol, cell_tol;
  } cases[] = {{CgKernel::gaussian, 1e-2, 2e-4}, {CgKernel::lucy, 1e-3, 1e-5}};
  for (const auto& c : cases) {
    const CgOptions o = options(c.k, a, false);
    std::vector<Eigen::Vector2d> pts;
    for (int k = 0; k < 25; ++k) pts.push_back({-0.05 + 0.0041 * k, 0.031 - 0.0037 * k});
    const auto out = coarse_grain(s, o, pts);
    for (const auto& q : out) {
      CHECK((q.contact - exact).cwiseAbs().maxCoeff() < c.tol * scale);
      CHECK(q.kinetic.norm() == 0);
      CHECK(std::abs(q.density - rho) < c.tol * rho);
    }
    const CgGrid cell = coarse_grain_grid(s, o, 0.0, a / 32, 32, 0.0, a / 32, 32);
    Eigen::Matrix2d mean = Eigen::Matrix2d::Zero();
    double mrho = 0;
    for (const auto& q : cell.samples) mean += q.contact / 1024.0, mrho += q.density / 1024.0;
    CHECK((mean - exact).cwiseAbs().maxCoeff() < c.cell_tol * scale);
    CHECK(std::abs(mrho - rho) < c.cell_tol * rho);
  }
}

TEST_CASE("stress field: in the bulk of a settled pile div sigma = rho g", "[md][slow]") {
  const double r = 0.01, R = 0.1;
  const System sys = md_test::settled_pile(ShapeKind::disk, r, r, 200, R, 3u);
  const PileSnapshot s = make_snapshot(sys);
  const double g = s.gravity;
  for (CgKernel k : {CgKernel::gaussian, CgKernel::lucy}) {
    const CgOptions o = options(k, 2 * r);
    const double h = 1e-4 * o.width;
    // Bulk points: more than a support radius from the walls and the floor, 3 layers below the top.
    const double Rs = kernel_support(o);
    double worst = 0, rho_g = 0;
    for (double x : {-0.03, -0.011, 0.0, 0.017, 0.032})
      for (double y : {Rs + 0.003, Rs + 0.02, Rs + 0.041}) {
        const std::vector<Eigen::Vector2d> pts = {{x + h, y}, {x - h, y}, {x, y + h}, {x, y - h}, {x, y}};
        const auto q = coarse_grain(s, o, pts);
        const double div_x = (q[0].contact(0, 0) - q[1].contact(0, 0) + q[2].contact(0, 1) - q[3].contact(0, 1)) / (2 * h);
        const double div_y = (q[0].contact(1, 0) - q[1].contact(1, 0) + q[2].contact(1, 1) - q[3].contact(1, 1)) / (2 * h);
        const double rg = q[4].density * g;
        worst = std::max(worst, std::hypot(div_x - 0.0, div_y + rg) / rg);
        rho_g = std::max(rho_g, rg);
      }
    // Tolerance 2e-2 of rho g: the settled pile's residual forces (|F_i + m g| of a KE-settled
    // pile) smoothed by the kernel; the finite difference error (h = 1e-4 w) is far below.
    INFO("kernel " << int(k) << ": worst |div sigma - rho g_vec| / (rho g) = " << worst);
    CHECK(worst < 2e-2);
    CHECK(rho_g > 0);
  }
}

TEST_CASE("stress field: the width integral of syy is the cut stress smoothed by the vertical marginal", "[md][slow]") {
  const double r = 0.01, R = 0.1;
  const System sys = md_test::settled_pile(ShapeKind::disk, r, r, 200, R, 3u);
  const PileSnapshot s = make_snapshot(sys);
  for (CgKernel k : {CgKernel::gaussian, CgKernel::lucy}) {
    const CgOptions o = options(k, 1.5 * r);
    const double Rs = kernel_support(o);
    // Trapezoid rule across the width on 401 nodes: the reflected field is even about each wall,
    // so the end corrections vanish (Euler-Maclaurin).
    const std::size_t nx = 401;
    const double dx = 2 * R / double(nx - 1);
    for (double y : {0.004, 0.013, 0.05, 0.091, 0.137}) {
      const CgGrid grid = coarse_grain_grid(s, o, -R, dx, nx, y, 1.0, 1);
      double integral = 0;
      for (std::size_t j = 0; j < nx; ++j) integral += (j == 0 || j + 1 == nx ? 0.5 : 1.0) * grid.at(j, 0).contact(1, 1) * dx;
      // The cut force F(y') = 2R sigma_v(y') smoothed by the marginal, with the floor image
      // (reflect): int F(y') [phi_y(y - y') + phi_y(y + y' - 2 floor)] dy'; midpoint rule, 6000 cells.
      const int n = 6000;
      const double lo = std::max(s.floor_y, y - Rs), hi = y + Rs, hy = (hi - lo) / n;
      double smoothed = 0;
      for (int i = 0; i < n; ++i) {
        const double yp = lo + (i + 0.5) * hy;
        const double F = 2 * R * cut_vertical_stress(s, yp);
        smoothed += F * (kernel_marginal(o, y - yp) + kernel_marginal(o, y + yp - 2 * s.floor_y)) * hy;
      }
      INFO("kernel " << int(k) << " y = " << y << ": width integral " << integral << ", smoothed cut " << smoothed);
      // 1e-3 of the floor load: the midpoint rule over a piecewise constant F (jumps at branch ends).
      CHECK(std::abs(integral - smoothed) < 1e-3 * s.particle_mass * s.gravity * double(s.centre.size()));
    }
  }
}

TEST_CASE("stress field: the field converges as the grid refines and the width shrinks", "[md][slow]") {
  const double r = 0.01, R = 0.1;
  const System sys = md_test::settled_pile(ShapeKind::disk, r, r, 200, R, 3u);
  const PileSnapshot s = make_snapshot(sys);
  // Grid refinement: the grid samples the same continuous field, so the width integral by the
  // trapezoid rule converges (to the exact field's) as the spacing falls from w to w/8.
  const CgOptions o = options(CgKernel::lucy, 1.5 * r);
  std::vector<double> integrals;
  for (std::size_t nx : {14, 27, 53, 105, 209}) {
    const double dx = 2 * R / double(nx - 1);
    const CgGrid g = coarse_grain_grid(s, o, -R, dx, nx, 0.061, 1.0, 1);
    double I = 0;
    for (std::size_t j = 0; j < nx; ++j) I += (j == 0 || j + 1 == nx ? 0.5 : 1.0) * g.at(j, 0).contact(1, 1) * dx;
    integrals.push_back(I);
  }
  const double ref = integrals.back();
  for (std::size_t k = 1; k + 1 < integrals.size(); ++k)
    CHECK(std::abs(integrals[k] - ref) <= std::abs(integrals[k - 1] - ref) + 1e-12 * std::abs(ref));
  CHECK(std::abs(integrals[integrals.size() - 2] - ref) < 1e-3 * std::abs(ref));
  // Width to the particle scale: the slab average of syy over a slab of height 4 r across the
  // width converges to the Love-Weber-type cut mean (measure.cpp) as w shrinks, |error| falling.
  const double y_lo = 0.05, y_hi = 0.09;
  double cut_mean = 0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) cut_mean += cut_vertical_stress(s, y_lo + (i + 0.5) * (y_hi - y_lo) / n) / n;
  std::vector<double> err;
  for (double w : {2.0 * r, 1.0 * r, 0.5 * r, 0.25 * r}) {
    const CgOptions ow = options(CgKernel::gaussian, w);
    const std::size_t nx = 201, ny = 161;
    const CgGrid g = coarse_grain_grid(s, ow, -R, 2 * R / double(nx - 1), nx, y_lo, (y_hi - y_lo) / double(ny - 1), ny);
    double mean = 0, wsum = 0;
    for (std::size_t k = 0; k < ny; ++k)
      for (std::size_t j = 0; j < nx; ++j) {
        const double wt = (j == 0 || j + 1 == nx ? 0.5 : 1.0) * (k == 0 || k + 1 == ny ? 0.5 : 1.0);
        mean += wt * g.at(j, k).contact(1, 1);
        wsum += wt;
      }
    err.push_back(std::abs(mean / wsum - cut_mean) / cut_mean);
  }
  INFO("relative slab-mean errors for w = 2r, r, r/2, r/4: " << err[0] << " " << err[1] << " " << err[2] << " " << err[3]);
  CHECK(err[3] < err[0]);
  CHECK(err[3] < 0.02);
}

TEST_CASE("stress field: principal stresses and invalid input", "[md]") {
  Eigen::Matrix2d m;
  m << 3.0, 1.0, 1.0, 3.0;
  const PrincipalStresses p = principal_stresses(m);
  CHECK(p.major == Approx(4.0));
  CHECK(p.minor == Approx(2.0));
  CHECK(p.angle == Approx(M_PI / 4));
  m << 1.0, 0.0, 0.0, 5.0;
  CHECK(principal_stresses(m).angle == Approx(M_PI / 2));
  CgOptions o;
  o.width = -1;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("width") && Catch::Contains("-1"));
  const PileSnapshot s = lattice(4, 0.01, 1, 0, 1, 0);
  CgOptions ok = options(CgKernel::gaussian, 0.01);
  CHECK_THROWS_WITH(coarse_grain(s, ok, {{1e3, 0.0}}), Catch::Contains("inside the walls"));
  CHECK_THROWS_WITH(coarse_grain(s, ok, {{std::nan(""), 0.0}}), Catch::Contains("finite"));
}
