#pragma once
/// @file
/// SUNDIALS CVODES behind octane's own types: variable-order, variable-step integration of an
/// octane::OdeSystem, x' = f(t, x, p), from t0 to t1, optionally with the forward sensitivities
/// S_x = dx(t1)/dx(t0) and S_p = dx(t1)/dp, all nx + np directions in one CVODES solve.
///
/// All SUNDIALS memory is allocated in the constructor; integrate() and
/// integrateWithSensitivities() re-initialise it (CVodeReInit) and do not allocate:
/// @code
///   octane::solvers::CvodeIntegrator cvode(system);   // system: an octane::OdeSystem
///   cvode.integrate(0.0, 0.01, x, p);                   // x: x(0) in, x(0.01) out
///   cvode.integrateWithSensitivities(0.0, 0.01, x, p, S_x, S_p);
/// @endcode
/// Failures (too many steps, repeated error-test or convergence failures, a right-hand side that
/// returns NaN) throw octane::Error naming CVODE's flag (e.g. CV_TOO_MUCH_WORK) and the time
/// reached. CVODE never prints to stderr: its messages are kept and put into the exception.
///
/// CvodeIntegrator implements octane::Integrator (octane/core/integrator.hpp); transcriptions take
/// it as an IntegratorFactory: `octane::solvers::cvodesIntegrator(settings)`. This header does not
/// include SUNDIALS' headers.

#include <memory>
#include <string>

#include "octane/core/integrator.hpp"
#include "octane/core/ode.hpp"
#include "octane/core/types.hpp"

namespace octane::solvers {

/// Whether this build has SUNDIALS. Without it (Debian's libsundials-dev missing at configure
/// time, or -DOCTANE_WITH_SUNDIALS=OFF) octane::sundials is a stub with the same interface:
/// settings validate as usual, and cvodesIntegrator() and constructing a CvodeIntegrator throw
/// octane::Error("CVODES integrator (cvodes): SUNDIALS is not available in this build of octane
/// ..."), so an experiment file asking for integrator = "cvodes" fails at load with that message,
/// and so does every experiment file (its plant is integrated by CVODES; PlantSimulator).
bool sundialsAvailable() noexcept;

/// Linear multistep family used by CVODE.
enum class CvodeMethod {
  Bdf,    ///< backward differentiation formulas, orders 1..5: stiff systems (default)
  Adams,  ///< Adams-Moulton, orders 1..12: smooth non-stiff systems
};

/// How the sensitivity equations are corrected together with the state (CVODES ism).
enum class SensitivityMethod {
  Staggered,     ///< CV_STAGGERED: the state corrector converges first, then all sensitivities
  Simultaneous,  ///< CV_SIMULTANEOUS: state and sensitivities in one nonlinear system
};

/// How each step's implicit corrector equations are solved (CVODE's nonlinear solver).
enum class CvodeCorrector {
  Newton,      ///< Newton iterations with the dense Newton matrix I - gamma J (stiff systems)
  FixedPoint,  ///< functional (fixed-point) iteration: no Jacobian, no linear solves; for
               ///< non-stiff systems with the Adams method. The sensitivities use it too.
};

/// The linear solver of the Newton corrector (dense, nx x nx).
enum class CvodeLinearSolver {
  SundialsDense,  ///< SUNDIALS' reference dense LU (SUNLinSol_Dense; the default)
  EigenLu,        ///< Eigen's partial-pivoting LU: vectorised triangular solves, 1.4x faster
                  ///< per sensitivity integration with 60 directions (benchmarks/RESULTS.md);
                  ///< the same steps, solutions equal to rounding
};

/// Which tolerances the sensitivity variables are measured with (when error control is on).
enum class SensitivityTolerances {
  Estimated,  ///< CVodeSensEEtolerances: rtol and atol of the state (unit parameter scales)
  Scalar,     ///< CVodeSensSStolerances with sensitivity_rtol and sensitivity_atol
};

/// Settings of CvodeIntegrator. validate() throws octane::Error naming the offending field.
struct CvodeSettings {
  CvodeMethod method = CvodeMethod::Bdf;
  CvodeCorrector corrector = CvodeCorrector::Newton;
  /// With the Newton corrector: CVODE solves with the Newton matrix once per corrector iteration
  /// for the state and once per sensitivity direction, so with many directions this is most of
  /// the linear algebra of a step.
  CvodeLinearSolver linear_solver = CvodeLinearSolver::SundialsDense;
  double rtol = 1e-10;         ///< relative tolerance (> 0)
  double atol = 1e-12;         ///< absolute tolerance (> 0), the same for every state
  long max_steps = 100000;     ///< internal steps allowed per call (>= 1); bounds the work
  double max_step_size = 0.0;  ///< largest internal step (0 = no limit)
  int max_order = 0;           ///< 0 = the method's maximum (5 BDF, 12 Adams)
  /// Non-finite outputs of the system (NaN/Inf in x', J_x, J_p) per call that CVODE may answer by
  /// retrying a smaller step (>= 0); one more and the call fails with CV_RHSFUNC_FAIL.
  int max_nonfinite_retries = 20;
  /// Newton iterations use the system's analytic Jacobian (SUNDenseMatrix + SUNLinSol_Dense)
  /// when it has one; false, or a system without one, uses CVODE's difference quotients.
  bool use_jacobian = true;
  SensitivityMethod sensitivity_method = SensitivityMethod::Staggered;
  bool sensitivity_error_control = true;  ///< include sensitivities in the local error test
  SensitivityTolerances sensitivity_tolerances = SensitivityTolerances::Estimated;
  double sensitivity_rtol = 1e-10;  ///< only with SensitivityTolerances::Scalar (> 0)
  double sensitivity_atol = 1e-12;  ///< only with SensitivityTolerances::Scalar (> 0)
  /// Steps between two Newton-matrix set-ups (CVodeSetLSetupFrequency, >= 0; 0 = CVODE's 20).
  /// 1 refactors I - gamma J every step: the sensitivity corrector, whose equations are linear,
  /// then converges in one iteration with the current Jacobian, which the sensitivity
  /// right-hand side evaluates at that point anyway (so the set-up costs one LU, no model call).
  long linear_solver_setup_frequency = 0;
  /// Steps between two Jacobian evaluations for the Newton matrix (CVodeSetJacEvalFrequency,
  /// >= 0; 0 = CVODE's 51).
  long jacobian_evaluation_frequency = 0;
  /// First internal step of a call (> 0), or 0 for CVODE's own estimate. Every call restarts
  /// CVODE at order 1 (the held input, and so the right-hand side, may jump at the start of an
  /// interval), so carrying the previous call's step here does not pay: with order 1 the larger
  /// step fails the error test (measured: more steps, benchmarks/RESULTS.md).
  double initial_step = 0.0;

  /// Throws octane::Error naming the setting ("CvodeSettings.rtol: ...") if any is out of range.
  void validate() const;
};

/// Counters of the integrator. CvodeIntegrator::stats() accumulates them over all calls since
/// construction (or resetStats()); lastCallStats() holds those of the most recent call.
struct IntegratorStats {
  long calls = 0;                        ///< integrate*/integrateWithSensitivities calls
  long steps = 0;                        ///< internal steps taken
  long rhs_evaluations = 0;              ///< calls of OdeSystem::rhs (incl. difference quotients)
  long jacobian_evaluations = 0;         ///< calls of OdeSystem::jacobians
  long sensitivity_rhs_evaluations = 0;  ///< calls of the (all-directions) sensitivity rhs
  long sensitivity_nonlinear_iterations = 0;  ///< corrector iterations of the sensitivities
  long linear_solver_setups = 0;              ///< Newton matrix factorizations
  long error_test_failures = 0;               ///< rejected steps (local error too large)
  long nonlinear_iterations = 0;              ///< Newton iterations
  long nonlinear_convergence_failures = 0;    ///< Newton failures (step retried smaller)
  double last_step_size = 0.0;                ///< size of the last internal step
  int last_order = 0;                         ///< method order of the last internal step

  /// Adds the counters of other (last_step_size and last_order are taken from other).
  void accumulate(const IntegratorStats& other);
};

/// CVODE(S) integrator for one OdeSystem of fixed size (nx, np).
class CvodeIntegrator final : public Integrator {
 public:
  /// Borrows system (it must outlive the integrator) and allocates all SUNDIALS memory.
  /// Throws octane::Error on bad settings or if SUNDIALS cannot be set up.
  explicit CvodeIntegrator(OdeSystem& system, const CvodeSettings& settings = {});
  ~CvodeIntegrator() override;
  CvodeIntegrator(const CvodeIntegrator&) = delete;
  CvodeIntegrator& operator=(const CvodeIntegrator&) = delete;

  std::string_view name() const noexcept override { return "cvodes"; }
  int nx() const noexcept override;
  int np() const noexcept override;
  const CvodeSettings& settings() const noexcept;
  /// Whether integrateWithSensitivities() is available (the system has analytic Jacobians).
  bool supportsSensitivities() const noexcept override;

  /// Integrates from t0 to t1 >= t0; x holds x(t0) on entry and x(t1) on return; p has size np.
  /// Does not allocate. Throws octane::Error for wrong sizes, non-finite input, t1 < t0, and on
  /// integration failure (CVODE's flag name and the time reached).
  void integrate(double t0, double t1, VectorRef x, const VectorCRef& p) override;

  /// As integrate(), and also S_x = dx(t1)/dx(t0) (nx x nx) and S_p = dx(t1)/dp (nx x np), all
  /// nx + np sensitivity directions in one CVODES solve with the analytic sensitivity right-hand
  /// side s_i' = J_x s_i + J_p e_i. Requires supportsSensitivities(). Does not allocate.
  void integrateWithSensitivities(double t0, double t1, VectorRef x, const VectorCRef& p,
                                  MatrixRef S_x, MatrixRef S_p) override;

  const IntegratorStats& stats() const noexcept;
  const IntegratorStats& lastCallStats() const noexcept;
  void resetStats() noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A factory of CvodeIntegrator with these settings, for transcriptions that take any integrator
/// (e.g. MultipleShootingNlp). Validates the settings in this call, so a bad setting is an
/// octane::Error naming it ("CvodeSettings.rtol: ...") before any integrator is made or any solve.
octane::IntegratorFactory cvodesIntegrator(CvodeSettings settings = {});

}  // namespace octane::solvers
