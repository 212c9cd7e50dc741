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
#include <cstdint>
#include <cstring>

#include "janssen/md/walls.hpp"

namespace janssen::md {

struct ShapeMatrix {
  double xx = 0, xy = 0, yy = 0;  // symmetric 2x2 [m^2]
};

namespace detail {

// The Taylor polynomials of sin r (to r^17) and cos r (to r^18), r2 = r r, |r| <= pi/4 (sin_cos's core).
inline void sin_cos_polynomials(double r, double r2, double& sr, double& cr) {
  sr =
      r + r * r2 *
              (-1.6666666666666666667e-1 +
               r2 * (8.3333333333333333333e-3 +
                     r2 * (-1.9841269841269841270e-4 +
                           r2 * (2.7557319223985890653e-6 +
                                 r2 * (-2.5052108385441718775e-8 +
                                       r2 * (1.6059043836821614599e-10 +
                                             r2 * (-7.6471637318198164759e-13 + r2 * 2.8114572543455207632e-15)))))));
  cr =
      1.0 + r2 * (-0.5 +
                  r2 * (4.1666666666666666667e-2 +
                        r2 * (-1.3888888888888888889e-3 +
                              r2 * (2.4801587301587301587e-5 +
                                    r2 * (-2.7557319223985890653e-7 +
                                          r2 * (2.0876756987868098979e-9 +
                                                r2 * (-1.1470745597729724714e-11 +
                                                      r2 * (4.7794773323873852974e-14 +
                                                            r2 * -1.5619206968586226462e-16))))))));
}

// sin x and cos x to about 1 ulp, without branches for |x| < 1e6 (std::sin, std::cos beyond).
// x = k pi/2 + r, k = round(2x/pi), |r| <= pi/4, with pi/2 = p1 + p2 + p3 (p1, p2 of 33 bits, so
// k p1 and k p2 are exact for |k| < 2^20); Taylor polynomials of sin r to r^17 and cos r to r^18
// (truncation < 1e-19 on |r| <= pi/4); the quadrant k mod 4 swaps and negates them.
inline void sin_cos(double x, double& sin_x, double& cos_x) {
#if defined(__FAST_MATH__)
  const bool use_std = true;  // reassociation would break the rounding and the Cody-Waite reduction
#else
  const bool use_std = !(std::fabs(x) < 1e6);
#endif
  if (use_std) {
    sin_x = std::sin(x);
    cos_x = std::cos(x);
    return;
  }
  constexpr double two_over_pi = 0.63661977236758134308, round_shift = 6755399441055744.0;  // 1.5 * 2^52
  constexpr double p1 = 1.5707963267341256, p2 = 6.077100506303966e-11, p3 = 2.0222662487959506e-21;
  const double kd = (x * two_over_pi + round_shift) - round_shift;  // round to nearest
  const double r = ((x - kd * p1) - kd * p2) - kd * p3, r2 = r * r;
  double sr, cr;
  sin_cos_polynomials(r, r2, sr, cr);
  // quadrant q: (sin, cos) = (sr, cr), (cr, -sr), (-sr, -cr), (-cr, sr) for q = 0, 1, 2, 3
  const std::uint64_t q = static_cast<std::uint64_t>(static_cast<std::int64_t>(kd)) & 3u;
  const std::uint64_t swap = 0u - (q & 1u);
  std::uint64_t bs, bc;
  std::memcpy(&bs, &sr, sizeof bs);
  std::memcpy(&bc, &cr, sizeof bc);
  const std::uint64_t out_s = ((bs & ~swap) | (bc & swap)) ^ ((q & 2u) << 62);
  const std::uint64_t out_c = ((bc & ~swap) | (bs & swap)) ^ (((q + 1u) & 2u) << 62);
  std::memcpy(&sin_x, &out_s, sizeof sin_x);
  std::memcpy(&cos_x, &out_c, sizeof cos_x);
}

// sin_cos of B values at once, the same bits lane by lane: the same operations, with the quadrant
// read from the low bits of x 2/pi + 1.5 2^52 (which hold k mod 4) instead of a conversion to
// integer, so that the loop vectorises. Any |x| >= 1e6 (or NaN) sends the whole batch to sin_cos.
template <int B>
inline void sin_cos_batch(const double* x, double* sin_x, double* cos_x) {
#if defined(__FAST_MATH__)
  bool scalar = true;
#else
  bool scalar = false;
  for (int l = 0; l < B; ++l) scalar |= !(std::fabs(x[l]) < 1e6);
#endif
  if (scalar) {
    for (int l = 0; l < B; ++l) sin_cos(x[l], sin_x[l], cos_x[l]);
    return;
  }
  constexpr double two_over_pi = 0.63661977236758134308, round_shift = 6755399441055744.0;  // 1.5 * 2^52
  constexpr double p1 = 1.5707963267341256, p2 = 6.077100506303966e-11, p3 = 2.0222662487959506e-21;
  for (int l = 0; l < B; ++l) {
    const double shifted = x[l] * two_over_pi + round_shift;
    const double kd = shifted - round_shift;
    const double r = ((x[l] - kd * p1) - kd * p2) - kd * p3, r2 = r * r;
    double sr, cr;
    sin_cos_polynomials(r, r2, sr, cr);
    std::uint64_t bits, bs, bc;
    std::memcpy(&bits, &shifted, sizeof bits);
    std::memcpy(&bs, &sr, sizeof bs);
    std::memcpy(&bc, &cr, sizeof bc);
    const std::uint64_t q = bits & 3u;  // shifted = 2^52 + 2^51 + k exactly, so its low bits are k's
    const std::uint64_t swap = 0u - (q & 1u);
    const std::uint64_t out_s = ((bs & ~swap) | (bc & swap)) ^ ((q & 2u) << 62);
    const std::uint64_t out_c = ((bc & ~swap) | (bs & swap)) ^ (((q + 1u) & 2u) << 62);
    std::memcpy(&sin_x[l], &out_s, sizeof out_s);
    std::memcpy(&cos_x[l], &out_c, sizeof out_c);
  }
}

}  // namespace detail

// A = R diag(a^2, b^2) R^T = (a^2 + b^2)/2 I + (a^2 - b^2)/2 [[cos 2t, sin 2t], [sin 2t, -cos 2t]]
// from s2 = sin 2t, c2 = cos 2t.
inline ShapeMatrix shape_matrix_from(double a, double b, double s2, double c2) {
  const double p = 0.5 * (a * a + b * b), q = 0.5 * (a * a - b * b);
  return {p + q * c2, q * s2, p - q * c2};
}

inline ShapeMatrix shape_matrix(double a, double b, double angle) {
  double s2, c2;
  detail::sin_cos(2.0 * angle, s2, c2);
  return shape_matrix_from(a, b, s2, c2);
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

// G(l) = (1 - l) A + l B with det G and q = r^T adj(G) r [m^4], so f(l) = l (1 - l) q / det G.
struct PwMatrix {
  double gxx, gxy, gyy, det, q;
};

inline PwMatrix pw_matrix(double rx, double ry, const ShapeMatrix& A, const ShapeMatrix& B, double l) {
  const double m = 1.0 - l;
  const double gxx = m * A.xx + l * B.xx, gxy = m * A.xy + l * B.xy, gyy = m * A.yy + l * B.yy;
  return {gxx, gxy, gyy, gxx * gyy - gxy * gxy, gyy * rx * rx - 2.0 * gxy * rx * ry + gxx * ry * ry};
}

// f(l) >= 1 (so F >= 1: no overlap) without a division: l (1 - l) q >= det G (det G > 0).
inline bool pw_separated(const PwMatrix& G, double l) { return l * (1.0 - l) * G.q >= G.det; }

// The maximiser started at l in (0, 1) with G = pw_matrix(rx, ry, A, B, l) already formed.
inline PerramWertheim perram_wertheim_from(double rx, double ry, const ShapeMatrix& A, const ShapeMatrix& B,
                                           double l, PwMatrix G, int max_iterations, double tolerance) {
  double lo = 0.0, hi = 1.0;
  PerramWertheim out;
  for (int it = 1; it <= max_iterations; ++it) {
    out.iterations = it;
    const double m = 1.0 - l;
    const double gxx = G.gxx, gxy = G.gxy, gyy = G.gyy;
    const double idet = 1.0 / G.det;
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
    out.F = l * m * G.q * idet;  // r^T u = q / det
    out.ux = ux;
    out.uy = uy;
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
    G = pw_matrix(rx, ry, A, B, l);
  }
  return out;
}

// stop_if_separated: return after the first point when f(lambda0) >= 1 (then F >= 1: no
// overlap; u is then not computed), which makes the separation test of a warm-started pair cost
// one division-free evaluation.
inline PerramWertheim perram_wertheim(double rx, double ry, const ShapeMatrix& A, const ShapeMatrix& B,
                                      double lambda0, int max_iterations, double tolerance,
                                      bool stop_if_separated = false) {
  const double l = (lambda0 > 0.0 && lambda0 < 1.0) ? lambda0 : 0.5;
  const PwMatrix G = pw_matrix(rx, ry, A, B, l);
  if (stop_if_separated && pw_separated(G, l)) {
    PerramWertheim out;
    out.F = l * (1.0 - l) * G.q / G.det;
    out.lambda = out.lambda_next = l;
    out.iterations = 1;
    out.separated_early = true;
    return out;
  }
  return perram_wertheim_from(rx, ry, A, B, l, G, max_iterations, tolerance);
}

inline ContactGeometry ellipse_ellipse_contact_past_rejection(double xi, double yi, const ShapeMatrix& A,
                                                              const ShapeMatrix& B, double rx, double ry, double d2,
                                                              double l0, const PwMatrix& G0, bool line_of_centres,
                                                              int max_iterations, double tolerance);

// Ellipse-ellipse contact. Cheap rejections first: bounding circles (d >= ai + aj), then
// f(lambda0) >= 1 (pw_separated, no division); only pairs that pass both run the maximiser, from
// the G(lambda0) already formed. A rejected pair keeps g.lambda = lambda0; otherwise
// g.lambda is the warm start for the next call
// (PerramWertheim::lambda_next). line_of_centres: the normal is r/d and the contact point is
// projected onto the line of centres (the normal force has no torque).
inline ContactGeometry ellipse_ellipse_contact(double xi, double yi, double ai, const ShapeMatrix& A, double xj,
                                               double yj, double aj, const ShapeMatrix& B, double lambda0,
                                               bool line_of_centres, int max_iterations, double tolerance) {
  ContactGeometry g;
  g.lambda = lambda0;
  const double rx = xj - xi, ry = yj - yi;
  const double d2 = rx * rx + ry * ry, rs = ai + aj;
  if (d2 >= rs * rs || d2 == 0.0) return g;
  const double l0 = (lambda0 > 0.0 && lambda0 < 1.0) ? lambda0 : 0.5;
  const PwMatrix G0 = pw_matrix(rx, ry, A, B, l0);
  if (pw_separated(G0, l0)) return g;
  return ellipse_ellipse_contact_past_rejection(xi, yi, A, B, rx, ry, d2, l0, G0, line_of_centres, max_iterations,
                                                tolerance);
}

// The part of ellipse_ellipse_contact after both rejections: r = c_j - c_i, d2 = |r|^2,
// G0 = pw_matrix(rx, ry, A, B, l0) with l0 in (0, 1) the warm start.
inline ContactGeometry ellipse_ellipse_contact_past_rejection(double xi, double yi, const ShapeMatrix& A,
                                                              const ShapeMatrix& B, double rx, double ry, double d2,
                                                              double l0, const PwMatrix& G0, bool line_of_centres,
                                                              int max_iterations, double tolerance) {
  ContactGeometry g;
  PerramWertheim pw;
  pw = perram_wertheim_from(rx, ry, A, B, l0, G0, max_iterations, tolerance);
  g.lambda = pw.lambda_next;
  if (!(pw.F < 1.0)) return g;
  // One division for 1/sqrt(F) and 1/|u|: inv = 1/(sqrt(F) |u|).
  const double d = std::sqrt(d2), sF = std::sqrt(pw.F), su = std::sqrt(pw.ux * pw.ux + pw.uy * pw.uy);
  const double inv = 1.0 / (sF * su);
  g.touching = true;
  g.overlap = d * (su * inv - 1.0);
  const double m = 1.0 - pw.lambda;
  const double px = m * (A.xx * pw.ux + A.xy * pw.uy), py = m * (A.xy * pw.ux + A.yy * pw.uy);
  if (line_of_centres) {
    const double id = 1.0 / d;
    g.nx = rx * id;
    g.ny = ry * id;
    const double s = px * g.nx + py * g.ny;
    g.cx = xi + s * g.nx;
    g.cy = yi + s * g.ny;
  } else {
    const double un = sF * inv;
    g.nx = pw.ux * un;
    g.ny = pw.uy * un;
    g.cx = xi + px;
    g.cy = yi + py;
  }
  return g;
}

// Particle-wall contact, exact from the support function h(w) = sqrt(w^T A w) (disks: h = r):
// eps = h - (w . c - offset), w the wall normal into the domain; normal n = -w; contact point
// midway between the deepest point c - A w / h and the wall line. reach: any bound on h (the
// semi-major axis a); a particle with w . c - offset >= reach is rejected before forming A w.
inline ContactGeometry ellipse_wall_contact(double x, double y, const ShapeMatrix& A, const Wall& w,
                                            double reach = HUGE_VAL) {
  ContactGeometry g;
  const double dist = w.nx * x + w.ny * y - w.offset;
  if (dist >= reach) return g;
  const double Awx = A.xx * w.nx + A.xy * w.ny, Awy = A.xy * w.nx + A.yy * w.ny;
  const double h2 = w.nx * Awx + w.ny * Awy;
  if (dist > 0.0 && dist * dist >= h2) return g;  // dist >= h without the square root
  const double h = std::sqrt(h2);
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
