#pragma once
/// @file
/// The structured QP of linear time-varying MPC: dimensions fixed at construction, values filled
/// per iteration.
///
/// Over stages k = 0..N-1 with states x_0..x_N (x_0 = x0 fixed) and inputs u_0..u_{N-1}:
/// @code
///   min  sum_k  1/2 [x;u]^T [Q S^T; S R] [x;u] + q^T x + r^T u
///             + 1/2 (z_k - z_ref)^T W (z_k - z_ref),      z_k = Cz x + Dz u + ez
///        + 1/2 x_N^T Q_N x_N + q_N^T x_N
///   s.t. x_{k+1} = A x_k + B u_k + c                       (dynamics)
///        u_lb <= u_k <= u_ub                               (input bounds, every stage)
///        x_lb <= x_k <= x_ub          k = 1..N             (state bounds, if enabled)
///        d_lo <= G x_k + H u_k <= d_hi                     (general rows, e.g. output bounds)
///        E x_k + F u_k = f                                 (stage equalities)
///        d_lo <= G_N x_N <= d_hi                           (terminal rows)
/// @endcode
/// Infinite bounds (+-inf) mean "no bound" on that side. The output term is folded into the
/// stage cost by the solver (Q += Cz^T W Cz, S += Dz^T W Cz, R += Dz^T W Dz, q += Cz^T W (ez -
/// z_ref), r += Dz^T W (ez - z_ref)); bounds on outputs are general rows G = Cz, H = Dz with
/// d_lo/d_hi shifted by ez. State bounds of stage 0 are ignored since x_0 is fixed.

#include <cstddef>
#include <string>
#include <vector>

#include "octane/core/types.hpp"

namespace octane::solvers {

/// Sizes of an LtvQp; identical for every stage except the terminal one.
struct LtvQpDimensions {
  int N = 1;                  ///< horizon (number of stages with an input)
  int nx = 1;                 ///< states
  int nu = 1;                 ///< inputs
  int nz = 0;                 ///< outputs z with a tracking weight
  int ng = 0;                 ///< general two-sided rows per stage
  int ne = 0;                 ///< stage equality rows per stage (ne <= nu, F of full row rank)
  int ng_terminal = 0;        ///< general two-sided rows on x_N
  bool state_bounds = false;  ///< whether x_lb <= x_k <= x_ub rows exist
  /// Throws octane::Error naming the first field out of range.
  void validate() const;
  bool operator==(const LtvQpDimensions&) const = default;
};

/// Data of one stage k < N. All fields are sized by LtvQp's constructor; fill the values.
struct LtvQpStage {
  Matrix A, B;        ///< dynamics x_{k+1} = A x + B u + c  (nx x nx, nx x nu)
  Vector c;           ///< (nx)
  Matrix Q, S, R;     ///< cost Hessian blocks (nx x nx, nu x nx, nu x nu); zero by default
  Vector q, r;        ///< cost gradients (nx, nu)
  Matrix Cz, Dz;      ///< outputs z = Cz x + Dz u + ez  (nz x nx, nz x nu)
  Vector ez, z_ref;   ///< (nz)
  Matrix W;           ///< output weight (nz x nz), symmetric positive semidefinite
  Vector u_lb, u_ub;  ///< input bounds (nu); -inf / +inf by default
  Vector x_lb, x_ub;  ///< state bounds on x_k (nx, only if state_bounds; ignored for k = 0)
  Matrix G, H;        ///< general rows (ng x nx, ng x nu)
  Vector d_lo, d_hi;  ///< (ng); -inf / +inf by default
  Matrix E, F;        ///< stage equalities (ne x nx, ne x nu)
  Vector f;           ///< (ne)
};

/// Data of the terminal stage N.
struct LtvQpTerminal {
  Matrix Q;           ///< nx x nx
  Vector q;           ///< nx
  Vector x_lb, x_ub;  ///< bounds on x_N (nx, only if state_bounds)
  Matrix G;           ///< ng_terminal x nx
  Vector d_lo, d_hi;  ///< ng_terminal
};

/// Identifies one constraint row for diagnostics (see LtvQp::rowName).
struct QpRowId {
  enum class Kind { None, InputBound, StateBound, General, Equality, Dynamics };
  Kind kind = Kind::None;
  int stage = -1;
  int index = -1;      ///< row within its kind (input, state or row number)
  bool upper = false;  ///< which side of a two-sided row
};

/// The row a primal point violates most (see worstViolation).
struct QpViolation {
  QpRowId row;          ///< Kind::None when nothing is violated
  double amount = 0.0;  ///< by how much, in the row's units (>= 0)
};

/// The LTV-MPC QP. Dimensions are fixed at construction; values change per solve.
class LtvQp {
 public:
  /// Sizes every field; matrices are zero, bounds infinite, x0 zero. Throws octane::Error on bad
  /// dimensions.
  explicit LtvQp(const LtvQpDimensions& dims);

  const LtvQpDimensions& dims() const noexcept { return dims_; }
  LtvQpStage& stage(int k);
  const LtvQpStage& stage(int k) const;
  LtvQpTerminal& terminal() noexcept { return terminal_; }
  const LtvQpTerminal& terminal() const noexcept { return terminal_; }
  Vector& x0() noexcept { return x0_; }
  const Vector& x0() const noexcept { return x0_; }

  /// Sets the same dynamics / cost / input bounds on every stage (convenience for LTI problems).
  void setDynamics(const MatrixCRef& A, const MatrixCRef& B, const VectorCRef& c);
  void setStageCost(const MatrixCRef& Q, const MatrixCRef& S, const MatrixCRef& R);
  void setInputBounds(const VectorCRef& u_lb, const VectorCRef& u_ub);

  /// Optional names used by rowName (sizes nx, nu, ng, ng_terminal, ne; empty = numbers only).
  std::vector<std::string> state_names, input_names, row_names, terminal_row_names, equality_names;

  /// Human-readable name of a row, e.g. "input 'cart force' upper bound, stage 14" (numbered,
  /// "input 3 ...", without a name).
  std::string rowName(const QpRowId& row) const;
  /// The same text into out (cut to size - 1 characters, always terminated); returns its length.
  /// Does not allocate, so that a controller can name a failure inside its control loop.
  std::size_t writeRowName(const QpRowId& row, char* out, std::size_t size) const noexcept;

  /// Throws octane::Error naming the first field whose shape is wrong or whose value is NaN
  /// (bounds may be infinite, everything else must be finite).
  void validate() const;

  /// The constraint row the trajectory (x: nx x N+1, u: nu x N) violates most: dynamics (x_0 is
  /// compared with x0() too), stage equalities, input, state and general rows, terminal rows.
  /// Throws octane::Error on wrong sizes. For diagnostics: allocates nothing, but is not meant
  /// for a hot path.
  QpViolation worstViolation(const Matrix& x, const Matrix& u) const;

 private:
  LtvQpDimensions dims_;
  std::vector<LtvQpStage> stages_;
  LtvQpTerminal terminal_;
  Vector x0_;
};

}  // namespace octane::solvers
