// janssen._janssen: the compiled part of the Python package (python/janssen/__init__.py wraps it).
// Closed forms over numpy arrays with broadcasting (GIL released in the loops), the Monte Carlo
// run of `janssen simulate` and the section-4 procedure of `janssen estimate`, both returning the
// JSON text those commands write (one serializer for the command line and Python).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli_common.hpp"
#include "estimate_json.hpp"
#include "estimate_options.hpp"
#include "janssen/check.hpp"
#include "janssen/estimation/procedure.hpp"
#include "janssen/moments.hpp"
#include "janssen/noise_parameters.hpp"
#include "simulate_run.hpp"

namespace py = pybind11;
using janssen::NoiseParameters;

namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

// Broadcasts the arguments with numpy (np.broadcast_arrays), copies each to a contiguous float64
// array, and evaluates f element by element with the GIL released. All-scalar input gives a
// numpy float64 scalar, anything else a float64 array of the broadcast shape. A C++ exception
// (std::invalid_argument, std::domain_error) becomes ValueError with the C++ message.
template <class F>
py::object apply(const std::vector<py::object>& args, F f) {
  py::module_ np = py::module_::import("numpy");
  py::list as_arrays;
  for (const auto& a : args) as_arrays.append(np.attr("asarray")(a, py::arg("dtype") = "float64"));
  py::tuple bc = np.attr("broadcast_arrays")(*as_arrays);
  std::vector<Array> in;
  for (auto item : bc) in.push_back(Array::ensure(np.attr("ascontiguousarray")(item)));
  const py::tuple shape = np.attr("shape")(bc[0]);
  std::vector<py::ssize_t> dims;
  for (auto d : shape) dims.push_back(d.cast<py::ssize_t>());
  Array out(dims);
  const py::ssize_t n = out.size();
  std::vector<const double*> ptr;
  for (auto& a : in) ptr.push_back(a.data());
  double* o = out.mutable_data();
  {
    py::gil_scoped_release release;
    for (py::ssize_t i = 0; i < n; ++i) o[i] = f(ptr, i);
  }
  if (shape.size() == 0) return np.attr("float64")(out.attr("item")());
  return std::move(out);
}

int moment_order(double n) {
  if (!(n == std::floor(n)) || !(n >= 1 && n <= 8))
    janssen::check::fail("janssen::raw_moment", "n", n, "an integer in 1..8");
  return static_cast<int>(n);
}

// The procedure's input from arrays; side: "left"/"right" strings or 0 (left) / 1 (right).
janssen::estimation::WallContacts wall_from(const Array& x, const py::sequence& side, const Array& normal,
                                            const Array& shear) {
  const py::ssize_t n = x.size();
  if (py::len(side) != static_cast<std::size_t>(n) || normal.size() != n || shear.size() != n)
    throw std::invalid_argument("janssen.estimate: wall_x, wall_side, wall_normal and wall_shear have lengths " +
                                std::to_string(n) + ", " + std::to_string(py::len(side)) + ", " +
                                std::to_string(normal.size()) + ", " + std::to_string(shear.size()) +
                                ": expected equal lengths");
  janssen::estimation::WallContacts w;
  for (py::ssize_t i = 0; i < n; ++i) {
    py::object s = side[static_cast<std::size_t>(i)];
    janssen::estimation::Side sd;
    if (py::isinstance<py::str>(s) || py::isinstance<py::bytes>(s)) {
      const std::string t = py::str(s);
      if (t == "left") sd = janssen::estimation::Side::left;
      else if (t == "right") sd = janssen::estimation::Side::right;
      else
        throw std::invalid_argument("janssen.estimate: argument wall_side[" + std::to_string(i) + "] = '" + t +
                                    "' is invalid: expected 'left' or 'right' (or 0, 1)");
    } else {
      const double v = s.cast<double>();
      if (v == 0) sd = janssen::estimation::Side::left;
      else if (v == 1) sd = janssen::estimation::Side::right;
      else
        throw std::invalid_argument("janssen.estimate: argument wall_side[" + std::to_string(i) + "] = " +
                                    janssen::check::format_value(v) + " is invalid: expected 'left' or 'right' (or 0, 1)");
    }
    w.add(x.data()[i], sd, normal.data()[i], shear.data()[i]);
  }
  return w;
}

std::string estimate_json(const Array& wall_x, const py::sequence& wall_side, const Array& wall_normal,
                          const Array& wall_shear, const Array& section_x, const Array& section_S,
                          const janssen::cli::EstimateSettings& settings) {
  const janssen::estimation::Options o = janssen::cli::estimation_options(settings);
  const janssen::estimation::WallContacts wall = wall_from(wall_x, wall_side, wall_normal, wall_shear);
  if (section_x.size() != section_S.size())
    throw std::invalid_argument("janssen.estimate: section_x and section_S have lengths " +
                                std::to_string(section_x.size()) + " and " + std::to_string(section_S.size()) +
                                ": expected equal lengths");
  janssen::estimation::CrossSections sections;
  for (py::ssize_t i = 0; i < section_x.size(); ++i) sections.add(section_x.data()[i], section_S.data()[i]);
  std::ostringstream os;
  {
    py::gil_scoped_release release;
    const janssen::estimation::Summary summary = janssen::estimation::estimate(wall, sections, o);
    if (summary.termination == janssen::estimation::Termination::failure)
      throw std::runtime_error("janssen.estimate: estimation failed:\n" + summary.message);
    janssen::cli::write_summary_json(os, summary);
  }
  return os.str();
}

std::string simulate_json(const NoiseParameters& p, const std::vector<double>& depths, std::uint64_t paths,
                          const std::string& solver, std::uint64_t seed, int threads, double h, double target_se,
                          std::uint64_t max_paths, const std::string& estimator, const std::string& target_quantity,
                          double cell, double bias_tolerance, double control_fraction, bool richardson) {
  janssen::cli::SimulateArgs a;
  a.kappa = p.kappa();
  a.intensity = p.intensity();
  a.depths = depths;
  a.paths = paths;
  a.solver = solver;
  a.seed = seed;
  a.threads = threads;
  a.h = h;
  a.target_se = target_se;
  a.max_paths = max_paths;
  a.estimator = estimator;
  a.target = target_quantity;
  a.cell = cell;
  a.bias_tolerance = bias_tolerance;
  a.control_fraction = control_fraction;
  a.richardson = richardson;
  if (!(bias_tolerance == 0 || (bias_tolerance >= 1e-15 && bias_tolerance <= 0.5)))
    janssen::check::fail("janssen.simulate", "bias_tol", bias_tolerance, "0 (automatic) or a value in [1e-15, 0.5]");
  if (!(control_fraction >= 1e-3 && control_fraction <= 0.999))
    janssen::check::fail("janssen.simulate", "control_fraction", control_fraction, "a value in [0.001, 0.999]");
  if (!(cell >= 0 && std::isfinite(cell))) janssen::check::fail("janssen.simulate", "cell", cell, "0 (default) or a finite value > 0");
  std::ostringstream os;
  {
    py::gil_scoped_release release;
    const janssen::cli::SimulateOutcome o = janssen::cli::run_simulation(a);
    janssen::cli::write_simulate_json(os, a, o, 1);
  }
  return os.str();
}

}  // namespace

PYBIND11_MODULE(_janssen, m) {
  m.doc() = "Compiled core of the janssen package (see janssen.__doc__).";

  py::class_<NoiseParameters>(m, "NoiseParameters", R"doc(
Gamma white noise G(x) of the stochastic Janssen model (docs/theory.md, paper eqs 4-6).

NoiseParameters(kappa, intensity): kappa = E G per unit depth (dimensionless, depth in units of the
half-width R), intensity I (dimensionless) with Var of the integral of G over a length L equal to I L.
lambda = kappa / I is the gamma rate, a = kappa^2 / I the shape per unit depth; intensity 0 is the
deterministic limit (lambda = inf, classical Janssen). Raises ValueError for kappa <= 0, a negative
intensity or a non-finite value.)doc")
      .def(py::init([](double kappa, double intensity) { return NoiseParameters::from_kappa_intensity(kappa, intensity); }),
           py::arg("kappa"), py::arg("intensity"))
      .def_static("from_paper", &NoiseParameters::from_paper, py::arg("kappa_K"), py::arg("I_K"), py::arg("mu_m"),
                  py::arg("mu_I"), R"doc(
The paper's four parameters (section 4): kappa = kappa_K mu_m, I = I_K mu_I^2.
kappa_K, I_K: mean and intensity of the wall-stress ratio K = sigma_w / sigma_v per unit depth / R;
mu_m, mu_I: wall friction of the mean and of the fluctuations (dimensionless). All finite > 0,
except I_K and mu_I, which may be 0 (deterministic).)doc")
      .def_static("from_kappa_lambda", &NoiseParameters::from_kappa_lambda, py::arg("kappa"), py::arg("lambda_"),
                  "kappa > 0 and the gamma rate lambda = kappa / I > 0 (inf = deterministic).")
      .def_property_readonly("kappa", &NoiseParameters::kappa, "E G per unit depth / R (dimensionless)")
      .def_property_readonly("intensity", &NoiseParameters::intensity, "I = kappa / lambda (dimensionless)")
      .def_property_readonly("lambda_", &NoiseParameters::lambda, "gamma rate lambda = kappa / I (inf when deterministic)")
      .def_property_readonly("lam", &NoiseParameters::lambda, "the same as lambda_")
      .def_property_readonly("alpha", [](const NoiseParameters& p) { return janssen::mean_inf(p); },
                             "alpha = E S(inf) = 1 / Phi(1), Phi(1) = a log(1 + 1/lambda): the saturation stress "
                             "sigma_v / (R gamma) at great depth")
      .def_property_readonly("deterministic", &NoiseParameters::deterministic, "intensity 0 (lambda = inf)")
      .def("laplace_exponent", &NoiseParameters::laplace_exponent, py::arg("q"),
           "Phi(q) = a log(1 + q / lambda), kappa q when deterministic; q >= 0")
      .def("__repr__", [](const NoiseParameters& p) {
        return "janssen.NoiseParameters(kappa=" + janssen::check::format_value(p.kappa()) +
               ", intensity=" + janssen::check::format_value(p.intensity()) + ")";
      })
      .def(py::pickle([](const NoiseParameters& p) { return py::make_tuple(p.kappa(), p.lambda()); },
                      [](const py::tuple& t) {
                        return NoiseParameters::from_kappa_lambda(t[0].cast<double>(), t[1].cast<double>());
                      }));

  using P = const NoiseParameters&;
  m.def("mean", [](P p, py::object x) {
    return apply({x}, [&p](const std::vector<const double*>& a, py::ssize_t i) { return janssen::mean(p, a[0][i]); });
  }, py::arg("p"), py::arg("x"), "E S(x) = (1 - exp(-P1 x)) / P1, P1 = Phi(1) (eq 10). x = depth / R > 0; "
                                 "S = sigma_v / (R gamma).");
  m.def("variance", [](P p, py::object x) {
    return apply({x}, [&p](const std::vector<const double*>& a, py::ssize_t i) { return janssen::variance(p, a[0][i]); });
  }, py::arg("p"), py::arg("x"), "Var S(x) (eq 11): Var sigma_v / (R gamma)^2 (dimensionless); x = depth / R > 0.");
  m.def("covariance", [](P p, py::object x, py::object dx) {
    return apply({x, dx}, [&p](const std::vector<const double*>& a, py::ssize_t i) {
      return janssen::covariance_lag(p, a[0][i], a[1][i]);
    });
  }, py::arg("p"), py::arg("x"), py::arg("dx"),
        "Cov[S(x), S(x + dx)] = exp(-P1 |dx|) Var S(min(x, x + dx)) (eq 12); x > 0, x + dx > 0.");
  m.def("correlation", [](P p, py::object x, py::object y) {
    return apply({x, y}, [&p](const std::vector<const double*>& a, py::ssize_t i) {
      return janssen::correlation(p, a[0][i], a[1][i]);
    });
  }, py::arg("p"), py::arg("x"), py::arg("y"), "Corr[S(x), S(y)]; x, y > 0.");
  m.def("window_mean", [](P p, py::object x, py::object h) {
    return apply({x, h}, [&p](const std::vector<const double*>& a, py::ssize_t i) {
      return janssen::window_mean(p, a[0][i], a[1][i]);
    });
  }, py::arg("p"), py::arg("x"), py::arg("h"),
        "E M_h(x), M_h(x) = (1/h) int_x^{x+h} G S = 1 - [S(x+h) - S(x)] / h (eq 15): the window mean of the wall "
        "stress sigma_w mu / (R gamma) over [x, x + h]; x, h > 0 (units of R).");
  m.def("window_variance", [](P p, py::object x, py::object h) {
    return apply({x, h}, [&p](const std::vector<const double*>& a, py::ssize_t i) {
      return janssen::window_variance(p, a[0][i], a[1][i]);
    });
  }, py::arg("p"), py::arg("x"), py::arg("h"),
        "Var M_h(x) = [V(x+h) + (1 - 2 exp(-P1 h)) V(x)] / h^2 (eq 16); x, h > 0.");
  m.def("mean_gs", [](P p, py::object x) {
    return apply({x}, [&p](const std::vector<const double*>& a, py::ssize_t i) { return janssen::mean_gs(p, a[0][i]); });
  }, py::arg("p"), py::arg("x"), "E[G S](x) = 1 - exp(-P1 x) (eq 14); x > 0.");
  m.def("raw_moment", [](P p, py::object x, py::object n) {
    return apply({x, n}, [&p](const std::vector<const double*>& a, py::ssize_t i) {
      return janssen::raw_moment(p, a[0][i], moment_order(a[1][i]));
    });
  }, py::arg("p"), py::arg("x"), py::arg("n"), "E S(x)^n = n! [exp(x A_n)]_{n,0}; x > 0, n integer in 1..8.");
  m.def("raw_moment_inf", [](P p, py::object n) {
    return apply({n}, [&p](const std::vector<const double*>& a, py::ssize_t i) {
      return janssen::raw_moment_inf(p, moment_order(a[0][i]));
    });
  }, py::arg("p"), py::arg("n"), "E S(inf)^n = n! / prod_{j=1..n} Phi(j); n integer in 1..8.");
  m.def("window_variance_inf", [](P p, py::object h) {
    return apply({h}, [&p](const std::vector<const double*>& a, py::ssize_t i) {
      return janssen::window_variance_inf(p, a[0][i]);
    });
  }, py::arg("p"), py::arg("h"), "lim_{x->inf} Var M_h(x) = (2 / h^2)(1 - exp(-P1 h)) Var S(inf) (eq 16); h > 0.");
  m.def("mean_inf", &janssen::mean_inf, py::arg("p"), "alpha = E S(inf) = 1 / P1.");
  m.def("variance_inf", &janssen::variance_inf, py::arg("p"), "Var S(inf) = D / (P1^2 P2), D = 2 P1 - P2.");
  m.def("cv2_inf", &janssen::cv2_inf, py::arg("p"), "squared coefficient of variation of S(inf) = D / P2 (eq 13).");

  m.def("_simulate_json", &simulate_json, py::arg("p"), py::arg("depths"), py::arg("paths"), py::arg("solver"),
        py::arg("seed"), py::arg("threads"), py::arg("h"), py::arg("target_se"), py::arg("max_paths"),
        py::arg("estimator"), py::arg("target_quantity"), py::arg("cell"), py::arg("bias_tol"),
        py::arg("control_fraction"), py::arg("richardson"));

  py::class_<janssen::cli::EstimateSettings>(m, "_EstimateSettings")
      .def(py::init<>())
      .def_readwrite("h_grid", &janssen::cli::EstimateSettings::h_grid)
      .def_readwrite("plateau", &janssen::cli::EstimateSettings::plateau)
      .def_readwrite("bottom_layer", &janssen::cli::EstimateSettings::bottom_layer)
      .def_readwrite("top_layer", &janssen::cli::EstimateSettings::top_layer)
      .def_readwrite("x_min", &janssen::cli::EstimateSettings::x_min)
      .def_readwrite("x_max", &janssen::cli::EstimateSettings::x_max)
      .def_readwrite("half_width", &janssen::cli::EstimateSettings::half_width)
      .def_readwrite("ab", &janssen::cli::EstimateSettings::ab)
      .def_readwrite("verdict_samples", &janssen::cli::EstimateSettings::verdict_samples)
      .def_readwrite("jackknife_blocks", &janssen::cli::EstimateSettings::jackknife_blocks)
      .def_readwrite("bootstrap_samples", &janssen::cli::EstimateSettings::bootstrap_samples)
      .def_readwrite("seed", &janssen::cli::EstimateSettings::seed)
      .def_readwrite("interval_method", &janssen::cli::EstimateSettings::interval_method)
      .def_readwrite("interval_samples", &janssen::cli::EstimateSettings::interval_samples)
      .def_readwrite("interval_seed", &janssen::cli::EstimateSettings::interval_seed)
      .def_readwrite("mu_I_method", &janssen::cli::EstimateSettings::mu_I_method)
      .def_readwrite("weighting", &janssen::cli::EstimateSettings::weighting);
  m.def("_estimate_json", &estimate_json, py::arg("wall_x"), py::arg("wall_side"), py::arg("wall_normal"),
        py::arg("wall_shear"), py::arg("section_x"), py::arg("section_S"), py::arg("settings"));
}
