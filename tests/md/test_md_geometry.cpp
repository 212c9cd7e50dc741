// Contact geometry: Perram-Wertheim ellipse overlap against an independent polygon oracle,
// analytic configurations, ellipse-wall overlap, maximiser safeguards.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "janssen/md/contact_geometry.hpp"
#include "janssen/md/particles.hpp"
#include "md_test_util.hpp"

using namespace janssen::md;

namespace {

struct P {
  double x, y;
};

// Polygon with vertices on the ellipse (inscribed), or scaled by 1/cos(pi/N) about the centre
// (circumscribed: the affine image of the circle's circumscribed regular polygon), counter-clockwise.
std::vector<P> ellipse_polygon(double a, double b, double angle, int N, bool outer) {
  std::vector<P> v(N);
  const double s = outer ? 1.0 / std::cos(M_PI / N) : 1.0, c = std::cos(angle), sn = std::sin(angle);
  for (int k = 0; k < N; ++k) {
    const double t = 2 * M_PI * k / N, ex = s * a * std::cos(t), ey = s * b * std::sin(t);
    v[k] = {c * ex - sn * ey, sn * ex + c * ey};
  }
  return v;
}

// Minkowski sum of two convex counter-clockwise polygons (edge merge by angle).
std::vector<P> minkowski(const std::vector<P>& A, const std::vector<P>& B) {
  auto lowest = [](const std::vector<P>& v) {
    std::size_t m = 0;
    for (std::size_t k = 1; k < v.size(); ++k)
      if (v[k].y < v[m].y || (v[k].y == v[m].y && v[k].x < v[m].x)) m = k;
    return m;
  };
  const std::size_t ia = lowest(A), ib = lowest(B), na = A.size(), nb = B.size();
  std::vector<P> out;
  std::size_t i = 0, j = 0;
  while (i < na || j < nb) {
    const P& pa = A[(ia + i) % na];
    const P& pb = B[(ib + j) % nb];
    out.push_back({pa.x + pb.x, pa.y + pb.y});
    const P& qa = A[(ia + i + 1) % na];
    const P& qb = B[(ib + j + 1) % nb];
    const double eax = qa.x - pa.x, eay = qa.y - pa.y, ebx = qb.x - pb.x, eby = qb.y - pb.y;
    const double cr = eax * eby - eay * ebx;
    if (j >= nb || (i < na && cr > 0)) ++i;
    else if (i >= na || cr < 0) ++j;
    else { ++i; ++j; }
  }
  return out;
}

// Distance from the origin (inside) to the boundary of a convex polygon along the unit vector u.
double radial(const std::vector<P>& M, double ux, double uy) {
  double best = 1e300;
  for (std::size_t k = 0; k < M.size(); ++k) {
    const P& p = M[k];
    const P& q = M[(k + 1) % M.size()];
    const double ex = q.x - p.x, ey = q.y - p.y;
    const double den = ux * ey - uy * ex;
    if (std::fabs(den) < 1e-300) continue;
    const double t = (p.x * ey - p.y * ex) / den;       // ray parameter
    const double s = (p.x * uy - p.y * ux) / den;       // edge parameter
    if (t > 0 && s >= -1e-12 && s <= 1 + 1e-12) best = std::min(best, t);
  }
  return best;
}

const double aspects[] = {1.00, 1.04, 1.21, 2.25, 3.00, 4.00};

}  // namespace

TEST_CASE("md geometry: Perram-Wertheim overlap lies inside the 4096-gon oracle bracket at all six aspect ratios",
          "[md]") {
  // Oracle: K_i and K_j + t u touch when t u is on the boundary of K_i + (-K_j); with inscribed and
  // circumscribed polygons the touching distance t* is bracketed, so eps = t* - d is too.
  const int N = 4096;
  md_test::Uniform u(20261213u, 0x4D440010u);
  int tested = 0;
  for (double e : aspects) {
    const auto [a, b] = semi_axes_for_aspect(e);
    for (int trial = 0; trial < 12; ++trial) {
      const double ti = u.in(0, 2 * M_PI), tj = u.in(0, 2 * M_PI), dir = u.in(0, 2 * M_PI);
      const double ux = std::cos(dir), uy = std::sin(dir);
      const auto in = minkowski(ellipse_polygon(a, b, ti, N, false), ellipse_polygon(a, b, tj + M_PI, N, false));
      const auto out = minkowski(ellipse_polygon(a, b, ti, N, true), ellipse_polygon(a, b, tj + M_PI, N, true));
      const double t_lo = radial(in, ux, uy), t_hi = radial(out, ux, uy);
      REQUIRE(t_lo <= t_hi);
      const double d = t_lo * u.in(0.90, 0.999);  // overlapping by 0.1 % to 10 % of the touching distance
      const ShapeMatrix A = shape_matrix(a, b, ti), B = shape_matrix(a, b, tj);
      const ContactGeometry g =
          ellipse_ellipse_contact(0.0, 0.0, a, A, d * ux, d * uy, a, B, 0.5, false, 60, 1e-13);
      REQUIRE(g.touching);
      INFO("e = " << e << " trial " << trial << " eps = " << g.overlap << " bracket [" << t_lo - d << ", "
                  << t_hi - d << "]");
      const double slack = 1e-13;  // round-off in metres
      CHECK(g.overlap >= t_lo - d - slack);
      CHECK(g.overlap <= t_hi - d + slack);
      // The bracket itself is tight: width < 2e-8 m for N = 4096.
      CHECK(t_hi - t_lo < 2e-8);
      // Normal and contact point: unit normal pointing from i toward j.
      CHECK(std::hypot(g.nx, g.ny) == Approx(1.0).epsilon(1e-14));
      CHECK(g.nx * ux + g.ny * uy > 0);
      ++tested;
    }
  }
  CHECK(tested == 72);
}

TEST_CASE("md geometry: separated ellipses are reported apart at all six aspect ratios", "[md]") {
  const int N = 2048;
  md_test::Uniform u(20261214u, 0x4D440011u);
  for (double e : aspects) {
    const auto [a, b] = semi_axes_for_aspect(e);
    for (int trial = 0; trial < 8; ++trial) {
      const double ti = u.in(0, 2 * M_PI), tj = u.in(0, 2 * M_PI), dir = u.in(0, 2 * M_PI);
      const double ux = std::cos(dir), uy = std::sin(dir);
      const auto out = minkowski(ellipse_polygon(a, b, ti, N, true), ellipse_polygon(a, b, tj + M_PI, N, true));
      const double d = radial(out, ux, uy) * 1.001;
      const ContactGeometry g = ellipse_ellipse_contact(0, 0, a, shape_matrix(a, b, ti), d * ux, d * uy, a,
                                                        shape_matrix(a, b, tj), 0.5, false, 60, 1e-13);
      CHECK_FALSE(g.touching);
    }
  }
}

TEST_CASE("md geometry: parallel ellipses side by side overlap by 2a - d along the major and 2b - d along the minor axis",
          "[md]") {
  for (double e : aspects) {
    const auto [a, b] = semi_axes_for_aspect(e);
    const ShapeMatrix A = shape_matrix(a, b, 0.0);
    const double da = 2 * a - 1e-4, db = 2 * b - 2e-4;
    const ContactGeometry ga = ellipse_ellipse_contact(0, 0, a, A, da, 0, a, A, 0.5, false, 60, 1e-13);
    REQUIRE(ga.touching);
    CHECK(ga.overlap == Approx(1e-4).epsilon(1e-9));
    CHECK(ga.nx == Approx(1.0).epsilon(1e-14));
    CHECK(std::fabs(ga.ny) < 1e-14);
    CHECK(ga.cx == Approx(da / 2).epsilon(1e-12));
    CHECK(ga.lambda == Approx(0.5).epsilon(1e-12));
    const ContactGeometry gb = ellipse_ellipse_contact(0, 0, a, A, 0, db, a, A, 0.5, false, 60, 1e-13);
    REQUIRE(gb.touching);
    CHECK(gb.overlap == Approx(2e-4).epsilon(1e-9));
    CHECK(gb.ny == Approx(1.0).epsilon(1e-14));
    CHECK(gb.cy == Approx(db / 2).epsilon(1e-12));
  }
}

TEST_CASE("md geometry: in the T configuration the overlap is a + b - d with the normal along the stem", "[md]") {
  for (double e : {1.21, 2.25, 3.00, 4.00}) {
    const auto [a, b] = semi_axes_for_aspect(e);
    const ShapeMatrix flat = shape_matrix(a, b, 0.0), upright = shape_matrix(a, b, M_PI / 2);
    const double d = a + b - 3e-4;
    // upright ellipse above a flat one
    const ContactGeometry g = ellipse_ellipse_contact(0, 0, a, flat, 0, d, a, upright, 0.5, false, 60, 1e-13);
    REQUIRE(g.touching);
    CHECK(g.overlap == Approx(3e-4).epsilon(1e-9));
    CHECK(g.ny == Approx(1.0).epsilon(1e-14));
    CHECK(std::fabs(g.cx) < 1e-15);
    CHECK(g.cy > d - a);
    CHECK(g.cy < b);
    // upright ellipse beside a flat one: the flat one's tip touches the upright one's side
    const ContactGeometry h = ellipse_ellipse_contact(0, 0, a, flat, d, 0, a, upright, 0.5, false, 60, 1e-13);
    REQUIRE(h.touching);
    CHECK(h.overlap == Approx(3e-4).epsilon(1e-9));
    CHECK(h.nx == Approx(1.0).epsilon(1e-14));
  }
}

TEST_CASE("md geometry: disks through the ellipse code agree with the circle test", "[md]") {
  const double r = 0.01;
  const ShapeMatrix A = shape_matrix(r, r, 0.3);
  const ContactGeometry ge = ellipse_ellipse_contact(0.1, 0.2, r, A, 0.1 + 0.012, 0.2 + 0.011, r, A, 0.5, false, 60,
                                                     1e-13);
  const ContactGeometry gd = disk_disk_contact(0.1, 0.2, r, 0.1 + 0.012, 0.2 + 0.011, r);
  REQUIRE(ge.touching);
  REQUIRE(gd.touching);
  CHECK(ge.overlap == Approx(gd.overlap).epsilon(1e-12));
  CHECK(ge.nx == Approx(gd.nx).epsilon(1e-12));
  CHECK(ge.cx == Approx(gd.cx).epsilon(1e-12));
  CHECK(ge.cy == Approx(gd.cy).epsilon(1e-12));
}

TEST_CASE("md geometry: the maximiser reaches the same lambda from any start and warm starts take fewer steps",
          "[md]") {
  const auto [a, b] = semi_axes_for_aspect(4.0);
  const ShapeMatrix A = shape_matrix(a, b, 0.2), B = shape_matrix(a, b, 1.4);
  const double rx = 0.016, ry = 0.009;
  const PerramWertheim cold = perram_wertheim(rx, ry, A, B, 0.5, 60, 1e-13);
  for (double l0 : {1e-12, 0.01, 0.3, 0.7, 0.99, 1.0 - 1e-12}) {
    const PerramWertheim pw = perram_wertheim(rx, ry, A, B, l0, 60, 1e-13);
    CHECK(pw.lambda == Approx(cold.lambda).margin(1e-10));
    CHECK(pw.F == Approx(cold.F).epsilon(1e-14));
    CHECK(pw.iterations < 60);
  }
  // A slightly moved pair started from the old maximiser.
  const PerramWertheim warm = perram_wertheim(rx + 1e-6, ry, A, B, cold.lambda, 60, 1e-13);
  const PerramWertheim cold2 = perram_wertheim(rx + 1e-6, ry, A, B, 0.5, 60, 1e-13);
  CHECK(warm.lambda == Approx(cold2.lambda).margin(1e-10));
  CHECK(warm.iterations <= cold2.iterations);
  // f'(lambda) = 0 at the maximiser: f is below F on a fine grid.
  for (int k = 1; k < 1000; ++k) {
    double ux, uy;
    CHECK(pw_f(rx, ry, A, B, k / 1000.0, ux, uy) <= cold.F * (1 + 1e-15));
  }
}

TEST_CASE("md geometry: ellipse-wall overlap from the support function matches the 4096-gon bracket", "[md]") {
  md_test::Uniform u(20261215u, 0x4D440012u);
  const int N = 4096;
  for (double e : aspects) {
    const auto axes = semi_axes_for_aspect(e);
    const double a = axes.first, b = axes.second;  // not a structured binding: C++17 lambdas cannot capture one (clang)
    for (int trial = 0; trial < 6; ++trial) {
      const double th = u.in(0, 2 * M_PI), wa = u.in(0, 2 * M_PI);
      const Wall w{std::cos(wa), std::sin(wa), u.in(-0.1, 0.1)};
      const double x = u.in(-0.1, 0.1), y = u.in(-0.1, 0.1);
      auto lowest = [&](bool outer) {
        double m = 1e300;
        for (const P& p : ellipse_polygon(a, b, th, N, outer)) m = std::min(m, w.nx * (x + p.x) + w.ny * (y + p.y));
        return m;
      };
      // place the centre so that the inscribed polygon dips 1e-4 m below the wall line
      const double shift = lowest(false) - w.offset + 1e-4;
      const double xs = x - shift * w.nx, ys = y - shift * w.ny;
      const Wall ws = w;
      const ContactGeometry g = ellipse_wall_contact(xs, ys, shape_matrix(a, b, th), ws);
      REQUIRE(g.touching);
      const double pen_in = 1e-4, pen_out = pen_in + (lowest(false) - lowest(true));
      CHECK(g.overlap >= pen_in - 1e-15);
      CHECK(g.overlap <= pen_out + 1e-15);
      CHECK(g.nx == Approx(-w.nx).margin(1e-15));
      // contact point half the overlap inside the wall line
      CHECK(w.nx * g.cx + w.ny * g.cy - w.offset == Approx(-0.5 * g.overlap).margin(1e-15));
    }
  }
}

TEST_CASE("md geometry: the shape-matrix sine and cosine are within 2 ulp of 1 of std::sin and std::cos", "[md]") {
  md_test::Uniform u(20261216u, 0x4D440013u);
  const double tol = 2 * 2.220446049250313e-16;  // 2 ulp of 1, absolute
  double worst = 0;
  for (int k = 0; k < 200000; ++k) {
    // |x| up to 1e6 (the polynomial path) and beyond (std::sin/std::cos), plus multiples of pi/4
    const double scale = (k % 4 == 0) ? 1.0 : (k % 4 == 1) ? 100.0 : (k % 4 == 2) ? 1e6 : 1e7;
    const double x = (k % 97 == 0) ? (k / 97 - 1000) * M_PI / 4 : scale * u.in(-1.0, 1.0);
    double s, c;
    detail::sin_cos(x, s, c);
    worst = std::max({worst, std::fabs(s - std::sin(x)), std::fabs(c - std::cos(x))});
  }
  CHECK(worst <= tol);
  // and the shape matrix equals R diag(a^2, b^2) R^T formed with std::cos/std::sin to 4 ulp of a^2
  const auto [a, b] = semi_axes_for_aspect(4.0);
  for (int k = 0; k < 1000; ++k) {
    const double t = u.in(-50.0, 50.0), c = std::cos(t), s = std::sin(t);
    const ShapeMatrix A = shape_matrix(a, b, t);
    const double e = 4 * 2.220446049250313e-16 * a * a;
    CHECK(std::fabs(A.xx - (a * a * c * c + b * b * s * s)) <= e);
    CHECK(std::fabs(A.xy - (a * a - b * b) * c * s) <= e);
    CHECK(std::fabs(A.yy - (a * a * s * s + b * b * c * c)) <= e);
  }
}

TEST_CASE("md geometry: the batched sine and cosine give the bits of sin_cos in every lane", "[md]") {
  // Quadrants of both signs, multiples of pi/4 (the rounding of k), |x| near 1e6, and batches with
  // one lane at or beyond 1e6 or NaN (the whole batch then goes through sin_cos).
  md_test::Uniform u(20261222u, 0x4D440015u);
  constexpr int B = 8;
  int batches = 0, lanes_differ = 0;
  for (int k = 0; k < 20000; ++k) {
    double x[B], s[B], c[B];
    for (int l = 0; l < B; ++l) {
      const int kind = (k + l) % 5;
      x[l] = kind == 0   ? u.in(-7.0, 7.0)
             : kind == 1 ? u.in(-2000.0, 2000.0)
             : kind == 2 ? std::round(u.in(-4000.0, 4000.0)) * M_PI / 4
             : kind == 3 ? u.in(-999999.0, 999999.0)
                         : std::nextafter(std::round(u.in(-20.0, 20.0)) * M_PI / 2, u.in(-1.0, 1.0) > 0 ? 10.0 : -10.0);
    }
    if (k % 100 == 0) x[k % B] = (k % 300 == 0) ? std::nan("") : (k % 200 == 0 ? 1e6 : -3e7);
    detail::sin_cos_batch<B>(x, s, c);
    for (int l = 0; l < B; ++l) {
      double s1, c1;
      detail::sin_cos(x[l], s1, c1);
      const std::vector<double> got{s[l], c[l]}, want{s1, c1};
      if (!md_test::same_bits(got, want)) ++lanes_differ;
    }
    ++batches;
  }
  CHECK(batches == 20000);
  CHECK(lanes_differ == 0);
}

TEST_CASE("md geometry: the division-free separation test is f(lambda) >= 1 and never rejects an overlapping pair",
          "[md]") {
  md_test::Uniform u(20261217u, 0x4D440014u);
  int rejected = 0, compared = 0;
  for (double e : aspects) {
    const auto [a, b] = semi_axes_for_aspect(e);
    for (int trial = 0; trial < 200; ++trial) {
      const ShapeMatrix A = shape_matrix(a, b, u.in(0, M_PI)), B = shape_matrix(a, b, u.in(0, M_PI));
      const double dir = u.in(0, 2 * M_PI), d = u.in(0.5 * b, 2 * a);
      const double rx = d * std::cos(dir), ry = d * std::sin(dir);
      const PerramWertheim full = perram_wertheim(rx, ry, A, B, 0.5, 60, 1e-13);
      for (int k = 1; k < 50; ++k) {
        const double l = k / 50.0;
        double ux, uy;
        const double f = pw_f(rx, ry, A, B, l, ux, uy);
        const bool sep = pw_separated(pw_matrix(rx, ry, A, B, l), l);
        if (std::fabs(f - 1.0) > 1e-12) {  // away from touching the two forms agree exactly
          CHECK(sep == (f >= 1.0));
          ++compared;
        }
        if (full.F < 1.0 - 1e-12) CHECK_FALSE(sep);  // overlapping: f(l) <= F < 1 for every l
        rejected += sep;
      }
    }
  }
  CHECK(compared > 50000);
  CHECK(rejected > 1000);  // the sample holds separated pairs too
}

TEST_CASE("md geometry: the ellipse-wall bound on the reach leaves every contact unchanged", "[md]") {
  md_test::Uniform u(20261218u, 0x4D440015u);
  for (double e : aspects) {
    const auto [a, b] = semi_axes_for_aspect(e);
    for (int trial = 0; trial < 500; ++trial) {
      const ShapeMatrix A = shape_matrix(a, b, u.in(0, M_PI));
      const double wa = u.in(0, 2 * M_PI);
      const Wall w{std::cos(wa), std::sin(wa), 0.0};
      const double x = u.in(-2 * a, 2 * a), y = u.in(-2 * a, 2 * a);
      const ContactGeometry g0 = ellipse_wall_contact(x, y, A, w), g1 = ellipse_wall_contact(x, y, A, w, a);
      REQUIRE(g0.touching == g1.touching);
      if (g0.touching) {
        CHECK(g0.overlap == g1.overlap);
        CHECK(g0.cx == g1.cx);
        CHECK(g0.cy == g1.cy);
      }
    }
  }
}
