// The formulations agree where theory says they must (docs/architecture.md, "Equivalences"):
// - double integrator, quadratic cost, no active bound: finite-horizon LQR, the converged
//   qLPV-NMPC and DMS with Ipopt and with NLopt give the same first input to 1e-8;
// - the same with an active input bound: qLPV-NMPC and DMS-Ipopt agree to 1e-6;
// - cart-pole: the converged qLPV-NMPC plan (LinearisedQlpv, scheduling at the stage start) and
//   the DMS-Ipopt optimum of the same discrete problem (one RK4 step per interval) agree in cost
//   to 1e-6 relative.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "octane/core/qlpv.hpp"
#include "octane/core/reference.hpp"
#include "octane/formulations/lqr/lqr_controller.hpp"
#include "octane/formulations/multiple_shooting/multiple_shooting_controller.hpp"
#include "octane/formulations/multiple_shooting/multiple_shooting_nlp.hpp"
#include "octane/formulations/qlpv_mpc/qlpv_mpc.hpp"
#include "octane/models/simple/cart_pole.hpp"
#include "octane/models/simple/double_integrator.hpp"
#include "octane/solvers/ipopt/ipopt_solver.hpp"
#include "octane/solvers/nlopt/nlopt_solver.hpp"

namespace {

using octane::ConstantReference;
using octane::ControllerStats;
using octane::Matrix;
using octane::OptimalControlProblem;
using octane::SolveStatus;
using octane::Vector;
namespace of = octane::formulations;
namespace os = octane::solvers;

std::unique_ptr<OptimalControlProblem> doubleIntegratorProblem(
    const octane::models::DoubleIntegrator& model, double input_limit) {
  auto p = std::make_unique<OptimalControlProblem>(model, 10, 0.1);
  p->addStageCost(std::make_unique<octane::QuadraticStateCost>(
      "state", Matrix(Eigen::Vector2d(1.0, 0.5).asDiagonal()), 1));
  p->addStageCost(
      std::make_unique<octane::QuadraticInputCost>("input", 2, 0.1 * Matrix::Identity(1, 1)));
  p->addTerminalCost(std::make_unique<octane::QuadraticStateCost>(
      "terminal", Matrix(Eigen::Vector2d(5.0, 2.0).asDiagonal()), 1));
  if (std::isfinite(input_limit)) {
    p->addStageConstraint(std::make_unique<octane::InputBounds>(
        "force", 2, Vector::Constant(1, -input_limit), Vector::Constant(1, input_limit)));
  }
  return p;
}

of::QlpvMpcSettings tightQlpv() {
  of::QlpvMpcSettings s;
  s.tolerance = 1e-11;
  s.max_iterations = 50;
  s.qp.tol_stationarity = s.qp.tol_primal = s.qp.tol_complementarity = 1e-12;
  s.qp.tol_infeasibility = 1e-12;
  s.qp.max_iterations = 100;
  return s;
}

std::unique_ptr<octane::NlpSolver> tightIpopt() {
  os::IpoptSettings s;
  s.tolerance = 1e-12;
  s.constraint_tolerance = 1e-12;
  s.max_iterations = 500;
  return std::make_unique<os::IpoptSolver>(s);
}

std::unique_ptr<octane::NlpSolver> tightNlopt() {
  os::NloptSettings s;
  s.relative_f_tolerance = 0.0;  // stop on the step alone
  s.relative_x_tolerance = 1e-14;
  s.constraint_tolerance = 1e-12;
  s.max_evaluations = 5000;
  return std::make_unique<os::NloptSolver>(s);
}

/// The first input of a controller at x0 tracking the origin.
Vector firstInput(octane::Controller& c, const Vector& x0, const octane::ReferenceTrajectory& r,
                  SolveStatus* status = nullptr) {
  Vector u(c.nu());
  ControllerStats stats;
  c.reset(0.0, x0);
  c.computeInput(0.0, x0, r, u, stats);
  if (status != nullptr) *status = stats.status;
  return u;
}

TEST(Equivalence, DoubleIntegratorLqrQlpvAndDmsGiveTheSameFirstInput) {
  const octane::models::DoubleIntegrator model(1.0);
  auto problem = doubleIntegratorProblem(model, INFINITY);
  const ConstantReference origin(Vector::Zero(2), Vector::Zero(1));
  const Vector x0 = Eigen::Vector2d(1.0, -0.5);

  of::LqrSettings finite;
  finite.infinite_horizon = false;
  of::LqrController lqr(*problem, Vector::Zero(2), Vector::Zero(1), finite);
  const Vector u_lqr = firstInput(lqr, x0, origin);

  // RK4 is exact on the double integrator (its flow is a polynomial of degree 2 in dt), so the
  // realisation's discrete model is the LQR's zero-order hold.
  const octane::LinearisedQlpv qlpv(model);
  of::QlpvMpcController nmpc("qLPV-NMPC", *problem, qlpv, tightQlpv());
  SolveStatus status;
  const Vector u_qlpv = firstInput(nmpc, x0, origin, &status);
  EXPECT_EQ(status, SolveStatus::Success);

  of::MultipleShootingController ipopt("DMS-Ipopt", *problem, tightIpopt());
  const Vector u_ipopt = firstInput(ipopt, x0, origin, &status);
  EXPECT_EQ(status, SolveStatus::Success);
  of::MultipleShootingController nlopt("DMS-NLopt", *problem, tightNlopt());
  const Vector u_nlopt = firstInput(nlopt, x0, origin, &status);
  EXPECT_EQ(status, SolveStatus::Success);

  EXPECT_NEAR(u_qlpv(0), u_lqr(0), 1e-8);
  EXPECT_NEAR(u_ipopt(0), u_lqr(0), 1e-8);
  EXPECT_NEAR(u_nlopt(0), u_lqr(0), 1e-8);
  EXPECT_GT(std::abs(u_lqr(0)), 0.1);  // a real push, not a trivial zero
}

TEST(Equivalence, DoubleIntegratorWithActiveBoundsQlpvAndDmsIpoptAgree) {
  const octane::models::DoubleIntegrator model(1.0);
  auto problem = doubleIntegratorProblem(model, 0.5);
  const ConstantReference origin(Vector::Zero(2), Vector::Zero(1));
  const Vector x0 = Eigen::Vector2d(2.0, 0.0);
  const octane::LinearisedQlpv qlpv(model);
  of::QlpvMpcController nmpc("qLPV-NMPC", *problem, qlpv, tightQlpv());
  of::MultipleShootingController ipopt("DMS-Ipopt", *problem, tightIpopt());
  SolveStatus status;
  const Vector u_qlpv = firstInput(nmpc, x0, origin, &status);
  EXPECT_EQ(status, SolveStatus::Success);
  const Vector u_ipopt = firstInput(ipopt, x0, origin, &status);
  EXPECT_EQ(status, SolveStatus::Success);
  EXPECT_NEAR(u_qlpv(0), -0.5, 1e-9);  // the bound is active at the first stage
  EXPECT_NEAR(u_qlpv(0), u_ipopt(0), 1e-6);
  // The whole plans agree.
  const Matrix U_ipopt = ipopt.nlp().inputs(ipopt.lastResult().x);
  EXPECT_LT((nmpc.predictedInputs() - U_ipopt).cwiseAbs().maxCoeff(), 1e-6);
  int active = 0;
  for (Eigen::Index k = 0; k < U_ipopt.cols(); ++k) active += std::abs(U_ipopt(0, k)) > 0.5 - 1e-6;
  EXPECT_GE(active, 2);
}

TEST(Equivalence, CartPoleConvergedQlpvPlanHasTheDmsOptimalCost) {
  const octane::models::CartPole model;
  OptimalControlProblem problem(model, 25, 0.05);
  problem.addStageCost(std::make_unique<octane::QuadraticStateCost>(
      "state", Matrix(Eigen::Vector4d(10.0, 10.0, 1.0, 1.0).asDiagonal()), 1));
  problem.addStageCost(
      std::make_unique<octane::QuadraticInputCost>("force", 4, 0.1 * Matrix::Identity(1, 1)));
  problem.addTerminalCost(
      std::make_unique<octane::QuadraticStateCost>("terminal", 100.0 * Matrix::Identity(4, 4), 1));
  problem.addStageConstraint(std::make_unique<octane::InputBounds>(
      "force limit", 4, Vector::Constant(1, -4.0), Vector::Constant(1, 4.0)));
  const ConstantReference upright(Vector::Zero(4), Vector::Zero(1));
  const Vector x0 = Eigen::Vector4d(0.4, 0.3, 0.0, 0.0);

  const octane::LinearisedQlpv qlpv(model);  // one RK4 step per interval
  // The QP's Hessian holds the costs' curvature but not the dynamics' (weighted by the costates),
  // so the scheduling iteration converges linearly here: give it the iterations to reach 1e-11.
  of::QlpvMpcSettings settings = tightQlpv();
  settings.max_iterations = 300;
  of::QlpvMpcController nmpc("qLPV-NMPC", problem, qlpv, settings);
  SolveStatus status;
  (void)firstInput(nmpc, x0, upright, &status);
  ASSERT_EQ(status, SolveStatus::Success)
      << nmpc.schedulingIterations() << " QPs, change " << nmpc.finalChange();

  of::MultipleShootingController ipopt("DMS-Ipopt", problem, tightIpopt());  // RK4, 1 step
  (void)firstInput(ipopt, x0, upright, &status);
  ASSERT_EQ(status, SolveStatus::Success);
  // The same trajectory, not only the same cost.
  EXPECT_LT(
      (nmpc.predictedStates() - ipopt.nlp().states(ipopt.lastResult().x)).cwiseAbs().maxCoeff(),
      1e-6);

  // The qLPV plan, evaluated by the NLP: its cost and its continuity defects.
  of::MultipleShootingNlp& nlp = ipopt.nlp();
  Vector z = ipopt.lastResult().x;
  for (int k = 0; k <= 25; ++k) z.segment(nlp.stateIndex(k), 4) = nmpc.predictedStates().col(k);
  for (int k = 0; k < 25; ++k) z.segment(nlp.inputIndex(k), 1) = nmpc.predictedInputs().col(k);
  const double j_qlpv = nlp.objective(z);
  const double j_dms = ipopt.lastResult().objective;
  EXPECT_NEAR(j_qlpv, j_dms, 1e-6 * j_dms);
  Vector g(nlp.m());
  nlp.constraints(z, g);
  EXPECT_LT(g.cwiseAbs().maxCoeff(), 1e-8);  // continuity: the plan is a trajectory of RK4
  EXPECT_NEAR(std::abs(nmpc.predictedInputs()(0, 0)), 4.0, 1e-6);  // the bound binds
}

}  // namespace
