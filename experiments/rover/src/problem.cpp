#include "octane/experiments/rover/problem.hpp"

#include <limits>
#include <sstream>

#include "octane/core/error.hpp"
#include "octane/experiments/rover/limits.hpp"

namespace octane::experiments {

namespace {

// The residual's workspace: the model's own (forward dynamics, Q and its Jacobians).
struct ContactWrenchData final : ResidualCostData {
  explicit ContactWrenchData(const RoverSystem& model)
      : ResidualCostData(RoverSystem::kNx, RoverSystem::kNu, 12), model_data(model.makeData()) {}
  std::unique_ptr<RoverSystemData> model_data;
};

}  // namespace

void RoverTrackingWeights::validate() const {
  const std::pair<const char*, double> fields[] = {{"rover_position", rover_position},
                                                   {"joint_position", joint_position},
                                                   {"rover_velocity", rover_velocity},
                                                   {"joint_velocity", joint_velocity}};
  for (const auto& [name, v] : fields) {
    if (!(v >= 0.0) || !std::isfinite(v)) {
      std::ostringstream os;
      os << "RoverTrackingWeights." << name << ": expected a finite weight >= 0, got " << v;
      throw Error(os.str());
    }
  }
}

Vector RoverTrackingWeights::diagonal() const {
  Vector k(RoverSystem::kNx);
  for (int arm = 0; arm < 2; ++arm) {
    for (int c = 0; c < 3; ++c) {
      k(RoverSystem::roverPose(arm, c)) = rover_position;
      k(RoverSystem::roverVelocity(arm, c)) = rover_velocity;
    }
    for (int j = 0; j < 7; ++j) {
      k(RoverSystem::jointAngle(arm, j)) = joint_position;
      k(RoverSystem::jointRate(arm, j)) = joint_velocity;
    }
  }
  return k;
}

RoverContactWrenchCost::RoverContactWrenchCost(std::string name, const RoverSystem& model,
                                               const MatrixCRef& W)
    : ResidualCost(std::move(name), RoverSystem::kNx, RoverSystem::kNu, W), model_(&model) {
  requireShape("cost '" + this->name() + "' weight W", W, 12, 12);
}

std::unique_ptr<CostData> RoverContactWrenchCost::doMakeWorkspace() const {
  return std::make_unique<ContactWrenchData>(*model_);
}

void RoverContactWrenchCost::doResidual(const VectorCRef& x, const VectorCRef& u, const VectorCRef&,
                                        const VectorCRef&, ResidualCostData& d) const {
  auto& w = static_cast<ContactWrenchData&>(d);
  model_->calc(x, u, *w.model_data);
  d.r = w.model_data->terms.Q;
}

void RoverContactWrenchCost::doResidualDiff(const VectorCRef& x, const VectorCRef& u,
                                            const VectorCRef&, const VectorCRef&,
                                            ResidualCostData& d) const {
  auto& w = static_cast<ContactWrenchData&>(d);
  RoverSystemData& m = *w.model_data;
  model_->calcDiff(x, u, m);
  d.r = m.terms.Q;
  d.r_x = m.dQ_dy;
  d.r_u = m.dQ_du;
}

void RoverProblemSettings::validate(const std::string& owner) const {
  auto fail = [&](const std::string& field, const std::string& expected, double got) {
    std::ostringstream os;
    os << owner << "." << field << ": expected " << expected << ", got " << got;
    throw Error(os.str());
  };
  auto nested = [&](const std::string& field, auto&& check) {
    try {
      check();
    } catch (const Error& e) {
      throw Error(owner + "." + field + ": " + e.what());
    }
  };
  if (horizon < 1) fail("horizon", "an integer >= 1", horizon);
  if (!(dt > 0.0) || !std::isfinite(dt)) fail("dt", "a finite sample time > 0", dt);
  nested("tracking", [&] { tracking.validate(); });
  nested("effort", [&] { effort.validate(); });
  if (!(terminal_scale >= 0.0) || !std::isfinite(terminal_scale)) {
    fail("terminal_scale", "a finite factor >= 0", terminal_scale);
  }
  validateRoverLimits(owner, joint_torque_limit, wheel_torque_limit);
}

std::unique_ptr<OptimalControlProblem> makeRoverProblem(const RoverSystem& model,
                                                        const RoverProblemSettings& settings) {
  settings.validate();
  constexpr int nx = RoverSystem::kNx;
  constexpr int nu = RoverSystem::kNu;
  std::array<double, 7> joint = settings.joint_torque_limit;
  double wheel = settings.wheel_torque_limit;
  resolveRoverLimits(model.parameters(), joint, wheel);
  auto ocp = std::make_unique<OptimalControlProblem>(model, settings.horizon, settings.dt);

  // H over S in the paper's order: its wrench part weighs Q, the rest the inputs in u's order.
  const Vector32 h = settings.effort.matrix().diagonal();
  Vector r_diag(nu);
  RoverAllocationEquations::inputFromEffort(h, r_diag);
  const Matrix K = settings.tracking.diagonal().asDiagonal();
  ocp->addStageCost(std::make_unique<QuadraticStateCost>("tracking", K, nu));
  ocp->addStageCost(
      std::make_unique<QuadraticInputCost>("effort", nx, Matrix(r_diag.asDiagonal())));
  const Matrix W = h.head<12>().asDiagonal();
  ocp->addStageCost(std::make_unique<RoverContactWrenchCost>("contact wrenches", model, W));
  ocp->addTerminalCost(std::make_unique<QuadraticStateCost>("terminal tracking", K, nu),
                       settings.terminal_scale);

  // Joint torque limits as input bounds (the rover wrenches are bounded through the wheels).
  const double inf = std::numeric_limits<double>::infinity();
  Vector lo = Vector::Constant(nu, -inf);
  Vector hi = Vector::Constant(nu, inf);
  for (int arm = 0; arm < 2; ++arm) {
    for (int j = 0; j < 7; ++j) {
      const double lim = joint[static_cast<std::size_t>(j)];
      lo(RoverSystem::jointTorque(arm, j)) = -lim;
      hi(RoverSystem::jointTorque(arm, j)) = lim;
    }
  }
  auto joints = std::make_unique<InputBounds>("joint torque limits", nx, lo, hi);
  std::vector<std::string> joint_names;
  for (const auto& name : model.inputNames()) joint_names.push_back(name + " limit");
  joints->setRowNames(std::move(joint_names));
  ocp->addStageConstraint(std::move(joints));

  // Wheel torques: the minimum-norm map is linear in M_i, so its columns are the torques of the
  // unit wrenches.
  const Eigen::Matrix<double, 4, 3> map = model.arm(0).drive().torqueMap();
  Matrix D = Matrix::Zero(8, nu);
  for (int arm = 0; arm < 2; ++arm) D.block<4, 3>(4 * arm, RoverSystem::roverWrench(arm, 0)) = map;
  auto wheels =
      std::make_unique<LinearConstraint>("wheel torque limits", Matrix::Zero(8, nx), D,
                                         Vector::Constant(8, -wheel), Vector::Constant(8, wheel));
  std::vector<std::string> names;
  for (const char* side : {"L", "R"}) {
    for (int j = 1; j <= 4; ++j)
      names.push_back(std::string("wheel torque ") + side + std::to_string(j));
  }
  wheels->setRowNames(std::move(names));
  ocp->addStageConstraint(std::move(wheels));
  ocp->validate();
  return ocp;
}

}  // namespace octane::experiments
