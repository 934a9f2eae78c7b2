#pragma once
/// @file
/// Stage 2 of the paper's two-stage controller on the rover system (docs/two_stage.md): the
/// allocation of the effort S = (Q_L, Q_R, M_L, M_R, tau_L, tau_R) in R^32 (eq 25) subject to
/// the 26 equations E S = e (20 robot dynamics, 6 load dynamics; eqs 24-32), and the three
/// allocators the paper compares, as closed-loop controllers:
///
/// - LS ("non-optimal"): the load wrench split by the unweighted pseudo-inverse of the grasp map
///   (no internal wrench), then each robot's inverse dynamics.
/// - OCA: min 1/2 S^T H S subject to E S = e. Solved exactly by eliminating the 20 robot rows
///   (they give M_i, tau_i as affine functions of Q_i) and solving the remaining 12-unknown,
///   6-equation KKT system by Cholesky factorisations (never an inverse). The general 32 x 26
///   solver (WeightedMinimumNormAllocation) gives the same S; tests check it.
/// - OCA-box: the same with the actuator limits as hard bounds: |tau_j| <= limit, and the
///   minimum-norm wheel torques (linear in M_i) within +-wheel limit. In the reduced variables Q
///   these are 22 two-sided rows, so it is solved exactly by solvers::DenseQpSolver with 12
///   unknowns, the 6 load equations and 22 rows (the same optimum as BoxAllocation over S
///   extended by the wheel torques; tests check it). When the OCA solution already meets every
///   limit it is the answer (no QP runs).

#include <array>
#include <string>

#include <Eigen/Cholesky>

#include "octane/core/controller.hpp"
#include "octane/experiments/rover/limits.hpp"
#include "octane/formulations/allocation/allocation.hpp"
#include "octane/experiments/rover/stage1.hpp"
#include "octane/experiments/rover/system.hpp"
#include "octane/solvers/dense_qp/dense_qp_solver.hpp"

namespace octane::experiments {

// The generic allocation vocabulary (octane/formulations/allocation.hpp).
using formulations::AllocationNames;
using formulations::AllocationStatus;
using formulations::BoxAllocation;
using formulations::MinimumNormSettings;
using formulations::WeightedMinimumNormAllocation;

using Vector32 = Eigen::Matrix<double, 32, 1>;
using Matrix32 = Eigen::Matrix<double, 32, 32>;

/// The allocation equations E S = e at one sample (eqs 24-32).
///
/// Rows 0-9: robot L, G_L qdd_L + c_L = B_L u_L - J_L^T Q_L; rows 10-19: robot R; rows 20-25: the
/// load, sum_i GammaT_i^T Q_i = Mt a_t + b_t, with the load acceleration a_t implied by arm L's
/// desired motion (the load pose is defined through grasp L).
class RoverAllocationEquations {
 public:
  static constexpr int kNs = 32;
  static constexpr int kNe = 26;

  explicit RoverAllocationEquations(const RoverSystem& model);

  /// Fills E, e and the grasp terms for state y and desired accelerations qdd (size 20).
  /// `d.terms` must hold model.computeTerms(y, d) (or a calc at y): otherwise octane::Error
  /// saying which (never computed, or at another state). Does not allocate.
  void assemble(const VectorCRef& y, const VectorCRef& qdd, const RoverSystemData& d);

  const Eigen::Matrix<double, kNe, kNs>& E() const noexcept { return E_; }
  const Eigen::Matrix<double, kNe, 1>& e() const noexcept { return e_; }
  /// Grasp map G = [GammaT_L^T, GammaT_R^T] (6 x 12): G Q is the wrench on the load at its CoM.
  const Eigen::Matrix<double, 6, 12>& graspMap() const noexcept { return grasp_; }
  /// The load wrench the grasps must supply, Mt a_t + b_t (moment; force, world axes).
  const Vector6& loadWrench() const noexcept { return wrench_; }
  /// G_i qdd_i + c_i per robot (the robot rows' right-hand side).
  const Eigen::Matrix<double, 20, 1>& robotEffort() const noexcept { return effort_; }
  /// B_i^-1 J_i^T per robot: u_i = B_i^-1 (effort_i + J_i^T Q_i).
  const std::array<Eigen::Matrix<double, 10, 6>, 2>& inputPerWrench() const noexcept {
    return BinvJt_;
  }
  /// B_i^-1 effort_i: the input of robot i when Q_i = 0.
  const Eigen::Matrix<double, 20, 1>& inputAtZeroWrench() const noexcept { return u0_; }

  /// The S whose robot rows hold exactly for the contact wrenches Q: M_i and tau_i from
  /// u_i = B_i^-1 (G_i qdd_i + c_i + J_i^T Q_i) at the current sample. Does not allocate.
  void effortFromWrenches(const Eigen::Matrix<double, 12, 1>& Q, Vector32& S) const;
  /// u = (M_L, tau_L, M_R, tau_R) from S = (Q_L, Q_R, M_L, M_R, tau_L, tau_R).
  static void inputFromEffort(const VectorCRef& S, VectorRef u);
  /// S from u and Q.
  static void effortFromInput(const VectorCRef& u, const VectorCRef& Q, VectorRef S);

 private:
  const RoverSystem* model_;
  Eigen::Matrix<double, kNe, kNs> E_;
  Eigen::Matrix<double, kNe, 1> e_;
  Eigen::Matrix<double, 6, 12> grasp_;
  Vector6 wrench_;
  Eigen::Matrix<double, 20, 1> effort_;
  Eigen::Matrix<double, 20, 1> u0_;
  std::array<Eigen::Matrix<double, 10, 6>, 2> BinvJt_;
};

/// Exact OCA through the structure of E (see the file comment): min 1/2 S^T H S s.t. E S = e.
class StructuredOca {
 public:
  /// H symmetric positive definite (32 x 32); throws octane::Error otherwise.
  explicit StructuredOca(const Matrix32& H);
  /// Solves at the equations' current sample; S in the paper's order. Does not allocate.
  void solve(const RoverAllocationEquations& eq);
  const Vector32& solution() const noexcept { return S_; }
  const Eigen::Matrix<double, 12, 1>& contactWrenches() const noexcept { return Q_; }
  const Matrix32& H() const noexcept { return H_; }
  /// The reduced problem of the last solve: min 1/2 Q^T Hr Q + g^T Q s.t. G Q = w.
  const Eigen::Matrix<double, 12, 12>& reducedHessian() const noexcept { return Hr_; }
  const Eigen::Matrix<double, 12, 1>& reducedGradient() const noexcept { return g_; }

 private:
  Matrix32 H_;
  bool diagonal_ = false;            // H diagonal: H T is a row scaling
  Eigen::Matrix<double, 32, 12> T_;  // S = S0 + T Q
  Vector32 S0_;
  Eigen::Matrix<double, 32, 12> HT_;
  Eigen::Matrix<double, 12, 12> Hr_;
  Eigen::LLT<Eigen::Matrix<double, 12, 12>> Hr_llt_;
  Eigen::Matrix<double, 12, 6> HrinvGt_;
  Eigen::Matrix<double, 6, 6> schur_;
  Eigen::LLT<Eigen::Matrix<double, 6, 6>> schur_llt_;
  Eigen::Matrix<double, 12, 1> g_;
  Eigen::Matrix<double, 12, 1> Q_;
  Vector32 S_;
  // Diagonal H: per-arm blocks.
  void solveDiagonal(const RoverAllocationEquations& eq);
  std::array<Eigen::Matrix<double, 10, 1>, 2> hu_;
  std::array<Eigen::LLT<Eigen::Matrix<double, 6, 6>>, 2> block_llt_;
  std::array<Eigen::Matrix<double, 6, 6>, 2> hinv_gt_;
  std::array<Eigen::Matrix<double, 6, 1>, 2> hinv_g_;
};

/// The least-squares split (LS): Q = G^T (G G^T)^-1 w, then u from inverse dynamics.
class LeastSquaresAllocation {
 public:
  /// Solves at the equations' current sample. Does not allocate.
  void solve(const RoverAllocationEquations& eq);
  const Vector32& solution() const noexcept { return S_; }
  const Eigen::Matrix<double, 12, 1>& contactWrenches() const noexcept { return Q_; }

 private:
  Eigen::LLT<Eigen::Matrix<double, 6, 6>> GGt_llt_;
  Eigen::Matrix<double, 12, 1> Q_;
  Vector32 S_;
};

/// Which allocator a RoverAllocationController uses.
enum class RoverAllocator { LeastSquares, Oca, OcaBox };
std::string_view toString(RoverAllocator allocator);

/// Weights of H = diag(...) over S (docs/system.md leaves them open; the defaults give H = I, the
/// paper's plain minimum norm). Each entry applies to every component of its kind.
struct RoverAllocationWeights {
  double contact_moment = 1.0;                       ///< N_L, N_R (per (N m)^2)
  double contact_force = 1.0;                        ///< F_L, F_R (per N^2)
  double rover_force = 1.0;                          ///< F_x, F_y of M_L, M_R
  double rover_moment = 1.0;                         ///< M_z of M_L, M_R
  std::array<double, 7> joint{1, 1, 1, 1, 1, 1, 1};  ///< tau_L, tau_R per joint
  /// Throws octane::Error naming the first non-positive or non-finite weight.
  void validate() const;
  /// H as a 32 x 32 diagonal matrix in the paper's order of S.
  Matrix32 matrix() const;
};

/// Settings of RoverAllocationController.
struct RoverAllocationSettings {
  RoverAllocator allocator = RoverAllocator::Oca;
  RoverStage1Settings stage1;
  RoverAllocationWeights weights;
  /// OCA-box's limits; defaults are the model's (RoverSystemParameters::joint_torque_limit,
  /// wheel_torque_limit) when left empty (NaN).
  std::array<double, 7> joint_torque_limit{NAN, NAN, NAN, NAN, NAN, NAN, NAN};
  double wheel_torque_limit = NAN;
  solvers::DenseQpSettings qp;  ///< OCA-box's QP
  void validate() const;
};

/// The two-stage controller: stage 1 (impedance + weighted IK) then LS, OCA or OCA-box.
///
/// Status per sample: Success; for OCA-box, Infeasible limits fall back to the OCA solution with
/// every torque clipped to its limit (status Fallback, documented in docs/two_stage.md), and an
/// iteration cap likewise. ControllerStats::iterations is the QP's active-set changes (OCA-box) and
/// residual is ||E S - e||_inf. Does not allocate in computeInput.
class RoverAllocationController final : public Controller {
 public:
  /// Borrows model and reference (they must outlive the controller).
  RoverAllocationController(std::string name, const RoverSystem& model,
                            const LoadReference& reference, RoverAllocationSettings settings = {});

  const RoverAllocationSettings& settings() const noexcept { return settings_; }
  /// What the last computeInput found (for tests and logging).
  const RoverStage1Output& stage1() const noexcept { return stage1_out_; }
  const RoverAllocationEquations& equations() const noexcept { return equations_; }
  /// The allocated S (paper order) and the predicted contact wrenches of the last sample.
  const Vector32& effort() const noexcept { return S_; }
  /// OCA-box's QP over Q (12 unknowns, 6 equations, 22 rows: joint torques L1..L7, wheel
  /// torques L1..L4, then R); its status, active rows and multipliers are those of the last QP.
  const solvers::DenseQpSolver& boxQp() const noexcept { return box_; }
  /// Whether the last step ran the QP (some limit was exceeded by OCA's solution).
  bool boxQpRan() const noexcept { return box_ran_; }
  /// One line for logs about the last OCA-box QP: status and, when infeasible, the limit by name
  /// (e.g. "infeasible: no allocation meets the limit of tau_R joint 3 (upper)"; allocates).
  std::string describeBox() const;
  /// Name of OCA-box row r ("tau_L joint 3", "wheel torque R2").
  static std::string boxRowName(int r);

 protected:
  void doReset(double t0, const VectorCRef& x0) override;
  void doComputeInput(double t, const VectorCRef& x, const ReferenceTrajectory& reference,
                      VectorRef u, ControllerStats& stats) override;

 private:
  bool withinLimits(const Vector32& S) const;
  void solveBox();
  void clipToLimits(Vector32& S) const;

  const RoverSystem* model_;
  RoverAllocationSettings settings_;
  std::unique_ptr<RoverSystemData> data_;
  RoverStage1 stage1_;
  RoverStage1Output stage1_out_;
  RoverAllocationEquations equations_;
  LeastSquaresAllocation ls_;
  StructuredOca oca_;
  Eigen::Matrix<double, 4, 3> torque_map_;  ///< min-norm wheel torques = torque_map M_i
  solvers::DenseQpSolver box_;
  bool box_ran_ = false;
  Eigen::Matrix<double, 22, 12> C_box_;
  Eigen::Matrix<double, 22, 1> lo_box_, hi_box_;
  Eigen::Matrix<double, 12, 1> free_lb_, free_ub_;
  Vector32 S_;
};

}  // namespace octane::experiments
