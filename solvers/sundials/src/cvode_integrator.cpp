#include "octane/solvers/sundials/cvode_integrator.hpp"

#include <cvodes/cvodes.h>
#include <cvodes/cvodes_ls.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <limits>
#include <sstream>
#include <type_traits>
#include <vector>

#include <Eigen/LU>

#include "octane/core/error.hpp"

namespace octane::solvers {

namespace {

// RAII for every SUNDIALS object; the deleters are the matching SUNDIALS destructors.
struct ContextDeleter {
  void operator()(SUNContext c) const { SUNContext_Free(&c); }
};
struct NVectorDeleter {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
struct MatrixDeleter {
  void operator()(SUNMatrix m) const { SUNMatDestroy(m); }
};
struct LinearSolverDeleter {
  void operator()(SUNLinearSolver s) const { SUNLinSolFree(s); }
};
struct NonlinearSolverDeleter {
  void operator()(SUNNonlinearSolver s) const { SUNNonlinSolFree(s); }
};
struct CvodeDeleter {
  void operator()(void* mem) const { CVodeFree(&mem); }
};
using ContextPtr = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter>;
using NVectorPtr = std::unique_ptr<std::remove_pointer_t<N_Vector>, NVectorDeleter>;
using MatrixPtr = std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixDeleter>;
using LinearSolverPtr =
    std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, LinearSolverDeleter>;
using NonlinearSolverPtr =
    std::unique_ptr<std::remove_pointer_t<SUNNonlinearSolver>, NonlinearSolverDeleter>;
using CvodePtr = std::unique_ptr<void, CvodeDeleter>;

std::string flagName(long flag) {
  // CVodeGetReturnFlagName returns a malloc'ed string that the caller frees.
  char* name = CVodeGetReturnFlagName(flag);
  std::string result = name != nullptr ? name : "unknown CVODE flag";
  std::free(name);  // NOLINT(cppcoreguidelines-no-malloc): owned by us per the SUNDIALS docs
  return result;
}

void requireFiniteTime(const char* what, double t) {
  if (!std::isfinite(t)) {
    std::ostringstream os;
    os << "CVODE integrator: " << what << " = " << t << " (expected a finite time)";
    throw Error(os.str());
  }
}

// A direct SUNLinearSolver on Eigen's partial-pivoting LU of CVODE's dense Newton matrix
// I - gamma J. CVODE calls solve() once per vector: for the state and then for every sensitivity
// direction (nx + np of them per corrector iteration), so the triangular solves are most of a
// sensitivity integration's linear algebra; Eigen's are vectorised where SUNDIALS' reference
// dense kernels are scalar loops. Sized at construction: setup and solve do not allocate.
struct EigenLuContent {
  explicit EigenLuContent(Eigen::Index n) : lu(n), x(n) {}
  Eigen::PartialPivLU<Matrix> lu;
  Vector x;
  sunindextype last_flag = SUNLS_SUCCESS;
};

EigenLuContent& eigenLu(SUNLinearSolver S) { return *static_cast<EigenLuContent*>(S->content); }

SUNLinearSolver_Type eigenLuType(SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; }
SUNLinearSolver_ID eigenLuId(SUNLinearSolver) { return SUNLINEARSOLVER_CUSTOM; }
int eigenLuInitialize(SUNLinearSolver S) {
  eigenLu(S).last_flag = SUNLS_SUCCESS;
  return SUNLS_SUCCESS;
}
int eigenLuSetup(SUNLinearSolver S, SUNMatrix A) {
  EigenLuContent& c = eigenLu(S);
  const auto n = static_cast<Eigen::Index>(SM_ROWS_D(A));
  c.lu.compute(Eigen::Map<const Matrix>(SM_DATA_D(A), n, n));
  // A zero (or non-finite) pivot: recoverable, CVODE retries with a smaller step, as it does
  // for SUNDIALS' own dense solver.
  const auto pivots = c.lu.matrixLU().diagonal().cwiseAbs();
  c.last_flag = pivots.minCoeff() > 0.0 && pivots.allFinite() ? SUNLS_SUCCESS : SUNLS_LUFACT_FAIL;
  return static_cast<int>(c.last_flag);
}
int eigenLuSolve(SUNLinearSolver S, SUNMatrix, N_Vector x, N_Vector b, sunrealtype) {
  EigenLuContent& c = eigenLu(S);
  const Eigen::Index n = c.x.size();
  c.x.noalias() = c.lu.solve(Eigen::Map<const Vector>(N_VGetArrayPointer(b), n));
  Eigen::Map<Vector>(N_VGetArrayPointer(x), n) = c.x;
  c.last_flag = SUNLS_SUCCESS;
  return SUNLS_SUCCESS;
}
sunindextype eigenLuLastFlag(SUNLinearSolver S) { return eigenLu(S).last_flag; }
int eigenLuFree(SUNLinearSolver S) {
  if (S == nullptr) return SUNLS_SUCCESS;
  delete static_cast<EigenLuContent*>(S->content);
  S->content = nullptr;
  SUNLinSolFreeEmpty(S);
  return SUNLS_SUCCESS;
}

SUNLinearSolver makeEigenLuSolver(Eigen::Index n, SUNContext context) {
  SUNLinearSolver S = SUNLinSolNewEmpty(context);
  if (S == nullptr) return nullptr;
  S->ops->gettype = eigenLuType;
  S->ops->getid = eigenLuId;
  S->ops->initialize = eigenLuInitialize;
  S->ops->setup = eigenLuSetup;
  S->ops->solve = eigenLuSolve;
  S->ops->lastflag = eigenLuLastFlag;
  S->ops->free = eigenLuFree;
  S->content = new EigenLuContent(n);
  return S;
}

}  // namespace

struct CvodeIntegrator::Impl {
  Impl(OdeSystem& sys, const CvodeSettings& s);
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  void check(int flag, const char* call) const;
  void run(double t0, double t1, VectorRef x, const VectorCRef& p, bool sensitivities);
  [[noreturn]] void fail(int flag, double t_reached, double t0, double t1) const;
  void collectStats();
  void warmUp();
  int ism() const {
    return settings.sensitivity_method == SensitivityMethod::Staggered ? CV_STAGGERED
                                                                       : CV_SIMULTANEOUS;
  }
  /// J_x, J_p at (t, y); reuses the last evaluation when (t, y) did not change, because CVODES
  /// asks for the Newton matrix and the sensitivity right-hand side at the same point.
  void evaluateJacobians(double t, const double* y);
  /// Records the first non-finite entry of a callback output; false if there is one.
  bool finiteOutput(double t, const double* v, Eigen::Index n, const char* what);
  /// Return value for a non-finite output: recoverable (CVODE retries a smaller step) until the
  /// per-call budget is spent. Without the budget a system that is NaN beyond some time T makes
  /// CVODE creep towards T with ever smaller steps until max_steps.
  int recoverable() const { return nonfinite_count <= settings.max_nonfinite_retries ? 1 : -1; }

  static int rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* user);
  static int jacobian(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J, void* user,
                      N_Vector tmp1, N_Vector tmp2, N_Vector tmp3);
  static int sensitivityRhs(int ns, sunrealtype t, N_Vector y, N_Vector ydot, N_Vector* yS,
                            N_Vector* ySdot, void* user, N_Vector tmp1, N_Vector tmp2);
  static void errorHandler(int code, const char* module, const char* function, char* msg,
                           void* user);

  OdeSystem& system;
  CvodeSettings settings;
  int nx;
  int np;
  int ns;
  bool sensitivities_ready = false;
  bool use_jacobian;
  bool warming_up = false;        // callbacks return zeros: see warmUp()
  bool sensitivities_on = false;  // whether the current call integrates the sensitivities

  // Eigen memory that the serial N_Vectors wrap (declared before them: destroyed after them).
  Vector y_data;
  Matrix s_data;  // column i is sensitivity vector i: columns 0..nx-1 for x0, then p
  Vector p_data;
  Matrix J_x;
  Matrix J_p;
  Vector jac_y;      // point of the cached Jacobians
  Matrix s_work;     // the sensitivity vectors gathered (nx x ns), see sensitivityRhs
  Matrix sdot_work;  // their derivatives (nx x ns)
  double jac_t = std::numeric_limits<double>::quiet_NaN();
  bool jac_valid = false;

  // Per-call counters and failure information (fixed-size: filled without allocation).
  long rhs_count = 0;
  long jac_count = 0;
  long sens_count = 0;
  std::array<char, 512> message{};
  bool nonfinite = false;
  long nonfinite_count = 0;
  double nonfinite_t = 0.0;
  double nonfinite_value = 0.0;
  Eigen::Index nonfinite_index = 0;
  const char* nonfinite_what = "";
  std::exception_ptr callback_error;

  IntegratorStats total;
  IntegratorStats last;

  ContextPtr context;
  NVectorPtr y;
  std::vector<NVectorPtr> yS_owned;
  std::vector<N_Vector> yS;
  MatrixPtr A;
  LinearSolverPtr linear_solver;
  NonlinearSolverPtr corrector;  // fixed point only (Newton is CVODE's default)
  NonlinearSolverPtr sensitivity_corrector;
  CvodePtr cvode;  // declared last: freed first, before everything it refers to
};

CvodeIntegrator::Impl::Impl(OdeSystem& sys, const CvodeSettings& s)
    : system(sys), settings(s), nx(sys.nx()), np(sys.np()), ns(0), use_jacobian(false) {
  settings.validate();
  if (nx < 1) {
    throw Error("CVODE integrator: the ODE system has nx = " + std::to_string(nx) +
                " (expected at least 1 state)");
  }
  if (np < 0) {
    throw Error("CVODE integrator: the ODE system has np = " + std::to_string(np) +
                " (expected 0 or more parameters)");
  }
  ns = nx + np;
  use_jacobian = settings.use_jacobian && system.hasJacobians();
  y_data = Vector::Zero(nx);
  s_data = Matrix::Zero(nx, ns);
  p_data = Vector::Zero(np);
  J_x = Matrix::Zero(nx, nx);
  J_p = Matrix::Zero(nx, np);
  jac_y = Vector::Zero(nx);
  s_work = Matrix::Zero(nx, ns);
  sdot_work = Matrix::Zero(nx, ns);

  SUNContext raw_context = nullptr;
  if (SUNContext_Create(nullptr, &raw_context) != 0 || raw_context == nullptr) {
    throw Error("CVODE integrator: SUNContext_Create failed");
  }
  context.reset(raw_context);
  y.reset(N_VMake_Serial(nx, y_data.data(), context.get()));
  if (!y) throw Error("CVODE integrator: N_VMake_Serial failed");
  // Fused vector operations: CVODES then updates all sensitivity vectors in one call per
  // operation (N_VLinearCombinationVectorArray, ...) instead of one call per vector.
  check(N_VEnableFusedOps_Serial(y.get(), SUNTRUE), "N_VEnableFusedOps_Serial");

  cvode.reset(CVodeCreate(settings.method == CvodeMethod::Bdf ? CV_BDF : CV_ADAMS, context.get()));
  if (!cvode) throw Error("CVODE integrator: CVodeCreate failed");
  void* mem = cvode.get();
  // Installed first so that even set-up messages go into exceptions rather than to stderr.
  check(CVodeSetErrHandlerFn(mem, &Impl::errorHandler, this), "CVodeSetErrHandlerFn");
  check(CVodeInit(mem, &Impl::rhs, 0.0, y.get()), "CVodeInit");
  check(CVodeSetUserData(mem, this), "CVodeSetUserData");
  check(CVodeSStolerances(mem, settings.rtol, settings.atol), "CVodeSStolerances");
  check(CVodeSetMaxNumSteps(mem, settings.max_steps), "CVodeSetMaxNumSteps");
  if (settings.max_step_size > 0.0) {
    check(CVodeSetMaxStep(mem, settings.max_step_size), "CVodeSetMaxStep");
  }
  if (settings.max_order > 0) check(CVodeSetMaxOrd(mem, settings.max_order), "CVodeSetMaxOrd");
  if (settings.linear_solver_setup_frequency > 0) {
    check(CVodeSetLSetupFrequency(mem, settings.linear_solver_setup_frequency),
          "CVodeSetLSetupFrequency");
  }

  A.reset(SUNDenseMatrix(nx, nx, context.get()));
  if (!A) throw Error("CVODE integrator: SUNDenseMatrix failed");
  linear_solver.reset(settings.linear_solver == CvodeLinearSolver::EigenLu
                          ? makeEigenLuSolver(nx, context.get())
                          : SUNLinSol_Dense(y.get(), A.get(), context.get()));
  if (!linear_solver) throw Error("CVODE integrator: creating the dense linear solver failed");
  check(CVodeSetLinearSolver(mem, linear_solver.get(), A.get()), "CVodeSetLinearSolver");
  if (use_jacobian) check(CVodeSetJacFn(mem, &Impl::jacobian), "CVodeSetJacFn");
  if (settings.corrector == CvodeCorrector::FixedPoint) {
    corrector.reset(SUNNonlinSol_FixedPoint(y.get(), 0, context.get()));
    if (!corrector) throw Error("CVODE integrator: SUNNonlinSol_FixedPoint failed");
    check(CVodeSetNonlinearSolver(mem, corrector.get()), "CVodeSetNonlinearSolver");
  }
  if (settings.jacobian_evaluation_frequency > 0) {
    check(CVodeSetJacEvalFrequency(mem, settings.jacobian_evaluation_frequency),
          "CVodeSetJacEvalFrequency");
  }

  if (system.hasJacobians()) {
    yS_owned.reserve(static_cast<std::size_t>(ns));
    yS.reserve(static_cast<std::size_t>(ns));
    for (int i = 0; i < ns; ++i) {
      yS_owned.emplace_back(N_VMake_Serial(nx, s_data.col(i).data(), context.get()));
      if (!yS_owned.back()) throw Error("CVODE integrator: N_VMake_Serial failed");
      check(N_VEnableFusedOps_Serial(yS_owned.back().get(), SUNTRUE), "N_VEnableFusedOps_Serial");
      yS.push_back(yS_owned.back().get());
    }
    s_data.leftCols(nx).setIdentity();
    check(CVodeSensInit(mem, ns, ism(), &Impl::sensitivityRhs, yS.data()), "CVodeSensInit");
    if (settings.corrector == CvodeCorrector::FixedPoint) {
      const bool staggered = settings.sensitivity_method == SensitivityMethod::Staggered;
      sensitivity_corrector.reset(
          SUNNonlinSol_FixedPointSens(staggered ? ns : ns + 1, y.get(), 0, context.get()));
      if (!sensitivity_corrector)
        throw Error("CVODE integrator: SUNNonlinSol_FixedPointSens failed");
      check(staggered ? CVodeSetNonlinearSolverSensStg(mem, sensitivity_corrector.get())
                      : CVodeSetNonlinearSolverSensSim(mem, sensitivity_corrector.get()),
            "CVodeSetNonlinearSolverSens");
    }
    if (settings.sensitivity_tolerances == SensitivityTolerances::Estimated) {
      check(CVodeSensEEtolerances(mem), "CVodeSensEEtolerances");
    } else {
      std::vector<sunrealtype> atol_s(static_cast<std::size_t>(ns), settings.sensitivity_atol);
      check(CVodeSensSStolerances(mem, settings.sensitivity_rtol, atol_s.data()),
            "CVodeSensSStolerances");
    }
    check(CVodeSetSensErrCon(mem, settings.sensitivity_error_control ? SUNTRUE : SUNFALSE),
          "CVodeSetSensErrCon");
    check(CVodeSensToggleOff(mem), "CVodeSensToggleOff");
    sensitivities_ready = true;
  }
  warmUp();
}

void CvodeIntegrator::Impl::warmUp() {
  // CVODE allocates part of its memory lazily in the first CVode() call (cvLsInitialize clones
  // the Newton matrix). Integrating x' = 0 once here moves that allocation into the constructor
  // without evaluating the user's system at a made-up point; later calls then never allocate.
  void* mem = cvode.get();
  warming_up = true;
  y_data.setZero();
  // The warm-up is not the user's integration: a small max_steps (a legitimate setting for short
  // samples) must not make the constructor fail here.
  check(CVodeSetMaxNumSteps(mem, 100000), "CVodeSetMaxNumSteps");
  sunrealtype t_reached = 0.0;
  for (bool sens : {false, true}) {
    if (sens && !sensitivities_ready) continue;
    check(CVodeReInit(mem, 0.0, y.get()), "CVodeReInit");
    if (sens) {
      check(CVodeSensReInit(mem, ism(), yS.data()), "CVodeSensReInit");
    } else if (sensitivities_ready) {
      check(CVodeSensToggleOff(mem), "CVodeSensToggleOff");
    }
    check(CVodeSetStopTime(mem, 1.0), "CVodeSetStopTime");
    // One internal step is enough for CVODE's lazy set-up, whatever max_steps is.
    check(CVode(mem, 1.0, y.get(), &t_reached, CV_ONE_STEP), "CVode (warm-up)");
  }
  check(CVodeSetMaxNumSteps(mem, settings.max_steps), "CVodeSetMaxNumSteps");
  warming_up = false;
}

void CvodeIntegrator::Impl::check(int flag, const char* call) const {
  if (flag >= 0) return;
  std::ostringstream os;
  os << "CVODE integrator: " << call << " failed with " << flagName(flag);
  if (message[0] != '\0') os << " (" << message.data() << ")";
  throw Error(os.str());
}

void CvodeIntegrator::Impl::errorHandler(int, const char*, const char* function, char* msg,
                                         void* user) {
  // Keeps CVODE's message for the exception instead of letting it print to stderr.
  auto& self = *static_cast<Impl*>(user);
  std::snprintf(self.message.data(), self.message.size(), "%s: %s",
                function != nullptr ? function : "CVODE", msg != nullptr ? msg : "");
}

bool CvodeIntegrator::Impl::finiteOutput(double t, const double* v, Eigen::Index n,
                                         const char* what) {
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) {
      ++nonfinite_count;
      if (!nonfinite) {
        nonfinite = true;
        nonfinite_t = t;
        nonfinite_value = v[i];
        nonfinite_index = i;
        nonfinite_what = what;
      }
      return false;
    }
  }
  return true;
}

void CvodeIntegrator::Impl::evaluateJacobians(double t, const double* y_ptr) {
  Eigen::Map<const Vector> x(y_ptr, nx);
  if (jac_valid && t == jac_t && x == jac_y) return;
  jac_valid = false;
  ++jac_count;
  system.jacobians(t, x, p_data, J_x, J_p);
  jac_t = t;
  jac_y = x;
  jac_valid = true;
}

// Callback return values follow CVODE: 0 success, > 0 recoverable (CVODE retries with a smaller
// step, which is the right reaction to a model evaluated outside its domain), < 0 unrecoverable
// (an exception from the system: CVODE stops and the exception is rethrown to the caller).
int CvodeIntegrator::Impl::rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* user) {
  auto& self = *static_cast<Impl*>(user);
  if (self.warming_up) {
    N_VConst(0.0, ydot);
    return 0;
  }
  ++self.rhs_count;
  try {
    Eigen::Map<const Vector> x(N_VGetArrayPointer(y), self.nx);
    Eigen::Map<Vector> xdot(N_VGetArrayPointer(ydot), self.nx);
    self.system.rhs(t, x, self.p_data, xdot);
    return self.finiteOutput(t, xdot.data(), self.nx, "x'") ? 0 : self.recoverable();
  } catch (...) {
    self.callback_error = std::current_exception();
    return -1;
  }
}

int CvodeIntegrator::Impl::jacobian(sunrealtype t, N_Vector y, N_Vector, SUNMatrix J, void* user,
                                    N_Vector, N_Vector, N_Vector) {
  auto& self = *static_cast<Impl*>(user);
  if (self.warming_up) {
    SUNMatZero(J);
    return 0;
  }
  try {
    self.evaluateJacobians(t, N_VGetArrayPointer(y));
    if (!self.finiteOutput(t, self.J_x.data(), self.J_x.size(), "J_x")) {
      self.jac_valid = false;
      return self.recoverable();
    }
    // SUNDenseMatrix data is column-major nx x nx, like Eigen's default.
    Eigen::Map<Matrix>(SM_DATA_D(J), self.nx, self.nx) = self.J_x;
    return 0;
  } catch (...) {
    self.callback_error = std::current_exception();
    return -1;
  }
}

int CvodeIntegrator::Impl::sensitivityRhs(int ns, sunrealtype t, N_Vector y, N_Vector, N_Vector* yS,
                                          N_Vector* ySdot, void* user, N_Vector, N_Vector) {
  auto& self = *static_cast<Impl*>(user);
  if (self.warming_up) {
    for (int i = 0; i < ns; ++i) N_VConst(0.0, ySdot[i]);
    return 0;
  }
  ++self.sens_count;
  try {
    self.evaluateJacobians(t, N_VGetArrayPointer(y));
    if (!self.finiteOutput(t, self.J_x.data(), self.J_x.size(), "J_x") ||
        !self.finiteOutput(t, self.J_p.data(), self.J_p.size(), "J_p")) {
      self.jac_valid = false;
      return self.recoverable();
    }
    // One matrix product J_x [s_1 ... s_ns] instead of ns matrix-vector products: CVODE's
    // vectors are separate arrays, so they are gathered into and scattered from s_work.
    for (int i = 0; i < ns; ++i) {
      self.s_work.col(i) = Eigen::Map<const Vector>(N_VGetArrayPointer(yS[i]), self.nx);
    }
    self.sdot_work.noalias() = self.J_x * self.s_work;
    self.sdot_work.rightCols(self.np) += self.J_p;
    for (int i = 0; i < ns; ++i) {
      Eigen::Map<Vector>(N_VGetArrayPointer(ySdot[i]), self.nx) = self.sdot_work.col(i);
    }
    return 0;
  } catch (...) {
    self.callback_error = std::current_exception();
    return -1;
  }
}

void CvodeIntegrator::Impl::collectStats() {
  void* mem = cvode.get();
  IntegratorStats s;
  s.calls = 1;
  s.rhs_evaluations = rhs_count;
  s.jacobian_evaluations = jac_count;
  s.sensitivity_rhs_evaluations = sens_count;
  long value = 0;
  if (CVodeGetNumSteps(mem, &value) == CV_SUCCESS) s.steps = value;
  if (CVodeGetNumLinSolvSetups(mem, &value) == CV_SUCCESS) s.linear_solver_setups = value;
  if (CVodeGetNumErrTestFails(mem, &value) == CV_SUCCESS) s.error_test_failures = value;
  if (CVodeGetNumNonlinSolvIters(mem, &value) == CV_SUCCESS) s.nonlinear_iterations = value;
  if (CVodeGetNumNonlinSolvConvFails(mem, &value) == CV_SUCCESS) {
    s.nonlinear_convergence_failures = value;
  }
  if (sensitivities_on && CVodeGetSensNumNonlinSolvIters(mem, &value) == CV_SUCCESS) {
    s.sensitivity_nonlinear_iterations = value;
  }
  sunrealtype h = 0.0;
  if (CVodeGetLastStep(mem, &h) == CV_SUCCESS) s.last_step_size = h;
  int order = 0;
  if (CVodeGetLastOrder(mem, &order) == CV_SUCCESS) s.last_order = order;
  last = s;
  total.accumulate(s);
}

void CvodeIntegrator::Impl::fail(int flag, double t_reached, double t0, double t1) const {
  if (callback_error) {
    try {
      std::rethrow_exception(callback_error);
    } catch (const std::exception& e) {
      std::ostringstream os;
      os << "CVODE integrator: the ODE system threw at t = " << t_reached
         << " while integrating from t0 = " << t0 << " to t1 = " << t1 << ": " << e.what();
      throw Error(os.str());
    }
  }
  std::ostringstream os;
  os << "CVODE integrator: " << flagName(flag) << " at t = " << t_reached
     << " while integrating from t0 = " << t0 << " to t1 = " << t1;
  if (message[0] != '\0') os << " (" << message.data() << ")";
  if (nonfinite) {
    os << "; first non-finite output of the ODE system: " << nonfinite_what << "["
       << nonfinite_index << "] = " << nonfinite_value << " at t = " << nonfinite_t;
  }
  throw Error(os.str());
}

void CvodeIntegrator::Impl::run(double t0, double t1, VectorRef x, const VectorCRef& p,
                                bool with_sensitivities) {
  requireFiniteTime("t0", t0);
  requireFiniteTime("t1", t1);
  if (t1 < t0) {
    std::ostringstream os;
    os << "CVODE integrator: t1 = " << t1 << " is before t0 = " << t0 << " (expected t1 >= t0)";
    throw Error(os.str());
  }
  requireSize("CVODE integrator: state x", x.size(), nx);
  requireSize("CVODE integrator: parameters p", p.size(), np);
  requireFinite("CVODE integrator: state x", x);
  requireFinite("CVODE integrator: parameters p", p);

  rhs_count = 0;
  jac_count = 0;
  sens_count = 0;
  message[0] = '\0';
  nonfinite = false;
  nonfinite_count = 0;
  callback_error = nullptr;
  jac_valid = false;
  y_data = x;
  p_data = p;
  s_data.setZero();
  s_data.leftCols(nx).setIdentity();
  if (t1 == t0) {
    last = IntegratorStats{};
    last.calls = 1;
    total.accumulate(last);
    return;
  }

  void* mem = cvode.get();
  check(CVodeReInit(mem, t0, y.get()), "CVodeReInit");
  if (with_sensitivities) {
    check(CVodeSensReInit(mem, ism(), yS.data()), "CVodeSensReInit");
  } else if (sensitivities_ready) {
    check(CVodeSensToggleOff(mem), "CVodeSensToggleOff");
  }
  sensitivities_on = with_sensitivities;
  // 0 is CVODE's own estimate.
  check(CVodeSetInitStep(mem, std::min(settings.initial_step, t1 - t0)), "CVodeSetInitStep");
  // The stop time keeps CVODE from stepping past t1 (the system may not be defined there, e.g.
  // a held input that changes at t1) and makes x(t1) a step end rather than an interpolant.
  check(CVodeSetStopTime(mem, t1), "CVodeSetStopTime");

  sunrealtype t_reached = t0;
  const int flag = CVode(mem, t1, y.get(), &t_reached, CV_NORMAL);
  collectStats();
  if (flag < 0) fail(flag, t_reached, t0, t1);
  if (with_sensitivities) {
    check(CVodeGetSens(mem, &t_reached, yS.data()), "CVodeGetSens");
  }
  x = y_data;
}

CvodeIntegrator::CvodeIntegrator(OdeSystem& system, const CvodeSettings& settings)
    : impl_(std::make_unique<Impl>(system, settings)) {}

CvodeIntegrator::~CvodeIntegrator() = default;

int CvodeIntegrator::nx() const noexcept { return impl_->nx; }
int CvodeIntegrator::np() const noexcept { return impl_->np; }
const CvodeSettings& CvodeIntegrator::settings() const noexcept { return impl_->settings; }
bool CvodeIntegrator::supportsSensitivities() const noexcept { return impl_->sensitivities_ready; }

void CvodeIntegrator::integrate(double t0, double t1, VectorRef x, const VectorCRef& p) {
  impl_->run(t0, t1, x, p, false);
}

void CvodeIntegrator::integrateWithSensitivities(double t0, double t1, VectorRef x,
                                                 const VectorCRef& p, MatrixRef S_x,
                                                 MatrixRef S_p) {
  Impl& m = *impl_;
  if (!m.sensitivities_ready) {
    throw Error(
        "CVODE integrator: integrateWithSensitivities() needs an ODE system with analytic "
        "Jacobians (hasJacobians() is false)");
  }
  requireShape("CVODE integrator: S_x", S_x, m.nx, m.nx);
  requireShape("CVODE integrator: S_p", S_p, m.nx, m.np);
  m.run(t0, t1, x, p, true);
  S_x = m.s_data.leftCols(m.nx);
  S_p = m.s_data.rightCols(m.np);
}

const IntegratorStats& CvodeIntegrator::stats() const noexcept { return impl_->total; }
const IntegratorStats& CvodeIntegrator::lastCallStats() const noexcept { return impl_->last; }
void CvodeIntegrator::resetStats() noexcept {
  impl_->total = IntegratorStats{};
  impl_->last = IntegratorStats{};
}

bool sundialsAvailable() noexcept { return true; }

octane::IntegratorFactory cvodesIntegrator(CvodeSettings settings) {
  settings.validate();
  return [settings](OdeSystem& system) -> std::unique_ptr<Integrator> {
    return std::make_unique<CvodeIntegrator>(system, settings);
  };
}

}  // namespace octane::solvers
