#pragma once
// Contact geometry of disks, ellipses and walls: overlap, unit normal, contact point.
// Pure functions of positions and shapes, usable and testable without a System.
//
// Ellipse i with semi-axes a >= b at angle theta has the shape matrix
//   A = R(theta) diag(a^2, b^2) R(theta)^T,  interior {p : (p - c)^T A^-1 (p - c) <= 1}.
// Perram-Wertheim (1985): for r = c_j - c_i and G(l) = (1 - l) A_i + l A_j,
//   f(l) = l (1 - l) r^T G(l)^-1 r,   F = max_{l in [0,1]} f(l),
// F < 1 iff the ellipses overlap. Moving j along r the ellipses touch at distance d / sqrt(F), so
// the linear overlap along the line of centres is eps = d (F^-1/2 - 1), d = |r|.
// With u = G^-1 r: f'(l) = (1 - l)^2 u^T A_i u - l^2 u^T A_j u, so f'(0) > 0 > f'(1) brackets the
// maximiser; contact point x_c = c_i + (1 - l) A_i u, normal n = u / |u| (from i toward j).
#include <cmath>

#include "janssen/md/walls.hpp"

namespace janssen::md {

struct ShapeMatrix {
  double xx = 0, xy = 0, yy = 0;  // symmetric 2x2 [m^2]
};

// A = R diag(a^2, b^2) R^T.
inline ShapeMatrix shape_matrix(double a, double b, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  const double a2 = a * a, b2 = b * b;
  return {a2 * c * c + b2 * s * s, (a2 - b2) * c * s, a2 * s * s + b2 * c * c};
}

// Result of one contact test. touching == false leaves the other fields unspecified except lambda.
struct ContactGeometry {
  bool touching = false;
  double overlap = 0;  // eps [m]
  double nx = 0, ny = 0;  // unit normal from i toward j (toward the wall)
  double cx = 0, cy = 0;  // contact point [m]
  double lambda = 0.5;    // Perram-Wertheim maximiser (0.5 for disks and walls)
};

// Disks of radii ri, rj: eps = ri + rj - d; contact point in the middle of the overlap,
// c_i + (ri - eps/2) n.
inline ContactGeometry disk_disk_contact(double xi, double yi, double ri, double xj, double yj, double rj) {
  ContactGeometry g;
  const double rx = xj - xi, ry = yj - yi;
  const double d2 = rx * rx + ry * ry, rs = ri + rj;
  if (d2 >= rs * rs || d2 == 0.0) return g;
  const double d = std::sqrt(d2), inv = 1.0 / d;
  g.touching = true;
  g.overlap = rs - d;
  g.nx = rx * inv;
  g.ny = ry * inv;
  const double arm = ri - 0.5 * g.overlap;
  g.cx = xi + arm * g.nx;
  g.cy = yi + arm * g.ny;
  return g;
}

// Perram-Wertheim maximiser of f(l) for r = c_j - c_i, started at lambda0 and safeguarded by
// bisection on the bracket [0, 1] (Newton steps leaving the current bracket are replaced by its
// midpoint). Stops when the Newton step |f'/f''| or the bracket is below tolerance, or after
// max_iterations.
struct PerramWertheim {
  double F = 0;        // max f (f at lambda)
  double lambda = 0.5; // argmax
  double lambda_next = 0.5;  // warm start for the next call (= lambda)
  double ux = 0, uy = 0;  // u = G(lambda)^-1 r
  int iterations = 0;
  bool separated_early = false;  // stopped at the first point because f(lambda0) >= 1 (so F >= 1)
};

inline double pw_f(double rx, double ry, const ShapeMatrix& A, const ShapeMatrix& B, double l, double& ux,
                   double& uy) {
  const double m = 1.0 - l;
  const double gxx = m * A.xx + l * B.xx, gxy = m * A.xy + l * B.xy, gyy = m * A.yy + l * B.yy;
  const double idet = 1.0 / (gxx * gyy - gxy * gxy);
  ux = (gyy * rx - gxy * ry) * idet;
  uy = (gxx * ry - gxy * rx) * idet;
  return l * m * (rx * ux + ry * uy);
}

// stop_if_separated: return after the first evaluation when f(lambda0) >= 1 (then F >= 1: no
// overlap), which makes the separation test of a warm-started pair cost one evaluation.
inline PerramWertheim perram_wertheim(double rx, double ry, const ShapeMatrix& A, const ShapeMatrix& B,
                                      double lambda0, int max_iterations, double tolerance,
                                      bool stop_if_separated = false) {
  double lo = 0.0, hi = 1.0;
  double l = (lambda0 > 0.0 && lambda0 < 1.0) ? lambda0 : 0.5;
  PerramWertheim out;
  for (int it = 1; it <= max_iterations; ++it) {
    out.iterations = it;
    const double m = 1.0 - l;
    const double gxx = m * A.xx + l * B.xx, gxy = m * A.xy + l * B.xy, gyy = m * A.yy + l * B.yy;
    const double idet = 1.0 / (gxx * gyy - gxy * gxy);
    const double ux = (gyy * rx - gxy * ry) * idet, uy = (gxx * ry - gxy * rx) * idet;
    const double Aux = A.xx * ux + A.xy * uy, Auy = A.xy * ux + A.yy * uy;
    const double Bux = B.xx * ux + B.xy * uy, Buy = B.xy * ux + B.yy * uy;
    const double uAu = ux * Aux + uy * Auy, uBu = ux * Bux + uy * Buy;
    const double g = m * m * uAu - l * l * uBu;  // f'(l)
    // f''(l) = -2 m uAu - 2 l uBu + 2 u'.w, u' = -G^-1 (B - A) u, w = m^2 A u - l^2 B u.
    const double dx = Bux - Aux, dy = Buy - Auy;
    const double upx = -(gyy * dx - gxy * dy) * idet, upy = -(gxx * dy - gxy * dx) * idet;
    const double wx = m * m * Aux - l * l * Bux, wy = m * m * Auy - l * l * Buy;
    const double gp = -2.0 * m * uAu - 2.0 * l * uBu + 2.0 * (upx * wx + upy * wy);
    out.lambda = l;
    out.lambda_next = l;
    out.F = l * m * (rx * ux + ry * uy);
    out.ux = ux;
    out.uy = uy;
    if (stop_if_separated && it == 1 && out.F >= 1.0) {
      out.separated_early = true;
      break;
    }
    // Converged: the Newton step delta = -f'/f'' is below tolerance. Finish on the quadratic model:
    // lambda + delta (error O(delta^2)), F = f + f' delta / 2 (error O(delta^3)), u + delta u'
    // (error O(delta^2)); so a warm-started pair costs one evaluation.
    if (gp < 0.0 && std::fabs(g) < tolerance * -gp) {
      const double delta = -g / gp;
      if (l + delta > 0.0 && l + delta < 1.0) {
        out.lambda = l + delta;
        out.F += 0.5 * g * delta;
        out.ux += delta * upx;
        out.uy += delta * upy;
      }
      out.lambda_next = out.lambda;
      break;
    }
    if (g > 0) lo = l; else hi = l;
    if (hi - lo < tolerance) break;
    double next = (gp < 0.0) ? l - g / gp : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);  // bisection safeguard
    l = next;
  }
  return out;
}

// Ellipse-ellipse contact. Cheap rejections first: bounding circles (d >= ai + aj), then
// f(lambda0) >= 1 (F >= f(l) for every l, so no overlap). g.lambda is the warm start for the
// next call (PerramWertheim::lambda_next). line_of_centres: the normal is r/d and
// the contact point is projected onto the line of centres (the normal force has no torque).
inline ContactGeometry ellipse_ellipse_contact(double xi, double yi, double ai, const ShapeMatrix& A, double xj,
                                               double yj, double aj, const ShapeMatrix& B, double lambda0,
                                               bool line_of_centres, int max_iterations, double tolerance) {
  ContactGeometry g;
  g.lambda = lambda0;
  const double rx = xj - xi, ry = yj - yi;
  const double d2 = rx * rx + ry * ry, rs = ai + aj;
  if (d2 >= rs * rs || d2 == 0.0) return g;
  const PerramWertheim pw = perram_wertheim(rx, ry, A, B, lambda0, max_iterations, tolerance, true);
  g.lambda = pw.lambda_next;
  if (!(pw.F < 1.0)) return g;
  const double d = std::sqrt(d2);
  g.touching = true;
  g.overlap = d * (1.0 / std::sqrt(pw.F) - 1.0);
  const double m = 1.0 - pw.lambda;
  const double px = m * (A.xx * pw.ux + A.xy * pw.uy), py = m * (A.xy * pw.ux + A.yy * pw.uy);
  if (line_of_centres) {
    g.nx = rx / d;
    g.ny = ry / d;
    const double s = px * g.nx + py * g.ny;
    g.cx = xi + s * g.nx;
    g.cy = yi + s * g.ny;
  } else {
    const double un = 1.0 / std::sqrt(pw.ux * pw.ux + pw.uy * pw.uy);
    g.nx = pw.ux * un;
    g.ny = pw.uy * un;
    g.cx = xi + px;
    g.cy = yi + py;
  }
  return g;
}

// Particle-wall contact, exact from the support function h(w) = sqrt(w^T A w) (disks: h = r):
// eps = h - (w . c - offset), w the wall normal into the domain; normal n = -w; contact point
// midway between the deepest point c - A w / h and the wall line.
inline ContactGeometry ellipse_wall_contact(double x, double y, const ShapeMatrix& A, const Wall& w) {
  ContactGeometry g;
  const double dist = w.nx * x + w.ny * y - w.offset;
  const double Awx = A.xx * w.nx + A.xy * w.ny, Awy = A.xy * w.nx + A.yy * w.ny;
  const double h = std::sqrt(w.nx * Awx + w.ny * Awy);
  if (dist >= h) return g;
  g.touching = true;
  g.overlap = h - dist;
  g.nx = -w.nx;
  g.ny = -w.ny;
  const double ih = 1.0 / h, half = 0.5 * g.overlap;
  g.cx = x - Awx * ih + half * w.nx;
  g.cy = y - Awy * ih + half * w.ny;
  return g;
}

inline ContactGeometry disk_wall_contact(double x, double y, double r, const Wall& w) {
  ContactGeometry g;
  const double dist = w.nx * x + w.ny * y - w.offset;
  if (dist >= r) return g;
  g.touching = true;
  g.overlap = r - dist;
  g.nx = -w.nx;
  g.ny = -w.ny;
  const double arm = r - 0.5 * g.overlap;
  g.cx = x - arm * w.nx;
  g.cy = y - arm * w.ny;
  return g;
}

}  // namespace janssen::md
