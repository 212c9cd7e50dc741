#include "janssen/mc/cvode.hpp"

#include <cmath>
#include <cstdlib>
#include <exception>
#include <string>
#include <type_traits>
#include <vector>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "janssen/check.hpp"
#include "janssen/mc/random.hpp"

namespace janssen::mc {

namespace {
constexpr const char* kFn = "janssen::mc::CvodeSolver";

std::string flag_name(int flag) {
  char* name = CVodeGetReturnFlagName(flag);  // malloc'ed by SUNDIALS
  std::string s = name ? name : "UNKNOWN";
  std::free(name);
  return s;
}

struct ContextDeleter { void operator()(SUNContext c) const { SUNContext_Free(&c); } };
struct VectorDeleter { void operator()(N_Vector v) const { N_VDestroy(v); } };
struct MatrixDeleter { void operator()(SUNMatrix m) const { SUNMatDestroy(m); } };
struct SolverDeleter { void operator()(SUNLinearSolver s) const { SUNLinSolFree(s); } };
struct CvodeDeleter { void operator()(void* mem) const { CVodeFree(&mem); } };

// State the callbacks see.
struct CellData {
  const CvodeOptions* options = nullptr;
  double base_kappa = 1;  // kappa of the base noise
  double cell_rate = 0;   // Y_k / L_k
  std::exception_ptr error;  // exception thrown inside a user callback
  std::string last_message;  // from the SUNDIALS error handler
};

double noise(const CellData& d, double x) {
  if (!d.options->kappa_profile) return d.cell_rate;
  const double k = d.options->kappa_profile(x);
  if (!(std::isfinite(k) && k > 0))
    throw SolverError(std::string(kFn) + ": kappa_profile(" + check::format_value(x) + ") = " +
                          check::format_value(k) + " is not finite and > 0",
                      "kappa_profile", x);
  return k / d.base_kappa * d.cell_rate;
}

int rhs_fn(sunrealtype x, N_Vector y, N_Vector ydot, void* user) {
  auto* d = static_cast<CellData*>(user);
  try {
    const double S = NV_Ith_S(y, 0), G = noise(*d, x);
    NV_Ith_S(ydot, 0) = d->options->rhs ? d->options->rhs(x, S, G) : 1 - G * S;
    return std::isfinite(NV_Ith_S(ydot, 0)) ? 0 : 1;  // recoverable: CVODE retries a smaller step
  } catch (...) {
    d->error = std::current_exception();
    return -1;
  }
}

int jac_fn(sunrealtype x, N_Vector y, N_Vector, SUNMatrix J, void* user, N_Vector, N_Vector, N_Vector) {
  auto* d = static_cast<CellData*>(user);
  try {
    const double S = NV_Ith_S(y, 0), G = noise(*d, x);
    SM_ELEMENT_D(J, 0, 0) = d->options->rhs_dS ? d->options->rhs_dS(x, S, G) : -G;
    return 0;
  } catch (...) {
    d->error = std::current_exception();
    return -1;
  }
}

void error_handler(int, const char*, const char* function, char* msg, void* user) {
  static_cast<CellData*>(user)->last_message = std::string(function) + ": " + msg;
}

class CvodeWorkspace : public PathWorkspace {
 public:
  explicit CvodeWorkspace(const CvodeOptions& options, double base_kappa) {
    data.options = &options;
    data.base_kappa = base_kappa;
    SUNContext raw = nullptr;
    if (SUNContext_Create(nullptr, &raw) != 0 || !raw)
      throw SolverError(std::string(kFn) + ": SUNContext_Create failed", "SUNContext_Create", 0);
    ctx.reset(raw);
    y.reset(N_VNew_Serial(1, ctx.get()));
    constraints.reset(N_VNew_Serial(1, ctx.get()));
    A.reset(SUNDenseMatrix(1, 1, ctx.get()));
    if (!y || !constraints || !A) throw SolverError(std::string(kFn) + ": SUNDIALS allocation failed", "CV_MEM_FAIL", 0);
    LS.reset(SUNLinSol_Dense(y.get(), A.get(), ctx.get()));
    mem.reset(CVodeCreate(CV_BDF, ctx.get()));
    if (!LS || !mem) throw SolverError(std::string(kFn) + ": SUNDIALS allocation failed", "CV_MEM_FAIL", 0);
    NV_Ith_S(y.get(), 0) = 0;
    NV_Ith_S(constraints.get(), 0) = 1;  // S >= 0
    check(CVodeSetErrHandlerFn(mem.get(), error_handler, &data), "CVodeSetErrHandlerFn", 0);
    check(CVodeInit(mem.get(), rhs_fn, 0, y.get()), "CVodeInit", 0);
    check(CVodeSStolerances(mem.get(), options.rtol, options.atol), "CVodeSStolerances", 0);
    check(CVodeSetUserData(mem.get(), &data), "CVodeSetUserData", 0);
    check(CVodeSetLinearSolver(mem.get(), LS.get(), A.get()), "CVodeSetLinearSolver", 0);
    if (!options.rhs || options.rhs_dS) check(CVodeSetJacFn(mem.get(), jac_fn), "CVodeSetJacFn", 0);
    check(CVodeSetMaxNumSteps(mem.get(), options.max_steps), "CVodeSetMaxNumSteps", 0);
    check(CVodeSetConstraints(mem.get(), constraints.get()), "CVodeSetConstraints", 0);
  }
  // Throws SolverError for a negative flag, with the flag name and depth.
  void check(int flag, const char* call, double depth) {
    if (flag >= 0) return;
    if (data.error) {
      std::exception_ptr e = data.error;
      data.error = nullptr;
      std::rethrow_exception(e);
    }
    const std::string name = flag_name(flag);
    throw SolverError(std::string(kFn) + ": " + call + " returned " + name + " (" + std::to_string(flag) +
                          ") at depth x = " + check::format_value(depth) +
                          (data.last_message.empty() ? "" : " [" + data.last_message + "]"),
                      name, depth);
  }
  CellData data;
  std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter> ctx;
  std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorDeleter> y, constraints;
  std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixDeleter> A;
  std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, SolverDeleter> LS;
  std::unique_ptr<void, CvodeDeleter> mem;
  std::vector<double> increments;
  long steps = 0;
};

}  // namespace

void CvodeOptions::validate() const {
  constexpr const char* fn = "janssen::mc::CvodeOptions::validate";
  check::positive(fn, "cell", cell);
  check::in_range(fn, "rtol", rtol, 1e-14, 1e-2);
  check::positive(fn, "atol", atol);
  if (max_steps < 1) check::fail(fn, "max_steps", static_cast<double>(max_steps), "an integer >= 1");
  if (rhs_dS && !rhs) throw std::invalid_argument(std::string(fn) + ": field rhs_dS is set without rhs: expected both or rhs alone");
}

namespace {
GridOptions grid_options(const CvodeOptions& o) {
  o.validate();
  GridOptions g;
  g.cell = o.cell;
  g.surface_grading = o.surface_grading;
  g.stream_id = o.stream_id;
  return g;
}
}  // namespace

CvodeSolver::CvodeSolver(const NoiseParameters& params, std::vector<double> depths, const CvodeOptions& options)
    : PathSolver(kFn, depths), params_(params), options_(options), grid_(params, depths, grid_options(options)) {}

CvodeSolver::~CvodeSolver() = default;

std::unique_ptr<PathWorkspace> CvodeSolver::make_workspace() const {
  return std::make_unique<CvodeWorkspace>(options_, params_.kappa());
}

long CvodeSolver::steps(const PathWorkspace& workspace) {
  return dynamic_cast<const CvodeWorkspace&>(workspace).steps;
}

void CvodeSolver::solve_path(PathWorkspace& workspace, std::uint64_t seed, std::uint64_t path, double* out) const {
  auto& ws = dynamic_cast<CvodeWorkspace&>(workspace);
  ws.increments.resize(grid_.boundaries().size() - 1);
  RandomStream rng(seed, options_.stream_id, path);
  grid_.draw_increments(rng, ws.increments.data());
  solve_with_increments(workspace, ws.increments.data(), out);
}

void CvodeSolver::solve_with_increments(PathWorkspace& workspace, const double* Y, double* out) const {
  auto& ws = dynamic_cast<CvodeWorkspace&>(workspace);
  const std::vector<double>& b = grid_.boundaries();
  const std::vector<int>& cells = grid_.depth_cells();
  void* mem = ws.mem.get();
  N_Vector y = ws.y.get();
  double S = 0;
  std::size_t j = 0;
  ws.steps = 0;
  for (std::size_t k = 0; k + 1 < b.size(); ++k) {
    const double x0 = b[k], x1 = b[k + 1];
    ws.data.cell_rate = Y[k] / (x1 - x0);
    ws.data.last_message.clear();
    NV_Ith_S(y, 0) = S;
    ws.check(CVodeReInit(mem, x0, y), "CVodeReInit", x0);
    ws.check(CVodeSetStopTime(mem, x1), "CVodeSetStopTime", x0);
    sunrealtype t = x0;
    ws.check(CVode(mem, x1, y, &t, CV_NORMAL), "CVode", t);
    long nst = 0;
    ws.check(CVodeGetNumSteps(mem, &nst), "CVodeGetNumSteps", t);
    ws.steps += nst;
    S = NV_Ith_S(y, 0);
    if (!std::isfinite(S) || S < 0)
      throw SolverError(std::string(kFn) + ": S = " + check::format_value(S) + " at depth x = " +
                            check::format_value(x1) + " (not finite and >= 0)",
                        "NONFINITE_SOLUTION", x1);
    for (; j < cells.size() && cells[j] == static_cast<int>(k); ++j) out[j] = S;
  }
}

}  // namespace janssen::mc
