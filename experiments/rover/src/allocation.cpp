#include "octane/experiments/rover/allocation.hpp"

#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include "octane/core/error.hpp"

namespace octane::experiments {

using namespace octane::formulations;  // stage-1 and allocation helpers

namespace {

// Offsets into S = (Q_L, Q_R, M_L, M_R, tau_L, tau_R).
constexpr int kQ = 0;
constexpr int kM = 12;
constexpr int kTau = 18;

double seconds(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

}  // namespace

RoverAllocationEquations::RoverAllocationEquations(const RoverSystem& model) : model_(&model) {
  E_.setZero();
  e_.setZero();
  grasp_.setZero();
  wrench_.setZero();
  effort_.setZero();
  u0_.setZero();
  for (auto& b : BinvJt_) b.setZero();
  for (int i = 0; i < 2; ++i) {
    E_.block<7, 7>(RoverSystem::jointTorque(i, 0), kTau + 7 * i).setIdentity();
    E_(RoverSystem::roverPose(i, 2), kM + 3 * i + 2) = 1.0;
  }
}

void RoverAllocationEquations::assemble(const VectorCRef& y, const VectorCRef& qdd,
                                        const RoverSystemData& d) {
  requireSize("RoverAllocationEquations::assemble y", y.size(), RoverSystem::kNx);
  requireSize("RoverAllocationEquations::assemble qdd", qdd.size(), RoverSystem::kNq);
  if (!qdd.allFinite()) requireFinite("RoverAllocationEquations::assemble qdd", qdd);
  if (!d.termsAt(y)) {
    throw Error(std::string("RoverAllocationEquations::assemble: the model terms in d ") +
                (d.terms_valid ? "were computed at another state than y" : "were never computed") +
                " (call model.computeTerms(y, d) first)");
  }
  const auto& t = d.terms;
  for (int i = 0; i < 2; ++i) {
    const auto si = static_cast<std::size_t>(i);
    const auto& a = t.arm[si];
    effort_.segment<10>(RoverSystem::armCoordinates(i)).noalias() =
        a.G * qdd.segment<10>(RoverSystem::armCoordinates(i));
    effort_.segment<10>(RoverSystem::armCoordinates(i)) += a.c;
    const double psi = y(RoverSystem::roverPose(i, 2));
    const double c = std::cos(psi), s = std::sin(psi);
    // Robot rows: B_i u_i - J_i^T Q_i = G_i qdd_i + c_i, B_i = blkdiag(R(psi), 1, I_7).
    E_.block<10, 6>(RoverSystem::armCoordinates(i), kQ + 6 * i) = -a.J.transpose();
    E_(RoverSystem::roverPose(i, 0), kM + 3 * i + 0) = c;
    E_(RoverSystem::roverPose(i, 0), kM + 3 * i + 1) = -s;
    E_(RoverSystem::roverPose(i, 1), kM + 3 * i + 0) = s;
    E_(RoverSystem::roverPose(i, 1), kM + 3 * i + 1) = c;
    e_.segment<10>(RoverSystem::armCoordinates(i)) =
        effort_.segment<10>(RoverSystem::armCoordinates(i));
    // u_i = B_i^-1 (effort_i + J_i^T Q_i), B_i^-1 = blkdiag(R(psi)^T, 1, I_7).
    Eigen::Matrix<double, 10, 6>& BJ = BinvJt_[si];
    BJ = a.J.transpose();
    const Eigen::Matrix<double, 1, 6> r0 = BJ.row(0), r1 = BJ.row(1);
    BJ.row(0) = c * r0 + s * r1;
    BJ.row(1) = -s * r0 + c * r1;
    auto u0 = u0_.segment<10>(RoverSystem::armInputs(i));
    u0 = effort_.segment<10>(RoverSystem::armCoordinates(i));
    const double g0 = u0(0), g1 = u0(1);
    u0(0) = c * g0 + s * g1;
    u0(1) = -s * g0 + c * g1;
    // Load rows: sum_i GammaT_i^T Q_i = Mt a_t + b_t.
    grasp_.block<6, 6>(0, 6 * i) = t.GammaT[si].transpose();
    E_.block<6, 6>(20, kQ + 6 * i) = grasp_.block<6, 6>(0, 6 * i);
  }
  // The load's acceleration implied by arm L's desired motion (the load hangs on grasp L).
  const auto& aL = t.arm[0];
  const Vector6 acc = aL.J * qdd.head<10>() + aL.Jdot_qdot;
  const Vector3 w = t.load_twist.head<3>();
  const Vector3 dw = acc.head<3>();
  const Vector3 r = aL.ee.p - t.load_pose.p;
  Vector6 load_acc;
  load_acc.head<3>() = dw;
  load_acc.tail<3>() = acc.tail<3>() - dw.cross(r) - w.cross(w.cross(r));
  wrench_.noalias() = t.Mt * load_acc;
  wrench_ += t.bt;
  e_.tail<6>() = wrench_;
}

void RoverAllocationEquations::effortFromWrenches(const Eigen::Matrix<double, 12, 1>& Q,
                                                  Vector32& S) const {
  S.head<12>() = Q;
  for (int i = 0; i < 2; ++i) {
    const Eigen::Matrix<double, 10, 1> ui =
        u0_.segment<10>(RoverSystem::armInputs(i)) +
        BinvJt_[static_cast<std::size_t>(i)] * Q.segment<6>(6 * i);
    S.segment<3>(kM + 3 * i) = ui.head<3>();
    S.segment<7>(kTau + 7 * i) = ui.tail<7>();
  }
}

void RoverAllocationEquations::inputFromEffort(const VectorCRef& S, VectorRef u) {
  requireSize("inputFromEffort S", S.size(), kNs);
  requireSize("inputFromEffort u", u.size(), 20);
  for (int i = 0; i < 2; ++i) {
    u.segment<3>(RoverSystem::roverWrench(i, 0)) = S.segment<3>(kM + 3 * i);
    u.segment<7>(RoverSystem::jointTorque(i, 0)) = S.segment<7>(kTau + 7 * i);
  }
}

void RoverAllocationEquations::effortFromInput(const VectorCRef& u, const VectorCRef& Q,
                                               VectorRef S) {
  requireSize("effortFromInput u", u.size(), 20);
  requireSize("effortFromInput Q", Q.size(), 12);
  requireSize("effortFromInput S", S.size(), kNs);
  S.head<12>() = Q;
  for (int i = 0; i < 2; ++i) {
    S.segment<3>(kM + 3 * i) = u.segment<3>(RoverSystem::roverWrench(i, 0));
    S.segment<7>(kTau + 7 * i) = u.segment<7>(RoverSystem::jointTorque(i, 0));
  }
}

namespace {

// S = S0 + T Q for the current sample (T's identity block on Q is set once).
void effortMap(const RoverAllocationEquations& eq, Eigen::Matrix<double, 32, 12>& T, Vector32& S0) {
  S0.setZero();
  const auto& u0 = eq.inputAtZeroWrench();
  for (int i = 0; i < 2; ++i) {
    const auto& BJ = eq.inputPerWrench()[static_cast<std::size_t>(i)];
    T.block<3, 6>(kM + 3 * i, 6 * i) = BJ.topRows<3>();
    T.block<7, 6>(kTau + 7 * i, 6 * i) = BJ.bottomRows<7>();
    S0.segment<3>(kM + 3 * i) = u0.segment<3>(RoverSystem::roverWrench(i, 0));
    S0.segment<7>(kTau + 7 * i) = u0.segment<7>(RoverSystem::jointTorque(i, 0));
  }
}

}  // namespace

StructuredOca::StructuredOca(const Matrix32& H) : H_(H) {
  requireFinite("StructuredOca H", H);
  if ((H - H.transpose()).cwiseAbs().maxCoeff() > 1e-12 * (1.0 + H.cwiseAbs().maxCoeff())) {
    throw Error("StructuredOca H: expected a symmetric matrix");
  }
  Eigen::LLT<Matrix32> llt(H);
  if (llt.info() != Eigen::Success)
    throw Error("StructuredOca H: expected a positive definite matrix");
  diagonal_ = (H - Matrix32(H.diagonal().asDiagonal())).cwiseAbs().maxCoeff() == 0.0;
  for (int i = 0; i < 2; ++i) {
    auto& hu = hu_[static_cast<std::size_t>(i)];  // weights of u_i = (M_i, tau_i)
    hu.head<3>() = H.diagonal().segment<3>(kM + 3 * i);
    hu.tail<7>() = H.diagonal().segment<7>(kTau + 7 * i);
  }
  T_.setZero();
  T_.topRows<12>().setIdentity();
  S0_.setZero();
  S_.setZero();
  Q_.setZero();
  Hr_.setZero();
  g_.setZero();
}

void StructuredOca::solve(const RoverAllocationEquations& eq) {
  if (diagonal_) {
    solveDiagonal(eq);
    return;
  }
  effortMap(eq, T_, S0_);
  // min 1/2 (S0 + T Q)^T H (S0 + T Q)  s.t.  G Q = w: reduced KKT by two Cholesky factors.
  HT_.noalias() = H_ * T_;
  Hr_.noalias() = T_.transpose() * HT_;
  g_.noalias() = HT_.transpose() * S0_;
  Hr_llt_.compute(Hr_);
  const auto& G = eq.graspMap();
  HrinvGt_ = G.transpose();
  Hr_llt_.solveInPlace(HrinvGt_);
  schur_.noalias() = G * HrinvGt_;
  schur_llt_.compute(schur_);
  Eigen::Matrix<double, 12, 1> Hinv_g = g_;
  Hr_llt_.solveInPlace(Hinv_g);
  Vector6 lambda = eq.loadWrench();
  lambda.noalias() += G * Hinv_g;
  schur_llt_.solveInPlace(lambda);
  Q_.noalias() = HrinvGt_ * lambda;
  Q_ -= Hinv_g;
  S_ = S0_;
  S_.noalias() += T_ * Q_;
}

// Diagonal H: Q_i only enters robot i's inputs, so T^T H T is block diagonal with one 6 x 6
// block per arm, H_Qi + (B_i^-1 J_i^T)^T H_ui (B_i^-1 J_i^T), and everything splits per arm.
void StructuredOca::solveDiagonal(const RoverAllocationEquations& eq) {
  const auto& G = eq.graspMap();
  const auto& u0 = eq.inputAtZeroWrench();
  schur_.setZero();
  Vector6 rhs = eq.loadWrench();
  for (int i = 0; i < 2; ++i) {
    const auto si = static_cast<std::size_t>(i);
    const auto& BJ = eq.inputPerWrench()[si];
    const Eigen::Matrix<double, 10, 1>& hu = hu_[si];
    const Eigen::Matrix<double, 10, 6> HBJ = hu.asDiagonal() * BJ;
    Eigen::Matrix<double, 6, 6> Hi;
    Hi.noalias() = BJ.transpose() * HBJ;
    Hi.diagonal() += H_.diagonal().segment<6>(6 * i);
    block_llt_[si].compute(Hi);
    Hr_.block<6, 6>(6 * i, 6 * i) = Hi;
    Eigen::Matrix<double, 6, 1> gi;
    gi.noalias() = HBJ.transpose() * u0.segment<10>(RoverSystem::armInputs(i));
    g_.segment<6>(6 * i) = gi;
    block_llt_[si].solveInPlace(gi);  // H_i^-1 g_i
    hinv_g_[si] = gi;
    Eigen::Matrix<double, 6, 6>& Xi = hinv_gt_[si];
    Xi = G.block<6, 6>(0, 6 * i).transpose();
    block_llt_[si].solveInPlace(Xi);  // H_i^-1 G_i^T
    schur_.noalias() += G.block<6, 6>(0, 6 * i) * Xi;
    rhs.noalias() += G.block<6, 6>(0, 6 * i) * gi;
  }
  schur_llt_.compute(schur_);
  schur_llt_.solveInPlace(rhs);  // lambda
  for (int i = 0; i < 2; ++i) {
    const auto si = static_cast<std::size_t>(i);
    Q_.segment<6>(6 * i).noalias() = hinv_gt_[si] * rhs;
    Q_.segment<6>(6 * i) -= hinv_g_[si];
  }
  eq.effortFromWrenches(Q_, S_);
}

void LeastSquaresAllocation::solve(const RoverAllocationEquations& eq) {
  const auto& G = eq.graspMap();
  const Eigen::Matrix<double, 6, 6> GGt = G * G.transpose();
  GGt_llt_.compute(GGt);
  Vector6 x = eq.loadWrench();
  GGt_llt_.solveInPlace(x);
  Q_.noalias() = G.transpose() * x;
  eq.effortFromWrenches(Q_, S_);
}

std::string_view toString(RoverAllocator allocator) {
  switch (allocator) {
    case RoverAllocator::LeastSquares:
      return "ls";
    case RoverAllocator::Oca:
      return "oca";
    case RoverAllocator::OcaBox:
      return "oca_box";
  }
  return "unknown";
}

void RoverAllocationWeights::validate() const {
  auto check = [](const std::string& name, double v) {
    if (!(v > 0.0) || !std::isfinite(v)) {
      std::ostringstream os;
      os << "RoverAllocationWeights." << name << ": expected a finite weight > 0, got " << v;
      throw Error(os.str());
    }
  };
  check("contact_moment", contact_moment);
  check("contact_force", contact_force);
  check("rover_force", rover_force);
  check("rover_moment", rover_moment);
  for (std::size_t j = 0; j < joint.size(); ++j)
    check("joint[" + std::to_string(j) + "]", joint[j]);
}

Matrix32 RoverAllocationWeights::matrix() const {
  Vector32 h;
  for (int i = 0; i < 2; ++i) {
    h.segment<3>(6 * i).setConstant(contact_moment);
    h.segment<3>(6 * i + 3).setConstant(contact_force);
    h.segment<2>(kM + 3 * i).setConstant(rover_force);
    h(kM + 3 * i + 2) = rover_moment;
    for (int j = 0; j < 7; ++j) h(kTau + 7 * i + j) = joint[static_cast<std::size_t>(j)];
  }
  return h.asDiagonal();
}

void RoverAllocationSettings::validate() const {
  stage1.validate();
  weights.validate();
  validateRoverLimits("RoverAllocationSettings", joint_torque_limit, wheel_torque_limit);
  qp.validate();
}

RoverAllocationController::RoverAllocationController(std::string name, const RoverSystem& model,
                                                     const LoadReference& reference,
                                                     RoverAllocationSettings settings)
    : Controller(std::move(name), RoverSystem::kNx, RoverSystem::kNu),
      model_(&model),
      settings_((settings.validate(), std::move(settings))),
      data_(model.makeData()),
      stage1_(model, reference, settings_.stage1),
      equations_(model),
      oca_(settings_.weights.matrix()),
      box_(12, 6, 22, settings_.qp) {
  resolveRoverLimits(model.parameters(), settings_.joint_torque_limit,
                     settings_.wheel_torque_limit);
  // Minimum-norm wheel torques are linear in the rover wrench (both rovers have the same wheels).
  const auto& map = model.arm(0).drive().torqueMap();
  if (map.rows() != 4) {
    throw Error("RoverAllocationController: expected rovers with 4 mecanum wheels, got " +
                std::to_string(map.rows()));
  }
  torque_map_ = map;
  C_box_.setZero();
  free_lb_.setConstant(-std::numeric_limits<double>::infinity());
  free_ub_.setConstant(std::numeric_limits<double>::infinity());
  S_.setZero();
}

bool RoverAllocationController::withinLimits(const Vector32& S) const {
  constexpr double tol = 1e-9;
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 7; ++j) {
      if (std::abs(S(kTau + 7 * i + j)) >
          settings_.joint_torque_limit[static_cast<std::size_t>(j)] + tol) {
        return false;
      }
    }
    const Eigen::Vector4d w = torque_map_ * S.segment<3>(kM + 3 * i);
    if (w.cwiseAbs().maxCoeff() > settings_.wheel_torque_limit + tol) return false;
  }
  return true;
}

void RoverAllocationController::clipToLimits(Vector32& S) const {
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 7; ++j) {
      const double lim = settings_.joint_torque_limit[static_cast<std::size_t>(j)];
      S(kTau + 7 * i + j) = std::clamp(S(kTau + 7 * i + j), -lim, lim);
    }
    // Scale the rover wrench so that its largest wheel torque meets the limit.
    const Eigen::Vector4d w = torque_map_ * S.segment<3>(kM + 3 * i);
    const double peak = w.cwiseAbs().maxCoeff();
    if (peak > settings_.wheel_torque_limit)
      S.segment<3>(kM + 3 * i) *= settings_.wheel_torque_limit / peak;
  }
}

std::string RoverAllocationController::boxRowName(int r) {
  const int arm = r / 11, k = r % 11;
  const std::string side = arm == 0 ? "L" : "R";
  if (k < 7) return "tau_" + side + " joint " + std::to_string(k + 1);
  return "wheel torque " + side + std::to_string(k - 6);
}

std::string RoverAllocationController::describeBox() const {
  std::ostringstream os;
  os << solvers::toString(box_.status());
  if (box_.status() == solvers::DenseQpStatus::Infeasible) {
    os << ": " << solvers::toString(box_.infeasibleReason());
    if (box_.infeasibleRow() >= 0) {
      os << " (the limit of " << boxRowName(static_cast<int>(box_.infeasibleRow())) << ", "
         << (box_.infeasibleSide() == solvers::BoundSide::Lower ? "lower" : "upper") << ")";
    }
  }
  os << ", " << box_.activeRowCount() << " limits active";
  return os.str();
}

// OCA-box over Q: the limits on tau_i = (u0_i + BJ_i Q_i)_tau and on the wheel torques
// torque_map (u0_i + BJ_i Q_i)_M are rows of Q; the load equations are the equalities.
void RoverAllocationController::solveBox() {
  const auto& u0 = equations_.inputAtZeroWrench();
  const double wheel = settings_.wheel_torque_limit;
  for (int i = 0; i < 2; ++i) {
    const auto& BJ = equations_.inputPerWrench()[static_cast<std::size_t>(i)];
    const int r = 11 * i;
    C_box_.block<7, 6>(r, 6 * i) = BJ.bottomRows<7>();
    C_box_.block<4, 6>(r + 7, 6 * i).noalias() = torque_map_ * BJ.topRows<3>();
    for (int j = 0; j < 7; ++j) {
      const double lim = settings_.joint_torque_limit[static_cast<std::size_t>(j)];
      lo_box_(r + j) = -lim - u0(RoverSystem::jointTorque(i, j));
      hi_box_(r + j) = lim - u0(RoverSystem::jointTorque(i, j));
    }
    const Eigen::Vector4d w0 = torque_map_ * u0.segment<3>(RoverSystem::roverWrench(i, 0));
    lo_box_.segment<4>(r + 7) = -Eigen::Vector4d::Constant(wheel) - w0;
    hi_box_.segment<4>(r + 7) = Eigen::Vector4d::Constant(wheel) - w0;
  }
  box_.solve(oca_.reducedHessian(), oca_.reducedGradient(), equations_.graspMap(),
             equations_.loadWrench(), free_lb_, free_ub_, C_box_, lo_box_, hi_box_);
  if (box_.status() != solvers::DenseQpStatus::Success) return;
  equations_.effortFromWrenches(box_.solution().head<12>(), S_);
}

void RoverAllocationController::doReset(double, const VectorCRef&) {
  box_.resetWarmStart();
  S_.setZero();
}

void RoverAllocationController::doComputeInput(double t, const VectorCRef& x,
                                               const ReferenceTrajectory&, VectorRef u,
                                               ControllerStats& stats) {
  const auto t0 = std::chrono::steady_clock::now();
  model_->computeTerms(x, *data_);
  const auto t1 = std::chrono::steady_clock::now();
  stage1_.compute(t, x, *data_, stage1_out_);
  equations_.assemble(x, stage1_out_.qdd, *data_);
  const auto t2 = std::chrono::steady_clock::now();
  stats.status = SolveStatus::Success;
  stats.iterations = 0;
  switch (settings_.allocator) {
    case RoverAllocator::LeastSquares:
      ls_.solve(equations_);
      S_ = ls_.solution();
      break;
    case RoverAllocator::Oca:
      oca_.solve(equations_);
      S_ = oca_.solution();
      break;
    case RoverAllocator::OcaBox: {
      oca_.solve(equations_);
      S_ = oca_.solution();
      box_ran_ = !withinLimits(S_);
      if (!box_ran_) break;
      solveBox();
      stats.iterations = box_.iterations();
      if (box_.status() != solvers::DenseQpStatus::Success) {
        // Documented fallback: OCA with every actuator clipped to its limit.
        S_ = oca_.solution();
        clipToLimits(S_);
        stats.status = SolveStatus::Fallback;
        stats.setDetail(describeBox());  // the limit at fault by name (failure path only)
      }
      break;
    }
  }
  const auto t3 = std::chrono::steady_clock::now();
  RoverAllocationEquations::inputFromEffort(S_, u);
  stats.residual = (equations_.E() * S_ - equations_.e()).cwiseAbs().maxCoeff();
  stats.timing.model = seconds(t0, t1) + seconds(t1, t2);
  stats.timing.solver = seconds(t2, t3);
}

}  // namespace octane::experiments
