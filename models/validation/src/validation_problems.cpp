#include "octane/models/validation/validation_problems.hpp"

#include <limits>
#include <numbers>

#include "octane/core/constraint.hpp"
#include "octane/core/error.hpp"
#include "octane/models/validation/goddard_rocket.hpp"
#include "octane/models/validation/robot_arm.hpp"

namespace octane::models {

LinearStateCost::LinearStateCost(std::string name, const VectorCRef& c, int nu)
    : CostTerm(std::move(name), static_cast<int>(c.size()), nu), c_(c) {}

void LinearStateCost::doCalc(const VectorCRef& x, const VectorCRef&, const VectorCRef&,
                             const VectorCRef&, CostData& d) const {
  d.value = c_.dot(x);
}

void LinearStateCost::doCalcDiff(const VectorCRef& x, const VectorCRef&, const VectorCRef&,
                                 const VectorCRef&, CostData& d) const {
  d.value = c_.dot(x);
  d.lx = c_;
  d.lu.setZero();
  d.lxx.setZero();
  d.luu.setZero();
  d.lux.setZero();
}

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

void requireIntervals(const char* problem, int intervals) {
  if (intervals < 1) {
    throw Error(std::string(problem) + ": intervals: expected an integer >= 1, got " +
                std::to_string(intervals));
  }
}
}  // namespace

ValidationProblem goddardRocketProblem(int N) {
  requireIntervals("goddardRocketProblem", N);
  auto model = std::make_unique<GoddardRocket>();
  const GoddardRocketParameters& q = model->parameters();
  ValidationProblem p;
  p.ocp = std::make_unique<OptimalControlProblem>(*model, N, 1.0 / N);
  p.ocp->addStageConstraint(std::make_unique<InputBounds>("thrust", 3, Vector::Constant(1, 0.0),
                                                          Vector::Constant(1, q.maxThrust())));
  p.ocp->addStageConstraint(std::make_unique<StateBounds>("state bounds",
                                                          Eigen::Vector3d(q.h0, 0.0, q.finalMass()),
                                                          Eigen::Vector3d(kInf, kInf, q.m0), 1));
  p.ocp->addTerminalConstraint(
      std::make_unique<StateBounds>("final mass", Eigen::Vector3d(-kInf, -kInf, q.finalMass()),
                                    Eigen::Vector3d(kInf, kInf, q.finalMass()), 1));
  p.ocp->addTerminalCost(
      std::make_unique<LinearStateCost>("final height", Eigen::Vector3d(-1.0, 0.0, 0.0), 1));
  p.x0 = Eigen::Vector3d(q.h0, q.v0, q.m0);
  // COPS's initial estimate: h = 1, v = tau (1 - tau), linear mass, half thrust, t_f = 1.
  p.X_guess.resize(3, N + 1);
  for (int k = 0; k <= N; ++k) {
    const double tau = static_cast<double>(k) / N;
    p.X_guess.col(k) << 1.0, tau * (1.0 - tau), (q.finalMass() - q.m0) * tau + q.m0;
  }
  p.U_guess = Matrix::Constant(1, N, q.maxThrust() / 2.0);
  p.T_guess = 1.0;
  p.min_final_time = 0.01;
  p.max_final_time = 1.0;
  p.final_time_weight = 0.0;
  p.quantity = "h_f";
  p.published_value = 1.01283;
  p.published_intervals = 400;
  p.value_is_final_time = false;
  p.model = std::move(model);
  return p;
}

ValidationProblem robotArmProblem(int N) {
  requireIntervals("robotArmProblem", N);
  auto model = std::make_unique<RobotArm>();
  const double pi = std::numbers::pi, L = model->parameters().length;
  ValidationProblem p;
  p.ocp = std::make_unique<OptimalControlProblem>(*model, N, 1.0 / N);
  p.ocp->addStageConstraint(std::make_unique<InputBounds>("torque", 6, Vector::Constant(3, -1.0),
                                                          Vector::Constant(3, 1.0)));
  Vector lo(6), hi(6);
  lo << 0.0, -pi, 0.0, -kInf, -kInf, -kInf;
  hi << L, pi, pi, kInf, kInf, kInf;
  p.ocp->addStageConstraint(std::make_unique<StateBounds>("arm bounds", lo, hi, 3));
  Vector xf(6);
  xf << 4.5, 2.0 * pi / 3.0, pi / 4.0, 0.0, 0.0, 0.0;
  p.ocp->addTerminalConstraint(std::make_unique<StateBounds>("final state", xf, xf, 3));
  // Minimum time is the whole objective (final_time_weight); the OCP still wants a cost term.
  p.ocp->addStageCost(std::make_unique<QuadraticInputCost>("none", 6, Matrix::Zero(3, 3)));
  p.x0.resize(6);
  p.x0 << 4.5, 0.0, pi / 4.0, 0.0, 0.0, 0.0;
  // COPS's initial estimate: theta = 2 pi / 3 tau^2, everything else at its boundary value.
  p.X_guess = p.x0.replicate(1, N + 1);
  for (int k = 0; k <= N; ++k) {
    const double tau = static_cast<double>(k) / N;
    p.X_guess(1, k) = 2.0 * pi / 3.0 * tau * tau;
  }
  p.U_guess = Matrix::Zero(3, N);
  p.T_guess = 1.0;
  p.min_final_time = 0.1;
  p.max_final_time = 50.0;
  p.final_time_weight = 1.0;
  p.quantity = "t_f";
  p.published_value = 9.14138;
  p.published_intervals = 200;
  p.value_is_final_time = true;
  p.model = std::move(model);
  return p;
}

}  // namespace octane::models
