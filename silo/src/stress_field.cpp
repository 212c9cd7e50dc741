#include "janssen/silo/stress_field.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "check.hpp"

namespace janssen::silo {

namespace {

constexpr double pi = 3.141592653589793238462643383279502884;
const double lucy_support_ratio = std::sqrt(56.0 / 5.0);  // c / w for the Lucy kernel of sd w

using detail::bad;

// Antiderivative in t of the Lucy polynomial 1 - 6q^2 + 8q^3 - 3q^4, q^2 = (t^2 + v^2) / c^2.
double lucy_primitive(double t, double v, double c) {
  const double v2 = v * v, t2 = t * t, root = std::sqrt(t2 + v2);
  const double q3 = t * (2 * t2 + 5 * v2) * root / 8 + (v > 0 ? 3 * v2 * v2 / 8 * std::asinh(t / v) : 0.0);
  const double c2 = c * c;
  return t - 6 * (t2 * t / 3 + v2 * t) / c2 + 8 * q3 / (c2 * c) - 3 * (t2 * t2 * t / 5 + 2 * v2 * t2 * t / 3 + v2 * v2 * t) / (c2 * c2);
}

// int_{t0}^{t1} phi(sqrt(t^2 + v^2)) dt for t0 <= t1, clipped to the support.
double line_part(const CgOptions& o, double v, double t0, double t1) {
  const double R = kernel_support(o), v2 = v * v;
  if (v2 >= R * R) return 0;
  const double T = std::sqrt(R * R - v2);
  t0 = std::max(t0, -T);
  t1 = std::min(t1, T);
  if (!(t1 > t0)) return 0;
  const double w = o.width;
  if (o.kernel == CgKernel::gaussian) {
    const double A = 1.0 / (2 * pi * w * w * -std::expm1(-4.5));
    const double s = 1.0 / (std::sqrt(2.0) * w);
    return A * std::exp(-v2 / (2 * w * w)) * w * std::sqrt(pi / 2) * (std::erf(t1 * s) - std::erf(t0 * s));
  }
  const double c = R, B = 5.0 / (pi * c * c);
  return B * (lucy_primitive(t1, std::abs(v), c) - lucy_primitive(t0, std::abs(v), c));
}

// A mirror image x -> sx x + tx, y -> sy y + ty.
struct Image {
  double sx, tx, sy, ty;
  Eigen::Vector2d map(const Eigen::Vector2d& p) const { return {sx * p.x() + tx, sy * p.y() + ty}; }
  Eigen::Vector2d flip(const Eigen::Vector2d& v) const { return {sx * v.x(), sy * v.y()}; }
};

std::vector<Image> images_of(const PileSnapshot& s, bool reflect) {
  std::vector<Image> im = {{1, 0, 1, 0}};
  if (!reflect) return im;
  const double xl = 2 * s.x_left, xr = 2 * s.x_right, fl = 2 * s.floor_y;
  im.push_back({-1, xl, 1, 0});
  im.push_back({-1, xr, 1, 0});
  im.push_back({1, 0, -1, fl});
  im.push_back({-1, xl, -1, fl});
  im.push_back({-1, xr, -1, fl});
  return im;
}

// Evaluation points binned in square cells of side h (at most about 4n + 64 cells).
class Bins {
 public:
  Bins(const std::vector<Eigen::Vector2d>& pts, double h) : pts_(pts), h_(h) {
    if (pts.empty()) return;
    x0_ = x1_ = pts[0].x();
    y0_ = y1_ = pts[0].y();
    for (const auto& p : pts) {
      x0_ = std::min(x0_, p.x()), x1_ = std::max(x1_, p.x());
      y0_ = std::min(y0_, p.y()), y1_ = std::max(y1_, p.y());
    }
    const double cap = 4.0 * double(pts.size()) + 64.0;
    while ((std::floor((x1_ - x0_) / h_) + 1) * (std::floor((y1_ - y0_) / h_) + 1) > cap) h_ *= 1.5;
    nx_ = long(std::floor((x1_ - x0_) / h_)) + 1;
    ny_ = long(std::floor((y1_ - y0_) / h_)) + 1;
    start_.assign(std::size_t(nx_ * ny_) + 1, 0);
    std::vector<std::size_t> cell(pts.size());
    for (std::size_t k = 0; k < pts.size(); ++k) {
      cell[k] = std::size_t(index(pts[k].y(), y0_, ny_) * nx_ + index(pts[k].x(), x0_, nx_));
      ++start_[cell[k] + 1];
    }
    for (std::size_t c = 0; c + 1 < start_.size(); ++c) start_[c + 1] += start_[c];
    items_.resize(pts.size());
    std::vector<std::size_t> fill(start_.begin(), start_.end() - 1);
    for (std::size_t k = 0; k < pts.size(); ++k) items_[fill[cell[k]]++] = k;
  }
  // Calls f(k) for every point k in the cells overlapping [xlo, xhi] x [ylo, yhi].
  template <class F>
  void visit(double xlo, double xhi, double ylo, double yhi, F&& f) const {
    if (pts_.empty() || xhi < x0_ || xlo > x1_ || yhi < y0_ || ylo > y1_) return;
    const long i0 = index(xlo, x0_, nx_), i1 = index(xhi, x0_, nx_), j0 = index(ylo, y0_, ny_),
               j1 = index(yhi, y0_, ny_);
    for (long j = j0; j <= j1; ++j)
      for (long i = i0; i <= i1; ++i) {
        const std::size_t c = std::size_t(j * nx_ + i);
        for (std::size_t q = start_[c]; q < start_[c + 1]; ++q) f(items_[q]);
      }
  }

 private:
  long index(double v, double lo, long n) const { return std::clamp(long(std::floor((v - lo) / h_)), 0L, n - 1); }
  const std::vector<Eigen::Vector2d>& pts_;
  double h_, x0_ = 0, x1_ = 0, y0_ = 0, y1_ = 0;
  long nx_ = 1, ny_ = 1;
  std::vector<std::size_t> start_, items_;
};

void check_velocities(const PileSnapshot& s) {
  if (!s.velocity.empty() && s.velocity.size() != s.centre.size())
    bad("janssen::silo::coarse_grain", "argument snapshot.velocity.size()", double(s.velocity.size()),
        "0 (at rest) or the number of centres");
  for (std::size_t k = 0; k < s.velocity.size(); ++k)
    if (!s.velocity[k].allFinite())
      bad("janssen::silo::coarse_grain", "argument snapshot.velocity[" + std::to_string(k) + "].x", s.velocity[k].x(),
          "finite values");
}

}  // namespace

void CgOptions::validate() const {
  const char* fn = "janssen::silo::CgOptions";
  if (!(std::isfinite(width) && width > 0)) bad(fn, "field width", width, "a finite value > 0 [m]");
  if (!(kernel == CgKernel::gaussian || kernel == CgKernel::lucy))
    bad(fn, "field kernel", double(int(kernel)), "gaussian (0) or lucy (1)");
}

double kernel_support(const CgOptions& o) { return o.kernel == CgKernel::gaussian ? 3 * o.width : lucy_support_ratio * o.width; }

double kernel_value(const CgOptions& o, const Eigen::Vector2d& d) {
  const double r2 = d.squaredNorm(), R = kernel_support(o), w = o.width;
  if (r2 >= R * R) return 0;
  if (o.kernel == CgKernel::gaussian) return std::exp(-r2 / (2 * w * w)) / (2 * pi * w * w * -std::expm1(-4.5));
  const double q = std::sqrt(r2) / R, u = 1 - q;
  return 5.0 / (pi * R * R) * (1 + 3 * q) * u * u * u;
}

double kernel_line_integral(const CgOptions& o, const Eigen::Vector2d& d, const Eigen::Vector2d& b) {
  const double L = b.norm();
  if (!(L > 1e-12 * o.width)) return kernel_value(o, d);
  const Eigen::Vector2d e = b / L;
  const double u = d.dot(e), v = d.x() * e.y() - d.y() * e.x();
  return line_part(o, v, -u, L - u) / L;
}

double kernel_marginal(const CgOptions& o, double v) {
  const double R = kernel_support(o);
  return line_part(o, v, -R, R);
}

std::vector<CgSample> coarse_grain(const PileSnapshot& s, const CgOptions& o, const std::vector<Eigen::Vector2d>& points) {
  o.validate();
  validate_snapshot(s, "janssen::silo::coarse_grain");
  check_velocities(s);
  for (std::size_t k = 0; k < points.size(); ++k) {
    const auto& p = points[k];
    if (!p.allFinite()) bad("janssen::silo::coarse_grain", "argument points[" + std::to_string(k) + "].x", p.x(), "finite coordinates");
    if (o.reflect && !(p.x() >= s.x_left && p.x() <= s.x_right && p.y() >= s.floor_y))
      bad("janssen::silo::coarse_grain", "argument points[" + std::to_string(k) + "].x", p.x(),
          "a point inside the walls and above the floor (reflect = true)");
  }
  const double R = kernel_support(o);
  const std::vector<Image> images = images_of(s, o.reflect);
  const Bins bins(points, R);
  std::vector<CgSample> out(points.size());
  std::vector<Eigen::Matrix2d> mvv(points.size(), Eigen::Matrix2d::Zero());
  auto branch = [&](const Eigen::Vector2d& p, const Eigen::Vector2d& c, const Eigen::Vector2d& f) {
    for (const Image& im : images) {
      const Eigen::Vector2d q = im.map(p), qc = im.map(c), g = im.flip(f), b = qc - q;
      const double xlo = std::min(q.x(), qc.x()) - R, xhi = std::max(q.x(), qc.x()) + R;
      const double ylo = std::min(q.y(), qc.y()) - R, yhi = std::max(q.y(), qc.y()) + R;
      if (o.reflect && (xhi < s.x_left || xlo > s.x_right || yhi < s.floor_y)) continue;
      const Eigen::Matrix2d fb = g * b.transpose();
      bins.visit(xlo, xhi, ylo, yhi, [&](std::size_t k) {
        const double I = kernel_line_integral(o, points[k] - q, b);
        if (I != 0) out[k].contact -= fb * I;
      });
    }
  };
  for (const auto& c : s.pairs) {
    branch(s.centre[c.i], c.point, c.force_on_i);
    branch(s.centre[c.j], c.point, -c.force_on_i);
  }
  for (const auto& c : s.walls) branch(s.centre[c.i], c.point, c.force_on_particle);
  const double m = s.particle_mass;
  for (std::size_t i = 0; i < s.centre.size(); ++i) {
    const Eigen::Vector2d v0 = s.velocity.empty() ? Eigen::Vector2d::Zero() : s.velocity[i];
    for (const Image& im : images) {
      const Eigen::Vector2d q = im.map(s.centre[i]), v = im.flip(v0);
      if (o.reflect && (q.x() + R < s.x_left || q.x() - R > s.x_right || q.y() + R < s.floor_y)) continue;
      bins.visit(q.x() - R, q.x() + R, q.y() - R, q.y() + R, [&](std::size_t k) {
        const double phi = kernel_value(o, points[k] - q);
        if (phi == 0) return;
        out[k].density += m * phi;
        out[k].momentum += m * phi * v;
        mvv[k] += m * phi * v * v.transpose();
      });
    }
  }
  for (std::size_t k = 0; k < out.size(); ++k)
    if (out[k].density > 0) out[k].kinetic = mvv[k] - out[k].momentum * out[k].momentum.transpose() / out[k].density;
  return out;
}

CgGrid coarse_grain_grid(const PileSnapshot& s, const CgOptions& o, double x0, double dx, std::size_t nx, double y0,
                         double dy, std::size_t ny) {
  if (!(std::isfinite(x0) && std::isfinite(y0))) bad("janssen::silo::coarse_grain_grid", "argument x0", x0, "finite x0 and y0");
  if (!(std::isfinite(dx) && dx > 0)) bad("janssen::silo::coarse_grain_grid", "argument dx", dx, "a finite value > 0 [m]");
  if (!(std::isfinite(dy) && dy > 0)) bad("janssen::silo::coarse_grain_grid", "argument dy", dy, "a finite value > 0 [m]");
  if (!(nx >= 1 && ny >= 1 && double(nx) * double(ny) <= 1e8))
    bad("janssen::silo::coarse_grain_grid", "argument nx * ny", double(nx) * double(ny), "between 1 and 1e8 nodes");
  CgGrid g;
  g.x0 = x0, g.dx = dx, g.nx = nx, g.y0 = y0, g.dy = dy, g.ny = ny;
  std::vector<Eigen::Vector2d> pts;
  pts.reserve(nx * ny);
  for (std::size_t k = 0; k < ny; ++k)
    for (std::size_t j = 0; j < nx; ++j) {
      Eigen::Vector2d p(x0 + double(j) * dx, y0 + double(k) * dy);
      if (o.reflect) {  // a node on a wall up to the rounding of the node formula
        if (p.x() < s.x_left && p.x() > s.x_left - 1e-9 * dx) p.x() = s.x_left;
        if (p.x() > s.x_right && p.x() < s.x_right + 1e-9 * dx) p.x() = s.x_right;
        if (p.y() < s.floor_y && p.y() > s.floor_y - 1e-9 * dy) p.y() = s.floor_y;
      }
      pts.push_back(p);
    }
  g.samples = coarse_grain(s, o, pts);
  return g;
}

StressFieldProfile silo_stress_field(const PileSnapshot& s, double H, double gamma, const CgOptions& o, double G) {
  const char* fn = "janssen::silo::silo_stress_field";
  if (!(std::isfinite(G) && G > 0)) bad(fn, "argument grid_spacing", G, "a finite value > 0 (units of R)");
  if (!(std::isfinite(gamma) && gamma > 0)) bad(fn, "argument gamma", gamma, "a finite value > 0 [N/m^2]");
  if (!(std::isfinite(H) && H > s.floor_y)) bad(fn, "argument top_height", H, "a finite height above the floor [m]");
  const double R = 0.5 * (s.x_right - s.x_left);
  const double cols = std::max(2.0, std::round(2.0 / G)), rows = std::floor((H - s.floor_y) / (G * R) * (1 - 1e-12)) + 1;
  if (!(cols * rows <= 1e7)) bad(fn, "grid nodes (2/grid_spacing + 1) x rows", cols * rows, "<= 1e7");
  StressFieldProfile p;
  p.options = o;
  p.length_scale = R;
  p.stress_scale = R * gamma;
  p.origin_x = 0.5 * (s.x_left + s.x_right);
  p.top_height = H;
  const std::size_t ny = std::size_t(rows);
  // Rows bottom-up: row k at depth (ny - 1 - k) G, so the top row is x = 0.
  p.grid = coarse_grain_grid(s, o, s.x_left, 2 * R / cols, std::size_t(cols) + 1, H - double(ny - 1) * G * R, G * R, ny);
  return p;
}

PrincipalStresses principal_stresses(const Eigen::Matrix2d& s) {
  const double a = s(0, 0), d = s(1, 1), b = 0.5 * (s(0, 1) + s(1, 0));
  const double mean = 0.5 * (a + d), r = std::hypot(0.5 * (a - d), b);
  PrincipalStresses p;
  p.major = mean + r;
  p.minor = mean - r;
  p.angle = 0.5 * std::atan2(2 * b, a - d);
  if (p.angle <= -pi / 2) p.angle += pi;
  return p;
}

}  // namespace janssen::silo
