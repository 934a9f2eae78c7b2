#pragma once
/// @file
/// The exact quasi-LPV realisation of the rover system (docs/qlpv.md, docs/system.md section 4):
///
///   ydot = A(rho) y + B(rho) u + d(rho),   z = C(rho) y + D(rho) u + z0(rho),
///
/// with y = (q, qdot) in R^40, u in R^20, z = Q (the 12 contact wrenches) and the scheduling
/// variable rho = y_s, a state of the system. The realisation is exact: at y = y_s it reproduces
/// RoverSystem::calc and the contact wrenches of RoverSystem::forwardDynamics to round-off. The
/// split is
///
///   A = [[0, I], [0, A_v(q_s, qdot_s)]]   (A_v qdot = every velocity-dependent term of qddot:
///                                          Baumgarte damping, Coriolis, centrifugal, gyroscopic,
///                                          Jdot qdot; A_v is affine in qdot_s)
///   B = [0; B_v(q_s)]                      (dqddot/du, exact: u enters affinely)
///   d = [0; d_v(q_s)]                      (qddot at qdot = 0, u = 0: gravity, Baumgarte position
///                                          term)
///
/// and likewise C = [0, C_v(q_s, qdot_s)], D(q_s), z0(q_s) for the contact wrenches. The
/// velocity-quadratic terms are factored by their time-derivative matrices (Christoffel-consistent
/// Coriolis matrix of each tree, Jdot of each grasp Jacobian, d/dt of the grasp maps), so that
/// A_v(q, qdot) qdot equals them exactly for every qdot when q_s = q, qdot_s = qdot.
///
/// discretise() holds u and rho over one sample dt and integrates the affine ODE with a truncated
/// exponential series of order p (scaling and squaring beyond a norm threshold), exploiting the
/// block structure [[0, I], [0, A_v]]: only 20 x 20 matrix functions are formed.

#include <array>
#include <memory>

#include "octane/core/qlpv.hpp"
#include "octane/core/types.hpp"
#include "octane/experiments/rover/system.hpp"

namespace octane::experiments {

/// How discretise() integrates the frozen affine system over one sample.
struct RoverQlpvSettings {
  /// Order p of the truncated series: exp(A_v h) is summed to (A_v h)^p / p! and its integrals to
  /// the same order, so the local error over one sample is O(dt^(p+1)) and the global error of a
  /// run O(dt^p). At least 1, at most 30.
  int series_order = 16;
  /// Scaling and squaring: the sample is halved until ||A_v dt / 2^s||_1 <= max_scaled_norm and
  /// the result squared back s times. Positive; infinity disables scaling. With the defaults the
  /// truncation is below 2^17/17! = 4e-10 relative in the worst case (1e-16 measured at
  /// dt = 0.01 s, where no squaring is needed).
  double max_scaled_norm = 2.0;

  /// Throws octane::Error naming the first invalid field.
  void validate() const;
};

class RoverQlpv;

/// Workspace of RoverQlpv: every intermediate with fixed sizes, made once (RoverQlpv::makeData);
/// evaluate() and discretise() never allocate. After a call its public blocks hold the structured
/// realisation (what the full outputs are assembled from), for users who exploit the structure.
struct RoverQlpvData final : QlpvData {
  explicit RoverQlpvData(const RoverQlpv& qlpv);

  std::unique_ptr<RoverSystemData> system;  ///< RoverSystem's workspace (KKT factorisation at rho)
  Eigen::Matrix<double, 20, 20> A_v;        ///< velocity block of A
  Eigen::Matrix<double, 20, 20> B_v;        ///< dqddot/du
  Eigen::Matrix<double, 20, 1> d_v;         ///< qddot at qdot = 0, u = 0
  Eigen::Matrix<double, 12, 20> C_v;        ///< velocity block of C
  Eigen::Matrix<double, 12, 20> D;          ///< dQ/du
  Eigen::Matrix<double, 12, 1> z0;          ///< Q at qdot = 0, u = 0
  /// Christoffel-consistent Coriolis matrix of each rover-arm tree (wheel spin included):
  /// C_i(q, qdot) qdot = c_i(q, qdot) - c_i(q, 0), dG_i/dt = C_i + C_i^T.
  std::array<Eigen::Matrix<double, 10, 10>, 2> coriolis;
  std::array<Eigen::Matrix<double, 10, 1>, 2> gravity;  ///< c_i(q, 0)
  std::array<Eigen::Matrix<double, 6, 10>, 2> J_dot;    ///< time derivative of each grasp Jacobian
  // Discretisation (after discretise): q+ = q + Phi1 qdot + Phi2 w, qdot+ = E qdot + Phi1 w,
  // w = B_v u + d_v.
  Eigen::Matrix<double, 20, 20> E;     ///< exp(A_v dt)
  Eigen::Matrix<double, 20, 20> Phi1;  ///< int_0^dt exp(A_v s) ds
  Eigen::Matrix<double, 20, 20> Phi2;  ///< int_0^dt int_0^s exp(A_v r) dr ds
  int squarings = 0;                   ///< scaling-and-squaring steps of the last discretise

  // Scratch (no meaning between calls).
  Eigen::Matrix<double, 20, 1> u_zero;
  Eigen::Matrix<double, 20, 20> X, P, T;
  std::array<Eigen::Matrix<double, 20, 20>, 7> powers;  ///< X^1..X^6 (Paterson-Stockmeyer)
  std::array<Eigen::Matrix<double, 10, 21>, 2> arm_rhs, arm_sol;
  Eigen::Matrix<double, 6, 11> load_rhs, load_sol;
  Eigen::Matrix<double, 12, 41> kkt_rhs, kkt_Q;
};

/// The exact quasi-LPV realisation of a RoverSystem (borrowed: it must outlive this object).
/// Immutable after construction; all evaluation state lives in RoverQlpvData.
///
/// As an octane::QlpvRealisation (the qLPV-NMPC's view): rho = x (nrho = 40, independent of u),
/// nz = 12 outputs, the contact wrenches Q_L, Q_R, which realise a problem's contact-wrench
/// ResidualCost; discretise() through the base class is the discretise() below.
class RoverQlpv final : public QlpvRealisation {
 public:
  static constexpr int kNx = RoverSystem::kNx;
  static constexpr int kNu = RoverSystem::kNu;
  static constexpr int kNq = RoverSystem::kNq;
  static constexpr int kNz = 12;

  /// Validates the settings (octane::Error if invalid).
  explicit RoverQlpv(const RoverSystem& system, const RoverQlpvSettings& settings = {});

  const RoverSystem& system() const noexcept { return system_; }
  const RoverQlpvSettings& settings() const noexcept { return settings_; }
  std::unique_ptr<RoverQlpvData> makeData() const;
  bool schedulesOnInput() const override { return false; }
  using QlpvRealisation::discretise;

  /// Continuous realisation at rho = rho_state (40): A (40x40), B (40x20), d (40), C (12x40),
  /// D (12x20), z0 (12). Exact: with rho_state = y, A y + B u + d = RoverSystem::calc(y, u) and
  /// C y + D u + z0 = the contact wrenches Q of forwardDynamics(y, u). Throws octane::Error for
  /// wrong sizes, a non-finite rho_state or a singular grasp configuration.
  void evaluate(const VectorCRef& rho_state, RoverQlpvData& data, MatrixRef A, MatrixRef B,
                VectorRef d, MatrixRef C, MatrixRef D, VectorRef z0) const;

  /// Discrete realisation over one sample dt with u held and rho frozen at rho_state:
  /// y+ = Ad y + Bd u + dd (Ad 40x40, Bd 40x20, dd 40) and the outputs at the sample,
  /// z_k = Cd y_k + Dd u_k + zd (Cd 12x40, Dd 12x20, zd 12; the continuous C, D, z0 at rho).
  /// Evaluates the continuous realisation itself. Throws octane::Error for wrong sizes, a
  /// non-finite rho_state or dt not positive and finite.
  void discretise(const VectorCRef& rho_state, double dt, RoverQlpvData& data, MatrixRef Ad,
                  MatrixRef Bd, VectorRef dd, MatrixRef Cd, MatrixRef Dd, VectorRef zd) const;

  /// The structured part of evaluate(): fills data.A_v, B_v, d_v, C_v, D, z0 (and coriolis,
  /// gravity, J_dot) only. Same checks as evaluate().
  void evaluateBlocks(const VectorCRef& rho_state, RoverQlpvData& data) const;
  /// The structured part of discretise(): data.E, Phi1, Phi2 over dt from data.A_v (call
  /// evaluateBlocks first). Throws octane::Error for dt not positive and finite.
  void discretiseBlocks(double dt, RoverQlpvData& data) const;

 protected:
  std::unique_ptr<QlpvData> doMakeData() const override;
  void doScheduling(const VectorCRef& x, const VectorCRef& u, VectorRef rho) const override;
  void doDiscretise(const VectorCRef& rho, double dt, QlpvData& data, MatrixRef A, MatrixRef B,
                    VectorRef c, MatrixRef C, MatrixRef D, VectorRef z0) const override;

 private:
  void treeTerms(int arm, RoverQlpvData& data) const;

  const RoverSystem& system_;
  RoverQlpvSettings settings_;
};

}  // namespace octane::experiments
