#pragma once
/// @file
/// The quasi-LPV NMPC for any model (docs/qlpv_mpc.md): per sample, an LTV QP over the problem's
/// horizon from a quasi-LPV realisation (octane/core/qlpv.hpp) at a scheduling trajectory,
/// solved by an LTV-QP backend (the structured Riccati interior point unless the settings name
/// another) and iterated on the scheduling.
///
/// What the problem's terms become in the QP (mapped once at construction, values per sample):
/// | problem term | QP |
/// | --- | --- |
/// | quadratic costs (CostTerm::isQuadratic) | Q, S, R copied once; q, r from the reference each sample |
/// | ResidualCost stage terms, 1/2 r^T W r | outputs z = C x + D u + z0 with weight W: the realisation's outputs when it has them (nz > 0), otherwise r linearised at the node of the previous iterate |
/// | other costs | second-order expansion at the node of the previous iterate (each iteration) |
/// | InputBounds / StateBounds | input and state bounds (stage state bounds hold at x_1..x_N, as in multiple shooting) |
/// | LinearConstraint terms | general rows G x + H u (equality terms: stage equalities E x + F u = f) |
/// | other constraints (nonlinear) | linearised at the node of the previous iterate (each iteration) |
/// | terminal costs and constraints | Q_N, q_N (residual and other terms by Gauss-Newton / second order), terminal bounds and rows |
///
/// Each sample: the references x_r(t + k dt), u_r(t + k dt) come from the harness reference; the
/// scheduling trajectory (Y, U) is the previous prediction shifted by one sample (its last state
/// extended by the last stage's dynamics), or, without one, the guess input (the fallback's, else
/// the reference input clipped to the bounds) held and rolled out through the realisation frozen
/// at the measured state (the first QP then built as QlpvMpcSettings::cold_start says). Then "build the QP at rho_k = rho(scheduling point of stage k), solve,
/// replace (Y, U) by the prediction" until the prediction changes by less than the tolerance
/// (converged mode) or once (real-time iteration).
///
/// With LinearisedQlpv and SchedulingPoint::Start, a converged sample is a KKT point of the
/// discrete nonlinear problem (the integrator's map) that multiple shooting solves with the same
/// integrator: the two agree to solver tolerance (tests/formulations/equivalence_test.cpp).

#include <array>
#include <exception>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "octane/core/controller.hpp"
#include "octane/core/cost.hpp"
#include "octane/core/problem.hpp"
#include "octane/core/qlpv.hpp"
#include "octane/solvers/qp/ltv_qp.hpp"
#include "octane/solvers/qp/qp_observer.hpp"
#include "octane/solvers/qp/qp_solver.hpp"
#include "octane/solvers/qp/riccati_ipm.hpp"

namespace octane::formulations {

/// How many scheduling iterations a sample runs.
enum class SchedulingMode {
  Converged,  ///< iterate until the prediction changes by less than tolerance, or max_iterations
  RealTimeIteration,  ///< one QP per sample on the shifted previous prediction ("rti")
};
std::string_view toString(SchedulingMode mode);

/// Where stage k's scheduling state is taken on the previous iterate (the input is always u_k).
enum class SchedulingPoint {
  Start,     ///< x_k: with LinearisedQlpv, the Newton-type expansion of the discrete map
  Midpoint,  ///< (x_k + x_{k+1}) / 2: second-order accurate for exact realisations (docs/qlpv.md)
};
std::string_view toString(SchedulingPoint point);

/// What the first QP of a cold sample (the first after a reset or a fallback) is built at.
enum class ColdStart {
  Frozen,   ///< every stage at rho(x, u_guess) of the measured state: an LTI MPC about x
  Rollout,  ///< each stage at its scheduling point on the guess input's rollout
};
std::string_view toString(ColdStart start);

struct QlpvMpcSettings {
  SchedulingMode mode = SchedulingMode::Converged;
  /// Frozen is the robust choice for linearised realisations (a rollout of an unstable
  /// linearisation can leave the region where it holds and lead the iteration to another fixed
  /// point); an exact realisation may prefer Rollout (a trajectory its model agrees with).
  ColdStart cold_start = ColdStart::Frozen;
  /// Converged mode: stop when the prediction (states, and inputs when the realisation schedules
  /// on them or terms are expanded at the nodes) changes by less than this in the max-norm (> 0).
  double tolerance = 1e-6;
  int max_iterations = 10;  ///< converged mode's cap on QPs per sample (>= 1)
  SchedulingPoint scheduling_point = SchedulingPoint::Start;
  /// Threads the stages' scheduling and discretisation run on (>= 1): each free thread takes the
  /// next stage and computes it on its own workspace, so the QP and every result are bit for bit
  /// the same for any number of threads. The realisation must allow concurrent calls on separate
  /// workspaces and give results that depend on its arguments alone, not on what a workspace
  /// computed before (octane's realisations do: they are immutable and their QlpvData holds
  /// scratch only). Pays when the discretisation is costly (a multibody model); a thread per
  /// free core at most.
  int threads = 1;
  /// The structured QP's settings: warm start on (shifted between samples, kept between
  /// scheduling iterations) and lifted by 1e-4, tolerances 1e-6, and the unconstrained and
  /// active-set checks on (away from the limits each QP is one Riccati solve, at the limits
  /// mostly one to three; docs/qp.md).
  solvers::QpSettings qp = [] {
    solvers::QpSettings s;
    s.warm_start = true;
    s.try_unconstrained = true;
    s.try_active_set = true;
    s.warm_start_push = 1e-4;
    s.tol_stationarity = 1e-6;
    s.tol_primal = 1e-6;
    s.tol_complementarity = 1e-6;
    return s;
  }();
  /// The QP backend, made once at construction with the QP's dimensions and `qp`; empty: the
  /// structured Riccati interior point (solvers::riccatiIpmSolverFactory()). Any
  /// solvers::LtvQpSolver serves, e.g. solvers::sparseKktIpmSolverFactory() (SuiteSparse; its
  /// solves may allocate). The allocation-free guarantee below holds for the Riccati backend.
  solvers::LtvQpSolverFactory qp_solver;
  /// Throws octane::Error naming the first invalid field ("QlpvMpcSettings.tolerance: ...").
  void validate() const;
};

/// The qLPV-NMPC controller. Borrows problem and realisation (they must outlive it; the problem
/// is never changed, so it may serve other controllers too) and owns the optional fallback.
/// Sized at construction; computeInput does not allocate (as long as the fallback does not).
///
/// A warm-started QP that does not return Success is solved once more from a cold start before
/// the sample counts as failed (coldRetries()). A scheduling iteration whose change is not
/// smaller than the previous one moves the schedule halfway to the new prediction instead of all
/// the way (dampedSteps()), which breaks the two-cycles a full-step iteration can fall into far
/// from its fixed point; converged iterations shrink the change and are never damped.
///
/// ControllerStats per sample: status Success (converged, or the RTI step), MaxIterations
/// (converged mode hit max_iterations; u_0 of the last QP is applied) or Fallback (a QP did not
/// return Success: the fallback controller's input is applied, or without one the previous
/// sample's input, or on the first sample the reference input clipped to the input bounds; the
/// next sample starts cold); iterations = QPs solved; residual = the final change of the
/// prediction (infinity when the first QP failed); timing.model = references, realisation and
/// term expansions, timing.solver = QP solves (and the fallback); detail (on a fallback) = the
/// failed QP's status and its constraint by name: the row of the infeasibility certificate, or
/// the row the last iterate violates most ("infeasible: input 'force' upper bound, stage 3").
///
/// With a solvers::QpObserver attached (setSolveObserver), the sample's last QP, its settings and
/// its result are handed over on a fallback and on the samples the observer wants (the harness
/// writes them to files that `octane replay` re-solves); without one, nothing is copied.
class QlpvMpcController final : public Controller {
 public:
  /// Throws octane::Error when the problem and the realisation do not fit together (sizes, a
  /// realisation with outputs that match no residual cost), on bad settings, or when the fallback
  /// has other sizes.
  QlpvMpcController(std::string name, const OptimalControlProblem& problem,
                    const QlpvRealisation& realisation, QlpvMpcSettings settings = {},
                    std::unique_ptr<Controller> fallback = nullptr);
  ~QlpvMpcController() override;

  const QlpvMpcSettings& settings() const noexcept { return settings_; }
  const OptimalControlProblem& problem() const noexcept { return *problem_; }
  const QlpvRealisation& realisation() const noexcept { return *realisation_; }
  /// nullptr without a fallback.
  const Controller* fallback() const noexcept { return fallback_.get(); }
  /// The QP backend's name ("riccati_ipm", "sparse_kkt_ipm", ...).
  std::string_view qpSolverName() const noexcept { return solver_->name(); }

  // What the last computeInput did.
  int schedulingIterations() const noexcept { return last_iterations_; }
  double finalChange() const noexcept { return last_change_; }
  /// Factorisations of the sample's QPs, summed (interior-point iterations and the checks',
  /// rejected ones included).
  int qpIterations() const noexcept { return last_qp_iterations_; }
  SolveStatus qpStatus() const noexcept { return last_qp_status_; }  ///< the sample's last QP
  bool usedFallback() const noexcept { return last_fallback_; }
  double modelTime() const noexcept { return last_model_time_; }    ///< s
  double solverTime() const noexcept { return last_solver_time_; }  ///< s

  // Counters since the last reset.
  int samples() const noexcept { return samples_; }
  int fallbacks() const noexcept { return fallbacks_; }
  int iterationCapHits() const noexcept { return cap_hits_; }
  /// Warm-started QPs that failed and were solved again from a cold start.
  int coldRetries() const noexcept { return cold_retries_; }
  /// Scheduling iterations whose change did not shrink and that moved halfway instead.
  int dampedSteps() const noexcept { return damped_steps_; }

  /// The prediction of the sample's last QP: states (nx x N+1, column 0 = the measured state)
  /// and inputs (nu x N). After a fallback, the failed QP's last iterate.
  const Matrix& predictedStates() const noexcept { return result_.x; }
  const Matrix& predictedInputs() const noexcept { return result_.u; }
  /// The scheduling variables rho_k (nrho x N) the last QP was built at.
  const Matrix& schedulingVariables() const noexcept { return rho_; }
  /// The state references x_r(t + k dt) of the last sample (nx x N+1).
  const Matrix& references() const noexcept { return x_ref_; }
  const solvers::LtvQp& qp() const noexcept { return qp_; }
  const solvers::QpResult& qpResult() const noexcept { return result_; }

 protected:
  void doReset(double t0, const VectorCRef& x0) override;
  void doComputeInput(double t, const VectorCRef& x, const ReferenceTrajectory& reference,
                      VectorRef u, ControllerStats& stats) override;
  /// A solvers::QpObserver receives the sample's last QP when it failed (after the cold retry)
  /// and on the samples it wants.
  void doSetSolveObserver(SolveObserver* observer) override;

 private:
  struct Term {
    const CostTerm* term;
    double weight;
    std::unique_ptr<CostData> data;
  };
  struct Residual {
    const ResidualCost* term;
    double weight;
    int row;  // first output row
    std::unique_ptr<CostData> data;
  };
  struct Row {
    const ConstraintTerm* term;
    int row;  // first general row, or first equality row when equality
    bool equality;
    std::unique_ptr<ConstraintData> data;
    /// The term as a LinearConstraint (rows set once); nullptr: linearised each iteration (a
    /// nonlinear term, or a term of another class).
    const LinearConstraint* linear;
  };
  struct Terms {
    std::vector<Term> quadratic;
    std::vector<Residual> residual;
    std::vector<Term> other;
  };

  static void collect(const CostSum& sum, double weight, Terms& terms, int& residual_rows);
  static solvers::LtvQpDimensions dimensions(const OptimalControlProblem& problem,
                                             const QlpvRealisation& realisation);
  void mapConstantData();
  void initialGuess(double t, const VectorCRef& x, const ReferenceTrajectory& reference);
  void shiftGuess(const VectorCRef& x);
  void setReferenceTerms();
  void buildStages();
  /// Scheduling and discretisation of stages [begin, end) on workspace `lane`.
  void discretiseStages(int lane, int begin, int end);
  void applyFallback(double t, const VectorCRef& x, const ReferenceTrajectory& reference,
                     VectorRef u);
  void writeFailureDetail() noexcept;

  const OptimalControlProblem* problem_;
  const QlpvRealisation* realisation_;
  QlpvMpcSettings settings_;
  std::unique_ptr<Controller> fallback_;
  std::unique_ptr<QlpvData> qlpv_data_;
  std::vector<std::unique_ptr<QlpvData>> lane_data_;  // threads - 1 more workspaces
  Matrix lane_x_sched_;                               // nx x threads: each lane's scheduling state
  std::vector<std::exception_ptr> lane_errors_;       // threads
  std::vector<int> lane_error_stage_;                 // threads: the stage of each lane's error
  Terms stage_terms_;
  Terms terminal_terms_;
  std::vector<Row> stage_rows_;
  std::vector<Row> terminal_rows_;
  bool outputs_from_realisation_ = false;
  bool watch_inputs_ = false;     // the change measure includes the inputs
  bool expand_at_nodes_ = false;  // residual, other or nonlinear terms depend on the iterate
  double dt_;
  int N_;

  solvers::LtvQp qp_;
  std::unique_ptr<solvers::LtvQpSolver> solver_;
  solvers::QpResult result_;
  Matrix Q_, S_, R_, W_;    // constant stage blocks of the quadratic and residual terms
  Matrix Q_N_;              // constant terminal block
  Matrix q_base_, r_base_;  // per-sample gradients of the quadratic terms (nx x N, nu x N)
  Vector q_N_base_;
  Matrix Y_;          // scheduling iterate, states (nx x N+1)
  Matrix U_;          // scheduling iterate, inputs (nu x N)
  Matrix rho_;        // nrho x N
  Matrix x_ref_;      // nx x N+1
  Matrix u_ref_;      // nu x N
  Vector u_scratch_;  // nu
  Vector u_guess_;    // nu
  Vector u_last_;     // nu: the last applied input
  Vector zero_x_, zero_u_;
  Vector tmp_x_, tmp_u_, tmp_g_;
  SolveObserver* observer_ = nullptr;
  solvers::QpObserver* qp_observer_ = nullptr;
  bool last_solve_warm_ = false;
  std::array<char, ControllerStats::kDetailSize> detail_{};  // the last sample's failure detail
  bool have_prediction_ = false;
  bool have_last_input_ = false;
  bool frozen_build_ = false;  // the next buildStages() schedules every stage at rho_.col(0)

  int last_iterations_ = 0;
  double last_change_ = 0.0;
  int last_qp_iterations_ = 0;
  SolveStatus last_qp_status_ = SolveStatus::Success;
  bool last_fallback_ = false;
  double last_model_time_ = 0.0;
  double last_solver_time_ = 0.0;
  int samples_ = 0;
  int fallbacks_ = 0;
  int cap_hits_ = 0;
  int cold_retries_ = 0;
  int damped_steps_ = 0;
};

}  // namespace octane::formulations
