#pragma once
/// @file
/// Direct multiple shooting: an OptimalControlProblem becomes an NlpProblem over
///
///   z = (x_0, u_0, x_1, u_1, ..., x_{N-1}, u_{N-1}, x_N [, T] [, p_free]),
///
/// with the input held over each interval and each interval integrated by any octane::Integrator
/// with forward sensitivities (octane/core/integrator.hpp), made once by the IntegratorFactory
/// passed to the constructor for the shooting ODE with parameters p = (u_k [, T] [, p_free]): RK4 with
/// exact sensitivities of the discrete map (octane::rk4Integrator(), the default, one substep) or
/// SUNDIALS CVODES (octane::solvers::cvodesIntegrator(), octane/solvers/sundials/cvode_integrator.hpp),
/// for instance. Constraints, per node k < N:
/// the OCP's general stage constraints at (x_k, u_k), then continuity
/// x_{k+1} - Phi(x_k, u_k [, T]) = 0; after the last node, the general terminal constraints at x_N.
/// StateBounds and InputBounds terms become hard variable bounds (state bounds on x_1..x_N, since
/// x_0 is fixed to the measured or given initial state; input bounds on u_0..u_{N-1}); terminal
/// StateBounds bound x_N.
///
/// Objective: sum_{k<N} l(x_k, u_k; r_k) + l_N(x_N; r_N) as in the OCP, with the references r_k
/// of setReferences() (zero until set), plus final_time_weight * T when the settings make the
/// final time free; plus the OCP's continuous-time terms: the Lagrange terms' integral and the
/// Mayer terms at (x_N, T). The Lagrange terms and the integral constraints are quadrature
/// states of the shooting ODE, restarted at zero on every interval and integrated with the states
/// by the same integrator (RK4: along its stages), so they are scaled by the interval length
/// (T / N when T is free); the integral constraints' rows follow the terminal constraints. A free
/// final time (the OCP's FreeFinalTime, or the settings' free_final_time) is handled by time
/// scaling: dx/dtau = T f(x, u) on tau in [0, 1] with N equal intervals, so T is one more variable
/// and its sensitivity comes from the same integration (one more sensitivity direction). With a
/// fixed final time each interval is ocp.dt() long.
///
/// The Jacobian pattern is declared once (dense blocks S_x, S_u, S_T, identity, g_x, g_u). The
/// Hessian of the Lagrangian is block diagonal per node (plus the T row): cost blocks are exact
/// (lxx, luu, lux); the integrator's and nonlinear constraints' second derivatives are central
/// differences of their exact first derivatives (finite_difference_hessian, on by default; off,
/// no Hessian is declared and Ipopt uses its limited-memory approximation), or left out
/// (constraint_curvature = false: Gauss-Newton). Integration time is
/// reported to the NLP statistics.
///
/// For MPC: setInitialState() changes the bounds fixing x_0, setReferences() the tracked
/// trajectory, shift() turns the previous solution (and its multipliers) into the warm start of
/// the next sample. The problem is only read: one OptimalControlProblem may serve several NLPs
/// and controllers at once.

#include <exception>
#include <memory>
#include <string>
#include <vector>

#include "octane/core/controller.hpp"
#include "octane/core/cost.hpp"
#include "octane/core/integrator.hpp"
#include "octane/core/nlp.hpp"
#include "octane/core/nlp_observer.hpp"
#include "octane/core/problem.hpp"

namespace octane::formulations {

/// How the shooting intervals are integrated is not a setting: it is the IntegratorFactory given
/// to MultipleShootingNlp. The finite-difference Hessian differentiates the integrator's
/// sensitivities, so with an adaptive integrator keep its tolerance well below hessian_step
/// (CVODES' default rtol 1e-10 vs 1e-5 is).
/// How the inputs vary over a shooting interval.
enum class InputInterpolation {
  PiecewiseConstant,  ///< u_k held over interval k (z holds u_0..u_{N-1})
  /// u linear from u_k to u_{k+1} over interval k, continuous (z holds u_0..u_N, u_N after x_N);
  /// input bounds hold at every u_k, so between them too. Open loop only (not for MPC or mesh
  /// continuation).
  PiecewiseLinear,
};

struct MultipleShootingSettings {
  InputInterpolation inputs = InputInterpolation::PiecewiseConstant;
  bool free_final_time = false;    ///< make T a variable (time scaling)
  double final_time_weight = 1.0;  ///< objective weight of T when free (>= 0)
  double min_final_time = 1e-3;    ///< bounds of T when free (0 < min <= max)
  double max_final_time = 1e3;
  double initial_final_time = 1.0;  ///< initial guess of T when free, within the bounds
  /// Declare a Hessian: exact cost blocks, central differences of exact sensitivities for the
  /// dynamics and nonlinear constraints (step hessian_step * max(1, |w|)).
  bool finite_difference_hessian = true;
  double hessian_step = 1e-5;
  /// With finite_difference_hessian: whether the Hessian includes the constraints' curvature
  /// (the multiplier-weighted second derivatives of the interval maps and of the nonlinear path
  /// constraints, by central differences: 2 (nx + nu) + 1 extra sensitivity integrations per
  /// interval and evaluation). false gives the Gauss-Newton Hessian: the cost blocks alone, as
  /// the costs provide them, and no extra integration. Exact for linear dynamics; for nonlinear
  /// ones Ipopt converges with it, usually more slowly per iteration count but far faster per
  /// second when the costs dominate the curvature (docs/nlp.md).
  bool constraint_curvature = true;
  /// Threads that integrate the shooting intervals of one evaluation in parallel (>= 1). Each
  /// thread has its own copy of the shooting ODE and its own integrator (the factory is called
  /// once per thread) and always takes the same contiguous block of intervals, so the result does
  /// not depend on timing; with an integrator that keeps nothing from one call to the next (RK4,
  /// CVODES with its defaults) it equals the one-thread result bit for bit. Pays when one
  /// interval's integration is expensive (CVODES with sensitivities); the finite-difference
  /// Hessian's integrations stay on the calling thread.
  int threads = 1;
  /// Throws octane::Error naming the field and what was expected.
  void validate() const;
};

class MultipleShootingNlp final : public NlpProblem {
 public:
  /// Borrows ocp (it must outlive this object; it is never modified). integrator makes the one
  /// integrator of the shooting intervals; empty means octane::rk4Integrator() (one RK4 step per
  /// interval). Throws octane::Error for invalid settings, an invalid OCP (ocp.validate()), or
  /// an integrator without sensitivities (naming it).
  MultipleShootingNlp(const OptimalControlProblem& ocp,
                      const MultipleShootingSettings& settings = {},
                      IntegratorFactory integrator = {});
  ~MultipleShootingNlp() override;

  int horizon() const noexcept { return N_; }
  int nx() const noexcept { return nx_; }
  int nu() const noexcept { return nu_; }
  /// True when T is a variable: the problem's FreeFinalTime, or (older form) the settings'
  /// free_final_time.
  bool freeFinalTime() const noexcept { return free_; }
  const MultipleShootingSettings& settings() const noexcept { return settings_; }

  /// Position of x_k (k = 0..N), u_k (k = 0..N-1; 0..N with piecewise-linear inputs) and T in z.
  int stateIndex(int k) const;
  int inputIndex(int k) const;
  int finalTimeIndex() const;
  /// Input nodes in z: N, or N + 1 with piecewise-linear inputs.
  int inputColumns() const;
  /// Position in z of the i-th free parameter (OptimalControlProblem::addFreeParameter order),
  /// after T.
  int parameterIndex(int i) const;
  int freeParameterCount() const noexcept { return npf_; }
  /// The free parameters' values in z, in their order.
  Vector freeParameters(const VectorCRef& z) const;
  /// Sets the free parameters' initial guess (within their bounds).
  void setParameterGuess(const VectorCRef& p);
  /// Rows of g: per node k < N, nodeRows() rows from k * nodeRows() (the general stage
  /// constraints, then the nx continuity rows); then the terminal constraints; then the
  /// integral constraints from integralRow().
  int nodeRows() const noexcept { return node_rows_; }
  int pathRows() const noexcept { return path_rows_; }
  int integralRow() const noexcept { return integral_row0_; }
  int integralRows() const noexcept { return integral_rows_; }

  /// The integrator of the shooting intervals (made by the factory given to the constructor).
  const Integrator& integrator() const noexcept { return *integrator_; }

  /// Fixes x_0 = x0 through its variable bounds (size nx, finite) and puts it in the guess.
  void setInitialState(const VectorCRef& x0);
  /// The references r_k the stage and terminal costs are evaluated with, until set again:
  /// X_ref is nx x (N+1) (node k in column k) or nx x 1 (held over the horizon), U_ref is nu x N
  /// or nu x 1. Throws octane::Error naming X_ref or U_ref for a wrong size or a non-finite
  /// entry (and then keeps the previous references). Never set: zero. Does not allocate.
  void setReferences(const MatrixCRef& X_ref, const MatrixCRef& U_ref);
  /// The references in use: nx x (N+1) and nu x N.
  const Matrix& stateReferences() const noexcept { return x_ref_; }
  const Matrix& inputReferences() const noexcept { return u_ref_; }
  /// Initial guess from a state trajectory X (nx x (N+1)), inputs U (nu x N; with piecewise-linear
  /// inputs also nu x (N+1), else u_N = u_{N-1}) and, when the final time is free, T. Checks sizes
  /// and finiteness.
  void setInitialTrajectory(const MatrixCRef& X, const MatrixCRef& U, double T = 0.0);
  /// Initial guess by simulating the held inputs U from x_0 (the current x_0 bound).
  void setInitialGuessBySimulation(const MatrixCRef& U, double T = 0.0);

  /// States (nx x (N+1)), inputs (nu x N, or nu x (N+1) with piecewise-linear inputs) and final
  /// time of a solution vector z.
  Matrix states(const VectorCRef& z) const;
  Matrix inputs(const VectorCRef& z) const;
  /// T when free, N * ocp.dt() otherwise.
  double finalTime(const VectorCRef& z) const;

  /// Shifts result (x and multipliers) one interval forward in place, repeating the last node,
  /// and makes the shifted x the initial guess: the warm start of the next MPC sample.
  void shift(NlpResult& result);

 protected:
  void doNewPoint(const VectorCRef& z) override;
  double doObjective(const VectorCRef& z) override;
  void doGradient(const VectorCRef& z, VectorRef grad) override;
  void doConstraints(const VectorCRef& z, VectorRef g) override;
  void doJacobianValues(const VectorCRef& z, VectorRef values) override;
  void doHessianValues(const VectorCRef& z, double sigma, const VectorCRef& lambda,
                       VectorRef values) override;
  std::string doVariableName(int i) const override;
  std::string doConstraintName(int i) const override;

 private:
  class ShootingOde;
  struct PathTerm {
    const ConstraintTerm* term;
    bool terminal;
    int row;         // first row of this term at node 0 (stage) or the terminal block
    int jac_offset;  // offset of its g_x block at node 0 (stage) or the terminal block
  };

  static int countVariables(const OptimalControlProblem& ocp, const MultipleShootingSettings& s);
  static int countConstraints(const OptimalControlProblem& ocp);
  void buildBoundsAndPattern();
  /// x(0) -> x(end) of one interval with parameters p, by the integrator.
  void flow(VectorRef x, const VectorCRef& p);
  void flowWithSensitivities(VectorRef x, const VectorCRef& p, MatrixRef S_x, MatrixRef S_p);
  void integrateValues(const VectorCRef& z);
  void integrateSensitivities(const VectorCRef& z);
  double intervalEnd() const;
  /// mayer_w_ = (x_N, T) of z.
  void mayerPoint(const VectorCRef& z);
  /// Row of the first integral constraint's quadrature in the augmented state.
  int integralStateRow() const;
  /// Column of the i-th free parameter among the integrator parameters (u, [T], p_free).
  int parameterColumn(int i) const;
  /// Position of T, or of the first free parameter, in z.
  int globalsIndex() const;
  /// G(w) = [S_x^T mu; S_p^T mu] of interval k's map at w = (x, u [, T]).
  void intervalAdjoint(const VectorCRef& w, const VectorCRef& mu, VectorRef G);
  /// G(w) = [g_x^T mu; g_u^T mu] of a path term at w = (x, u).
  void termAdjoint(std::size_t c, const VectorCRef& w, const VectorCRef& mu, VectorRef G);

  const OptimalControlProblem* ocp_;
  MultipleShootingSettings settings_;
  int N_;
  int nx_;
  int nu_;
  bool free_;    // T is a variable
  int npf_;      // free model parameters
  bool linear_;  // piecewise-linear inputs
  int nuw_;      // input entries among the integrator parameters: u_k [, u_{k+1}]
  int np_;       // integrator parameters: u, [T], the free model parameters
  double t_min_ = 0.0, t_max_ = 0.0, t_guess_ = 0.0;  // bounds and guess of a free T
  double t_weight_ = 0.0;  // objective weight of T (settings' free_final_time only)
  bool has_lagrange_ = false;
  bool has_mayer_ = false;
  int nq_ = 0;             // quadrature states after x: the Lagrange integrand, then integral rows
  int nxa_ = 0;            // nx + nq: the integrator's state
  int integral_row0_ = 0;  // first integral-constraint row of g
  int integral_rows_ = 0;
  std::vector<const ConstraintTerm*> integral_terms_;
  int node_vars_;  // nx + nu
  int node_rows_;  // general stage constraint rows + nx continuity rows
  int path_rows_;  // general stage constraint rows per node
  int jac_node_;   // Jacobian entries per node block
  std::vector<PathTerm> path_terms_;
  std::unique_ptr<ShootingOde> ode_;
  std::unique_ptr<Integrator> integrator_;
  /// Threads 1..threads-1 of the parallel interval integration (thread 0 uses ode_, integrator_,
  /// x_work_ and p_work_).
  struct Lane {
    std::unique_ptr<ShootingOde> ode;
    std::unique_ptr<Integrator> integrator;
    Vector x;
    Vector p;
  };
  std::vector<Lane> lanes_;
  std::vector<std::exception_ptr> lane_errors_;  // one per thread
  /// Integrates intervals [begin, end) of z on thread `lane` (values, or values and
  /// sensitivities into S_x_, S_p_), writing phi_.
  void integrateIntervals(const VectorCRef& z, int lane, int begin, int end, bool sensitivities);
  /// Runs integrateIntervals over all intervals on the configured threads.
  void integrateAll(const VectorCRef& z, bool sensitivities);
  Matrix x_ref_;  // nx x (N+1)
  Matrix u_ref_;  // nu x N
  std::unique_ptr<CostData> stage_data_;
  std::unique_ptr<CostData> terminal_data_;
  std::unique_ptr<CostData> mayer_data_;
  Vector mayer_w_;    // (x_N, T)
  Vector mayer_ref_;  // zero reference of the Mayer terms
  Vector zero_none_;  // the (empty) input of the Mayer terms
  std::vector<std::unique_ptr<ConstraintData>> constraint_data_;
  Vector zero_u_;
  Vector x_work_;
  Vector p_work_;
  Matrix phi_;  // nx x N: end states of the intervals
  Matrix S_x_;  // nx x (nx N)
  Matrix S_p_;  // nx x (np N)
  Matrix S_x_work_;
  Matrix S_p_work_;
  Vector w_work_;
  Vector G_plus_;
  Vector G_minus_;
  Matrix H_block_;        // (nx + np) square
  Matrix H_term_;         // (nx + nu) square
  Matrix H_node_;         // (nx + nu) square: the node block being assembled
  Matrix H_final_;        // nx square
  Matrix H_globals_;      // ([T,] p_free) square, summed over the intervals
  Matrix carry_uu_;       // piecewise-linear inputs: the previous interval's (u_k, u_k) block
  Matrix carry_globals_;  // and its ([T,] p_free) rows at u_k
  Vector w0_work_;        // nx + np
  Vector mu_work_;        // nx
  bool values_valid_ = false;
  bool sensitivities_valid_ = false;
};

}  // namespace octane::formulations
