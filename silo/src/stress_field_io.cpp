#include "stress_field_io.hpp"

#include <cstdint>
#include <stdexcept>
#include <vector>

namespace janssen::silo::detail {

namespace {

const char* const group = "/stress_field";

// Dimensionless 2D columns (ny x nx, row k = grid row k) of the grid's samples.
struct Column {
  const char* name;
  double (*get)(const CgSample&);
  void (*set)(CgSample&, double);
};
const Column columns[] = {
    {"sxx", [](const CgSample& c) { return c.stress()(0, 0); }, [](CgSample& c, double v) { c.contact(0, 0) = v; }},
    {"syy", [](const CgSample& c) { return c.stress()(1, 1); }, [](CgSample& c, double v) { c.contact(1, 1) = v; }},
    {"sxy", [](const CgSample& c) { return c.stress()(0, 1); }, [](CgSample& c, double v) { c.contact(0, 1) = v; }},
    {"syx", [](const CgSample& c) { return c.stress()(1, 0); }, [](CgSample& c, double v) { c.contact(1, 0) = v; }},
    {"kinetic_xx", [](const CgSample& c) { return c.kinetic(0, 0); }, [](CgSample& c, double v) { c.kinetic(0, 0) = v; }},
    {"kinetic_yy", [](const CgSample& c) { return c.kinetic(1, 1); }, [](CgSample& c, double v) { c.kinetic(1, 1) = v; }},
    {"kinetic_xy", [](const CgSample& c) { return c.kinetic(0, 1); },
     [](CgSample& c, double v) { c.kinetic(0, 1) = c.kinetic(1, 0) = v; }},
};

}  // namespace

void write_stress_field(h5::File& f, const StressFieldProfile& p) {
  const CgGrid& g = p.grid;
  f.create_group(group);
  f.attr(group, "kernel", std::string(p.options.kernel == CgKernel::gaussian ? "gaussian" : "lucy"));
  f.attr(group, "width", p.options.width);
  f.attr(group, "reflect", std::int64_t(p.options.reflect));
  f.attr(group, "length_scale", p.length_scale);
  f.attr(group, "stress_scale", p.stress_scale);
  f.attr(group, "origin_x", p.origin_x);
  f.attr(group, "top_height", p.top_height);
  f.attr(group, "x0", g.x0);
  f.attr(group, "dx", g.dx);
  f.attr(group, "y0", g.y0);
  f.attr(group, "dy", g.dy);
  std::vector<double> X(g.nx), depth(g.ny);
  for (std::size_t j = 0; j < g.nx; ++j) X[j] = (g.x0 + double(j) * g.dx - p.origin_x) / p.length_scale;
  for (std::size_t k = 0; k < g.ny; ++k) depth[k] = (p.top_height - (g.y0 + double(k) * g.dy)) / p.length_scale;
  f.write(std::string(group) + "/X", X);
  f.write(std::string(group) + "/x", depth);
  const std::vector<hsize_t> dims = {hsize_t(g.ny), hsize_t(g.nx)};
  std::vector<double> v(g.samples.size());
  for (std::size_t k = 0; k < v.size(); ++k) v[k] = g.samples[k].density;
  f.write(std::string(group) + "/density", v, dims);
  for (const Column& c : columns) {
    for (std::size_t k = 0; k < v.size(); ++k) v[k] = c.get(g.samples[k]) / p.stress_scale;
    f.write(std::string(group) + "/" + c.name, v, dims);
  }
}

StressFieldProfile read_stress_field(const h5::File& f) {
  StressFieldProfile p;
  const std::string kernel = f.attr_string(group, "kernel");
  if (kernel != "gaussian" && kernel != "lucy")
    throw std::runtime_error(f.path() + ": /stress_field@kernel = \"" + kernel + "\" is not gaussian or lucy");
  p.options.kernel = kernel == "gaussian" ? CgKernel::gaussian : CgKernel::lucy;
  p.options.width = f.attr_double(group, "width");
  p.options.reflect = f.attr_int(group, "reflect") != 0;
  p.length_scale = f.attr_double(group, "length_scale");
  p.stress_scale = f.attr_double(group, "stress_scale");
  p.origin_x = f.attr_double(group, "origin_x");
  p.top_height = f.attr_double(group, "top_height");
  CgGrid& g = p.grid;
  g.x0 = f.attr_double(group, "x0");
  g.dx = f.attr_double(group, "dx");
  g.y0 = f.attr_double(group, "y0");
  g.dy = f.attr_double(group, "dy");
  g.nx = f.read_doubles(std::string(group) + "/X").size();
  g.ny = f.read_doubles(std::string(group) + "/x").size();
  g.samples.assign(g.nx * g.ny, CgSample{});
  auto read = [&](const std::string& name) {
    std::vector<hsize_t> dims;
    std::vector<double> v = f.read_doubles(std::string(group) + "/" + name, &dims);
    if (dims.size() != 2 || dims[0] != g.ny || dims[1] != g.nx)
      throw std::runtime_error(f.path() + ": /stress_field/" + name + " is not an x by X array (" +
                               std::to_string(g.ny) + " x " + std::to_string(g.nx) + ")");
    return v;
  };
  const std::vector<double> rho = read("density");
  for (std::size_t k = 0; k < rho.size(); ++k) g.samples[k].density = rho[k];
  // The stored stresses are totals (contact + kinetic): contact = total - kinetic after reading both.
  for (const Column& c : columns) {
    const std::vector<double> v = read(c.name);
    for (std::size_t k = 0; k < v.size(); ++k) c.set(g.samples[k], v[k] * p.stress_scale);
  }
  for (auto& s : g.samples) s.contact -= s.kinetic;
  return p;
}

}  // namespace janssen::silo::detail
