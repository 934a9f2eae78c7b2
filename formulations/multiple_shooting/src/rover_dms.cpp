#include "octane/formulations/rover_dms.hpp"

#include <algorithm>
#include <limits>
#include <sstream>

#include <Eigen/Eigenvalues>

#include "octane/core/error.hpp"
#include "octane/solvers/ipopt/ipopt_solver.hpp"
#include "octane/solvers/sundials/cvode_integrator.hpp"

namespace octane::formulations {

using models::multibody::RoverSystem;
using models::multibody::RoverSystemData;

namespace {

// The cost term's workspace: the model's own (forward dynamics, Q and its Jacobians) and W Q,
// W dQ/dy, W dQ/du, so that calcDiff does not allocate.
struct ContactWrenchData final : CostData {
  explicit ContactWrenchData(const RoverSystem& model)
      : CostData(RoverSystem::kNx, RoverSystem::kNu),
        model_data(model.makeData()),
        WQ(Vector::Zero(12)),
        W_dQ_dy(Matrix::Zero(12, RoverSystem::kNx)),
        W_dQ_du(Matrix::Zero(12, RoverSystem::kNu)) {}
  std::unique_ptr<RoverSystemData> model_data;
  Vector WQ;
  Matrix W_dQ_dy;
  Matrix W_dQ_du;
};

[[noreturn]] void fail(const std::string& field, const std::string& expected, double got) {
  std::ostringstream os;
  os << "RoverDmsCostSettings." << field << ": expected " << expected << ", got " << got;
  throw Error(os.str());
}

template <class F>
void nested(const std::string& prefix, F&& check) {
  try {
    check();
  } catch (const Error& e) {
    throw Error(prefix + ": " + e.what());
  }
}

}  // namespace

RoverContactWrenchCost::RoverContactWrenchCost(std::string name, const RoverSystem& model,
                                               const MatrixCRef& W)
    : CostTerm(std::move(name), RoverSystem::kNx, RoverSystem::kNu), model_(&model), W_(W) {
  requireShape("RoverContactWrenchCost W", W, 12, 12);
  requireFinite("RoverContactWrenchCost W", W);
  const double scale = std::max(1.0, W_.cwiseAbs().maxCoeff());
  if ((W_ - W_.transpose()).cwiseAbs().maxCoeff() > 1e-12 * scale) {
    throw Error("RoverContactWrenchCost W: expected a symmetric 12 x 12 matrix");
  }
  const double lambda_min = Eigen::SelfAdjointEigenSolver<Matrix>(W_).eigenvalues().minCoeff();
  if (lambda_min < -1e-12 * scale) {
    std::ostringstream os;
    os << "RoverContactWrenchCost W: expected positive semi-definite, smallest eigenvalue "
       << lambda_min;
    throw Error(os.str());
  }
}

std::unique_ptr<CostData> RoverContactWrenchCost::doMakeWorkspace() const {
  return std::make_unique<ContactWrenchData>(*model_);
}

void RoverContactWrenchCost::doCalc(const VectorCRef& x, const VectorCRef& u, const VectorCRef&,
                                    const VectorCRef&, CostData& d) const {
  auto& w = static_cast<ContactWrenchData&>(d);
  model_->calc(x, u, *w.model_data);
  const auto& Q = w.model_data->terms.Q;
  w.WQ.noalias() = W_ * Q;
  d.value = 0.5 * Q.dot(w.WQ);
}

void RoverContactWrenchCost::doCalcDiff(const VectorCRef& x, const VectorCRef& u,
                                        const VectorCRef&, const VectorCRef&, CostData& d) const {
  auto& w = static_cast<ContactWrenchData&>(d);
  RoverSystemData& m = *w.model_data;
  model_->calcDiff(x, u, m);
  const auto& Q = m.terms.Q;
  w.WQ.noalias() = W_ * Q;
  d.value = 0.5 * Q.dot(w.WQ);
  d.lx.noalias() = m.dQ_dy.transpose() * w.WQ;
  d.lu.noalias() = m.dQ_du.transpose() * w.WQ;
  // Gauss-Newton: the second derivatives of Q (weighted by W Q) are left out.
  w.W_dQ_dy.noalias() = W_ * m.dQ_dy;
  w.W_dQ_du.noalias() = W_ * m.dQ_du;
  d.lxx.noalias() = m.dQ_dy.transpose() * w.W_dQ_dy;
  d.luu.noalias() = m.dQ_du.transpose() * w.W_dQ_du;
  d.lux.noalias() = m.dQ_du.transpose() * w.W_dQ_dy;
}

void RoverDmsCostSettings::validate() const {
  if (horizon < 1) fail("horizon", "an integer >= 1", horizon);
  if (!(dt > 0.0) || !std::isfinite(dt)) fail("dt", "a finite interval > 0", dt);
  nested("RoverDmsCostSettings.tracking", [&] { tracking.validate(); });
  nested("RoverDmsCostSettings.effort", [&] { effort.validate(); });
  if (!(terminal_scale >= 0.0) || !std::isfinite(terminal_scale)) {
    fail("terminal_scale", "a finite factor >= 0", terminal_scale);
  }
  for (std::size_t j = 0; j < joint_torque_limit.size(); ++j) {
    const double v = joint_torque_limit[j];
    if (!std::isnan(v) && !(v > 0.0 && std::isfinite(v))) {
      fail("joint_torque_limit[" + std::to_string(j) + "]", "a finite limit > 0 (NaN: the model's)",
           v);
    }
  }
  if (!std::isnan(wheel_torque_limit) &&
      !(wheel_torque_limit > 0.0 && std::isfinite(wheel_torque_limit))) {
    fail("wheel_torque_limit", "a finite limit > 0 (NaN: the model's)", wheel_torque_limit);
  }
}

RoverDmsCostSettings RoverDmsCostSettings::fromQlpv(const RoverQlpvMpcSettings& s) {
  RoverDmsCostSettings c;
  c.horizon = s.horizon;
  c.dt = s.dt;
  c.tracking = s.tracking;
  c.effort = s.effort;
  c.terminal_scale = s.terminal_scale;
  c.joint_torque_limit = s.joint_torque_limit;
  c.wheel_torque_limit = s.wheel_torque_limit;
  return c;
}

std::unique_ptr<OptimalControlProblem> makeRoverDmsProblem(const RoverSystem& model,
                                                           const RoverDmsCostSettings& settings) {
  settings.validate();
  constexpr int nx = RoverSystem::kNx;
  constexpr int nu = RoverSystem::kNu;
  const auto& params = model.parameters();
  auto ocp = std::make_unique<OptimalControlProblem>(model, settings.horizon, settings.dt);

  // H over S in the paper's order: its wrench part weighs Q, the rest the inputs in u's order
  // (as RoverQlpvMpcController splits it).
  const Vector32 h = settings.effort.matrix().diagonal();
  Vector r_diag(nu);
  RoverAllocationEquations::inputFromEffort(h, r_diag);
  const Matrix K = settings.tracking.diagonal().asDiagonal();
  ocp->addStageCost(std::make_unique<QuadraticStateCost>("tracking", K, nu));
  ocp->addStageCost(std::make_unique<QuadraticInputCost>("effort", nx, Matrix(r_diag.asDiagonal())));
  const Matrix W = h.head<12>().asDiagonal();
  ocp->addStageCost(std::make_unique<RoverContactWrenchCost>("contact wrenches", model, W));
  ocp->addTerminalCost(std::make_unique<QuadraticStateCost>("terminal tracking", K, nu),
                       settings.terminal_scale);

  // Joint torque limits as input bounds (the rover wrenches are bounded through the wheels).
  const double inf = std::numeric_limits<double>::infinity();
  Vector lo = Vector::Constant(nu, -inf);
  Vector hi = Vector::Constant(nu, inf);
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 7; ++j) {
      const auto js = static_cast<std::size_t>(j);
      const double lim = std::isnan(settings.joint_torque_limit[js]) ? params.joint_torque_limit[js]
                                                                     : settings.joint_torque_limit[js];
      lo(10 * i + 3 + j) = -lim;
      hi(10 * i + 3 + j) = lim;
    }
  }
  ocp->addStageConstraint(std::make_unique<InputBounds>("joint torque limits", nx, lo, hi));

  // Wheel torques: the minimum-norm map is linear in M_i, so its columns are the torques of the
  // unit wrenches.
  const Eigen::Matrix<double, 4, 3> map = model.arm(0).drive().torqueMap();
  Matrix D = Matrix::Zero(8, nu);
  D.block<4, 3>(0, 0) = map;
  D.block<4, 3>(4, 10) = map;
  const double wheel =
      std::isnan(settings.wheel_torque_limit) ? params.wheel_torque_limit : settings.wheel_torque_limit;
  auto wheels = std::make_unique<LinearConstraint>("wheel torque limits", Matrix::Zero(8, nx), D,
                                                   Vector::Constant(8, -wheel),
                                                   Vector::Constant(8, wheel));
  std::vector<std::string> names;
  for (const char* side : {"L", "R"}) {
    for (int j = 1; j <= 4; ++j) names.push_back(std::string("wheel torque ") + side + std::to_string(j));
  }
  wheels->setRowNames(std::move(names));
  ocp->addStageConstraint(std::move(wheels));
  ocp->validate();
  return ocp;
}

void RoverDmsSettings::validate() const {
  cost.validate();
  nested("RoverDmsSettings.mpc", [&] { mpc.validate(); });
  requirePositive("RoverDmsSettings.tolerance", tolerance);
  requirePositive("RoverDmsSettings.warm_start_mu", warm_start_mu);
  if (max_iterations < 1) {
    throw Error("RoverDmsSettings.max_iterations: expected an integer >= 1, got " +
                std::to_string(max_iterations));
  }
}

IntegratorFactory RoverDmsSettings::defaultIntegrator() {
  solvers::CvodeSettings cvodes;
  cvodes.rtol = 1e-8;
  cvodes.atol = 1e-10;
  return solvers::cvodesIntegrator(cvodes);
}

namespace {

std::unique_ptr<MultipleShootingController> makeRoverMpc(const OptimalControlProblem& ocp,
                                                         const RoverDmsSettings& s) {
  auto ipopt = solvers::makeIpoptMpcSolvers(s.tolerance, s.max_iterations, s.warm_start_mu);
  return std::make_unique<MultipleShootingController>(
      "multiple-shooting MPC (" + ocp.dynamics().name() + ")", ocp, std::move(ipopt.cold), s.mpc,
      s.integrator ? s.integrator : RoverDmsSettings::defaultIntegrator(), std::move(ipopt.warm));
}

}  // namespace

RoverDmsController::RoverDmsController(std::string name, const RoverSystem& model,
                                       RoverDmsSettings settings)
    : Controller(std::move(name), RoverSystem::kNx, RoverSystem::kNu),
      settings_((settings.validate(), std::move(settings))),
      ocp_(makeRoverDmsProblem(model, settings_.cost)),
      mpc_(makeRoverMpc(*ocp_, settings_)) {}

RoverDmsController::~RoverDmsController() = default;

void RoverDmsController::doReset(double t0, const VectorCRef& x0) { mpc_->reset(t0, x0); }

void RoverDmsController::doComputeInput(double t, const VectorCRef& x,
                                        const ReferenceTrajectory& reference, VectorRef u,
                                        ControllerStats& stats) {
  mpc_->computeInput(t, x, reference, u, stats);
}

}  // namespace octane::formulations
