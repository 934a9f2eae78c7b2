// The generic qLPV-NMPC (formulations/qlpv_mpc) on the double integrator and the cart-pole, with
// the default realisation LinearisedQlpv: how each kind of problem term lands in the QP, the
// converged plan as a trajectory of the discrete model, RTI, residual and nonlinear terms, the
// fallbacks (with the failed constraint by name), the solve observer, errors, a problem shared by
// two controllers, and no allocation per sample (with an observer attached too).
#include "octane/formulations/qlpv_mpc/qlpv_mpc.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "octane/core/qlpv.hpp"
#include "octane/core/reference.hpp"
#include "octane/core/rk4.hpp"
#include "octane/models/simple/cart_pole.hpp"
#include "octane/models/simple/double_integrator.hpp"
#include "octane/solvers/sparse/sparse_kkt_ipm.hpp"
#include "octane/testing/allocation_counter.hpp"
#include "octane/testing/error_message.hpp"

namespace {

using octane::ConstantReference;
using octane::ControllerStats;
using octane::LinearisedQlpv;
using octane::Matrix;
using octane::OptimalControlProblem;
using octane::SolveStatus;
using octane::Vector;
using octane::VectorCRef;
using octane::VectorRef;
using octane::formulations::QlpvMpcController;
using octane::formulations::QlpvMpcSettings;
using octane::formulations::SchedulingMode;
using octane::testing::messageOf;

constexpr double kInf = std::numeric_limits<double>::infinity();

const octane::models::CartPole& cartPole() {
  static const octane::models::CartPole model;
  return model;
}

/// Cart-pole about upright with a force limit and a cart-position bound.
std::unique_ptr<OptimalControlProblem> cartPoleProblem(int N, double force_limit) {
  auto p = std::make_unique<OptimalControlProblem>(cartPole(), N, 0.05);
  p->addStageCost(std::make_unique<octane::QuadraticStateCost>(
      "state", Vector(Eigen::Vector4d(10.0, 10.0, 1.0, 1.0)).asDiagonal().toDenseMatrix(), 1));
  p->addStageCost(std::make_unique<octane::QuadraticInputCost>("force", 4, Matrix::Identity(1, 1)),
                  0.01);
  p->addTerminalCost(
      std::make_unique<octane::QuadraticStateCost>("terminal", 100.0 * Matrix::Identity(4, 4), 1));
  p->addStageConstraint(std::make_unique<octane::InputBounds>(
      "force limit", 4, Vector::Constant(1, -force_limit), Vector::Constant(1, force_limit)));
  Vector lo = Vector::Constant(4, -kInf), hi = Vector::Constant(4, kInf);
  lo(0) = -2.0;
  hi(0) = 2.0;
  p->addStageConstraint(std::make_unique<octane::StateBounds>("rail", lo, hi, 1));
  return p;
}

const ConstantReference& upright() {
  static const ConstantReference r(Vector::Zero(4), Vector::Zero(1));
  return r;
}

Vector tilted() { return Vector(Eigen::Vector4d(0.3, 0.25, 0.0, 0.0)); }

/// x_{k+1} - Phi(x_k, u_k) over the plan, Phi the RK4 map over dt with one step.
double dynamicsDefect(const Matrix& X, const Matrix& U, double dt) {
  const LinearisedQlpv qlpv(cartPole());
  auto data = qlpv.makeData();
  Matrix A(4, 4), B(4, 1), C(0, 4), D(0, 1);
  Vector c(4), z0(0), rho(5);
  double worst = 0.0;
  for (Eigen::Index k = 0; k < U.cols(); ++k) {
    qlpv.scheduling(X.col(k), U.col(k), rho);
    qlpv.discretise(rho, dt, *data, A, B, c, C, D, z0);
    // Exact at the scheduling point: A x_k + B u_k + c = Phi(x_k, u_k).
    const Vector next = A * X.col(k) + B * U.col(k) + c;
    worst = std::max(worst, (X.col(k + 1) - next).cwiseAbs().maxCoeff());
  }
  return worst;
}

TEST(LinearisedQlpv, IsExactAtTheSchedulingPointAndMatchesRk4) {
  const LinearisedQlpv qlpv(cartPole());
  EXPECT_EQ(qlpv.nrho(), 5);
  EXPECT_EQ(qlpv.nz(), 0);
  EXPECT_TRUE(qlpv.schedulesOnInput());
  auto data = qlpv.makeData();
  Matrix A(4, 4), B(4, 1), C(0, 4), D(0, 1);
  Vector c(4), z0(0), rho(5);
  const Vector x = tilted();
  const Vector u = Vector::Constant(1, 2.0);
  qlpv.scheduling(x, u, rho);
  qlpv.discretise(rho, 0.05, *data, A, B, c, C, D, z0);

  // The RK4 step itself, through the same interface the realisation uses.
  octane::HeldInputOde ode(cartPole());
  octane::Rk4Integrator rk4(ode);
  Vector phi = x;
  rk4.integrate(0.0, 0.05, phi, u);
  EXPECT_LT((A * x + B * u + c - phi).cwiseAbs().maxCoeff(), 1e-14);
  // A and B are the map's Jacobians: central differences of Phi.
  const double h = 1e-6;
  for (int j = 0; j < 4; ++j) {
    Vector xp = x, xm = x;
    xp(j) += h;
    xm(j) -= h;
    rk4.integrate(0.0, 0.05, xp, u);
    rk4.integrate(0.0, 0.05, xm, u);
    EXPECT_LT(((xp - xm) / (2 * h) - A.col(j)).cwiseAbs().maxCoeff(), 1e-8) << j;
  }
  // Wrong sizes and NaN are named.
  Vector bad(4);
  EXPECT_NE(messageOf([&] { qlpv.discretise(bad, 0.05, *data, A, B, c, C, D, z0); }).find("rho"),
            std::string::npos);
  rho(0) = NAN;
  EXPECT_NE(messageOf([&] { qlpv.discretise(rho, 0.05, *data, A, B, c, C, D, z0); }).find("rho"),
            std::string::npos);
}

TEST(QlpvMpc, MapsEveryTermKindIntoTheQp) {
  auto problem = cartPoleProblem(8, 5.0);
  auto row = std::make_unique<octane::LinearConstraint>(
      "cart and force", Matrix(Eigen::RowVector4d(1.0, 0.0, 0.5, 0.0)), Matrix::Constant(1, 1, 0.1),
      Vector::Constant(1, -1.5), Vector::Constant(1, 1.5));
  row->setRowNames({"cart plus force"});
  problem->addStageConstraint(std::move(row));
  const LinearisedQlpv qlpv(cartPole());
  QlpvMpcController c("nmpc", *problem, qlpv);
  const auto& qp = c.qp();
  EXPECT_EQ(qp.dims().N, 8);
  EXPECT_EQ(qp.dims().ng, 1);
  EXPECT_EQ(qp.dims().nz, 0);
  EXPECT_TRUE(qp.dims().state_bounds);
  const auto& s = qp.stage(3);
  EXPECT_EQ(s.Q, Matrix(Vector(Eigen::Vector4d(10.0, 10.0, 1.0, 1.0)).asDiagonal()));
  EXPECT_DOUBLE_EQ(s.R(0, 0), 0.01);
  EXPECT_EQ(s.u_lb(0), -5.0);
  EXPECT_EQ(s.u_ub(0), 5.0);
  EXPECT_EQ(s.x_lb(0), -2.0);
  EXPECT_EQ(s.x_ub(1), kInf);
  EXPECT_EQ(s.H(0, 0), 0.1);
  EXPECT_EQ(s.G(0, 2), 0.5);
  EXPECT_EQ(qp.terminal().Q, 100.0 * Matrix::Identity(4, 4));
  EXPECT_EQ(qp.terminal().x_lb(0), -2.0);  // stage state bounds hold at x_N too
  EXPECT_EQ(qp.row_names.at(0), "cart plus force");

  // References enter the gradients each sample, and the problem is left alone.
  const ConstantReference shifted(Vector(Eigen::Vector4d(0.5, 0.0, 0.0, 0.0)), Vector::Zero(1));
  Vector u(1);
  ControllerStats stats;
  c.reset(0.0, Vector::Zero(4));
  c.computeInput(0.0, Vector::Zero(4), shifted, u, stats);
  EXPECT_DOUBLE_EQ(c.qp().stage(2).q(0), -10.0 * 0.5);
  EXPECT_DOUBLE_EQ(c.qp().terminal().q(0), -100.0 * 0.5);
  EXPECT_GT(c.predictedStates()(0, 8), 0.02);  // the plan moves the cart towards it
}

TEST(QlpvMpc, ConvergedPlanIsATrajectoryOfTheDiscreteModel) {
  auto problem = cartPoleProblem(20, 3.0);
  const LinearisedQlpv qlpv(cartPole());
  QlpvMpcSettings s;
  s.tolerance = 1e-9;
  s.max_iterations = 30;
  s.qp.tol_primal = s.qp.tol_stationarity = s.qp.tol_complementarity = 1e-10;
  QlpvMpcController c("nmpc", *problem, qlpv, s);
  Vector u(1);
  ControllerStats stats;
  c.reset(0.0, tilted());
  c.computeInput(0.0, tilted(), upright(), u, stats);
  ASSERT_EQ(stats.status, SolveStatus::Success) << stats.iterations;
  EXPECT_GT(c.schedulingIterations(), 1);  // nonlinear: more than one QP
  EXPECT_LT(c.finalChange(), 1e-9);
  EXPECT_LT(dynamicsDefect(c.predictedStates(), c.predictedInputs(), 0.05), 1e-8);
  // The force limit binds at the start of the swing back.
  EXPECT_NEAR(std::abs(c.predictedInputs()(0, 0)), 3.0, 1e-6);
  EXPECT_LE(c.predictedInputs().cwiseAbs().maxCoeff(), 3.0 + 1e-8);
}

TEST(QlpvMpc, RealTimeIterationSolvesOneQpPerSampleAndStabilises) {
  auto problem = cartPoleProblem(20, 5.0);
  const LinearisedQlpv qlpv(cartPole());
  QlpvMpcSettings s;
  s.mode = SchedulingMode::RealTimeIteration;
  QlpvMpcController c("rti", *problem, qlpv, s);
  // Closed loop on the model itself (RK4 with 10 substeps per sample).
  octane::HeldInputOde ode(cartPole());
  octane::Rk4Integrator plant(ode, {.substeps = 10});
  Vector x = tilted();
  Vector u(1);
  ControllerStats stats;
  c.reset(0.0, x);
  for (int k = 0; k < 100; ++k) {
    c.computeInput(0.05 * k, x, upright(), u, stats);
    ASSERT_EQ(stats.status, SolveStatus::Success) << k;
    EXPECT_EQ(stats.iterations, 1);
    plant.integrate(0.0, 0.05, x, u);
  }
  EXPECT_LT(x.cwiseAbs().maxCoeff(), 1e-3);
}

// The QP's active-set check (on by default) on a second model: the cart-pole swinging back from
// a tilt saturates its force limit for several samples. In closed loop the check answers the
// QPs at the limit with fewer factorisations than the interior point, and the applied inputs
// and the plans are those of the same controller with the check off, to the QP tolerance.
TEST(QlpvMpc, ActiveSetCheckGivesTheInteriorPointsPlansAtTheForceLimit) {
  auto problem = cartPoleProblem(20, 3.0);
  const LinearisedQlpv qlpv(cartPole());
  QlpvMpcSettings with, without;
  without.qp.try_active_set = false;
  QlpvMpcController a("checked", *problem, qlpv, with), b("ipm", *problem, qlpv, without);
  octane::HeldInputOde ode(cartPole());
  octane::Rk4Integrator plant(ode, {.substeps = 10});
  Vector xa = tilted(), xb = tilted();
  Vector ua(1), ub(1);
  ControllerStats sa, sb;
  a.reset(0.0, xa);
  b.reset(0.0, xb);
  int factorisations_a = 0, factorisations_b = 0, at_limit = 0, by_check = 0;
  for (int k = 0; k < 40; ++k) {
    a.computeInput(0.05 * k, xa, upright(), ua, sa);
    b.computeInput(0.05 * k, xb, upright(), ub, sb);
    ASSERT_EQ(sa.status, SolveStatus::Success) << k;
    ASSERT_EQ(sb.status, SolveStatus::Success) << k;
    EXPECT_NEAR(ua(0), ub(0), 1e-5) << k;
    EXPECT_LE((a.predictedInputs() - b.predictedInputs()).cwiseAbs().maxCoeff(), 1e-4) << k;
    if ((b.qpResult().input_multiplier.array().abs() > 1e-6).any()) {
      ++at_limit;
      factorisations_a += a.qpIterations();
      factorisations_b += b.qpIterations();
      by_check += a.qpResult().active_set ? 1 : 0;
    }
    plant.integrate(0.0, 0.05, xa, ua);
    plant.integrate(0.0, 0.05, xb, ub);
  }
  std::cout << "[ measured ] cart-pole at its force limit: " << at_limit << " samples, " << by_check
            << " last QPs by the active-set check, " << factorisations_a
            << " factorisations against " << factorisations_b << " with the check off\n";
  EXPECT_GE(at_limit, 5);
  EXPECT_GE(by_check, at_limit / 2);
  EXPECT_LT(factorisations_a, factorisations_b);
}

// The QP backend is injected: the same closed loop at the force limit with the structured Riccati
// interior point (the default) and with the sparse KKT one on SuiteSparse
// (solvers::sparseKktIpmSolverFactory) gives the same inputs, and each controller reports its
// backend; a factory that makes no solver is a named error.
TEST(QlpvMpc, AnyLtvQpSolverServesAndGivesTheSamePlans) {
  auto problem = cartPoleProblem(20, 3.0);
  const LinearisedQlpv qlpv(cartPole());
  QlpvMpcSettings riccati, sparse;
  sparse.qp_solver = octane::solvers::sparseKktIpmSolverFactory();
  QlpvMpcController a("riccati", *problem, qlpv, riccati), b("sparse", *problem, qlpv, sparse);
  EXPECT_EQ(a.qpSolverName(), "riccati_ipm");
  EXPECT_EQ(b.qpSolverName(), "sparse_kkt_ipm");
  octane::HeldInputOde ode(cartPole());
  octane::Rk4Integrator plant(ode, {.substeps = 10});
  Vector xa = tilted(), xb = tilted();
  Vector ua(1), ub(1);
  ControllerStats sa, sb;
  a.reset(0.0, xa);
  b.reset(0.0, xb);
  double worst = 0.0;
  int at_limit = 0;
  for (int k = 0; k < 40; ++k) {
    a.computeInput(0.05 * k, xa, upright(), ua, sa);
    b.computeInput(0.05 * k, xb, upright(), ub, sb);
    ASSERT_EQ(sa.status, SolveStatus::Success) << k;
    ASSERT_EQ(sb.status, SolveStatus::Success) << k;
    worst = std::max(worst, (a.predictedInputs() - b.predictedInputs()).cwiseAbs().maxCoeff());
    if (std::abs(std::abs(ua(0)) - 3.0) < 1e-6) ++at_limit;
    plant.integrate(0.0, 0.05, xa, ua);
    plant.integrate(0.0, 0.05, xb, ub);
  }
  std::cout << "[ measured ] Riccati against sparse KKT over 40 samples (" << at_limit
            << " at the force limit): plans within " << worst << " N\n";
  EXPECT_GE(at_limit, 3);
  EXPECT_LT(worst, 1e-4);

  QlpvMpcSettings none;
  none.qp_solver = [](const octane::solvers::LtvQpDimensions&, const octane::solvers::QpSettings&) {
    return std::unique_ptr<octane::solvers::LtvQpSolver>();
  };
  EXPECT_NE(messageOf([&] { QlpvMpcController("bad", *problem, qlpv, none); }).find("qp_solver"),
            std::string::npos);
}

/// r(x, u) = x: the residual form of a quadratic state cost with weight W.
class StateResidual final : public octane::ResidualCost {
 public:
  explicit StateResidual(const Matrix& W) : ResidualCost("state residual", 4, 1, W) {}
  bool dependsOnInput() const override { return false; }

 protected:
  void doResidual(const VectorCRef& x, const VectorCRef&, const VectorCRef& x_ref,
                  const VectorCRef&, octane::ResidualCostData& d) const override {
    d.r = x - x_ref;
  }
  void doResidualDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
                      const VectorCRef& u_ref, octane::ResidualCostData& d) const override {
    doResidual(x, u, x_ref, u_ref, d);
    d.r_x.setIdentity();
    d.r_u.setZero();
  }
};

TEST(QlpvMpc, ResidualCostsBecomeQpOutputs) {
  const Matrix W = Vector(Eigen::Vector4d(10.0, 10.0, 1.0, 1.0)).asDiagonal();
  auto quadratic = cartPoleProblem(10, 5.0);
  auto residual = std::make_unique<OptimalControlProblem>(cartPole(), 10, 0.05);
  residual->addStageCost(std::make_unique<StateResidual>(W));
  residual->addStageCost(
      std::make_unique<octane::QuadraticInputCost>("force", 4, Matrix::Identity(1, 1)), 0.01);
  residual->addTerminalCost(
      std::make_unique<octane::QuadraticStateCost>("terminal", 100.0 * Matrix::Identity(4, 4), 1));
  for (const auto& con : quadratic->stageConstraints()) {
    if (con->kind() == octane::ConstraintKind::InputBounds) {
      residual->addStageConstraint(
          std::make_unique<octane::InputBounds>(con->name(), 4, con->lower(), con->upper()));
    } else {
      residual->addStageConstraint(
          std::make_unique<octane::StateBounds>(con->name(), con->lower(), con->upper(), 1));
    }
  }
  const LinearisedQlpv qlpv(cartPole());
  QlpvMpcSettings s;
  s.tolerance = 1e-10;
  s.max_iterations = 30;
  s.qp.tol_primal = s.qp.tol_stationarity = s.qp.tol_complementarity = 1e-11;
  QlpvMpcController a("quadratic", *quadratic, qlpv, s);
  QlpvMpcController b("residual", *residual, qlpv, s);
  EXPECT_EQ(b.qp().dims().nz, 4);
  Vector ua(1), ub(1);
  ControllerStats sa, sb;
  a.reset(0.0, tilted());
  b.reset(0.0, tilted());
  a.computeInput(0.0, tilted(), upright(), ua, sa);
  b.computeInput(0.0, tilted(), upright(), ub, sb);
  ASSERT_EQ(sa.status, SolveStatus::Success);
  ASSERT_EQ(sb.status, SolveStatus::Success);
  EXPECT_NEAR(ua(0), ub(0), 1e-7);
  EXPECT_LT((a.predictedStates() - b.predictedStates()).cwiseAbs().maxCoeff(), 1e-7);
}

std::unique_ptr<octane::NonlinearConstraint> tiltLimit(double max_tilt) {
  // |theta| <= max_tilt as the nonlinear row theta^2 <= max_tilt^2.
  return std::make_unique<octane::NonlinearConstraint>(
      "tilt", 4, 1, Vector::Constant(1, -kInf), Vector::Constant(1, max_tilt * max_tilt),
      [](const VectorCRef& x, const VectorCRef&, VectorRef g) { g(0) = x(1) * x(1); },
      [](const VectorCRef& x, const VectorCRef&, VectorRef g, octane::MatrixRef gx,
         octane::MatrixRef gu) {
        g(0) = x(1) * x(1);
        gx.setZero();
        gx(0, 1) = 2.0 * x(1);
        gu.setZero();
      },
      false);
}

TEST(QlpvMpc, NonlinearConstraintsAreLinearisedAndHoldAtConvergence) {
  auto free = cartPoleProblem(15, 20.0);
  auto limited = cartPoleProblem(15, 20.0);
  limited->addStageConstraint(tiltLimit(0.2));
  const LinearisedQlpv qlpv(cartPole());
  QlpvMpcSettings s;
  s.tolerance = 1e-8;
  s.max_iterations = 40;
  QlpvMpcController b("limited", *limited, qlpv, s);
  // The first QP along the rollout of the guess (a pole falling further), the other cold start.
  s.cold_start = octane::formulations::ColdStart::Rollout;
  QlpvMpcController a("free", *free, qlpv, s);
  Vector u(1);
  ControllerStats stats;
  // Near the limit and moving outward fast: the free plan overshoots it.
  const Vector x0 = Vector(Eigen::Vector4d(0.0, 0.15, 0.0, 1.5));
  a.reset(0.0, x0);
  a.computeInput(0.0, x0, upright(), u, stats);
  ASSERT_EQ(stats.status, SolveStatus::Success) << toString(a.qpStatus());
  EXPECT_GT(a.predictedStates().row(1).tail(14).cwiseAbs().maxCoeff(), 0.2 + 1e-3);
  b.reset(0.0, x0);
  b.computeInput(0.0, x0, upright(), u, stats);
  ASSERT_EQ(stats.status, SolveStatus::Success) << stats.iterations;
  EXPECT_LE(b.predictedStates().row(1).tail(14).cwiseAbs().maxCoeff(), 0.2 + 1e-6);
  EXPECT_LT(dynamicsDefect(b.predictedStates(), b.predictedInputs(), 0.05), 1e-6);
}

/// cart position + 0.1 force in [-0.2, 0.2], declared Linear by a class of its own (not a
/// LinearConstraint): the controller cannot read its matrices and linearises it instead.
class OwnLinearRow final : public octane::ConstraintTerm {
 public:
  OwnLinearRow()
      : ConstraintTerm("own row", 4, 1, Vector::Constant(1, -0.2), Vector::Constant(1, 0.2)) {}
  octane::ConstraintKind kind() const override { return octane::ConstraintKind::Linear; }
  bool dependsOnInput() const override { return true; }

 protected:
  void doCalc(const VectorCRef& x, const VectorCRef& u, octane::ConstraintData& d) const override {
    d.g(0) = x(0) + 0.1 * u(0);
  }
  void doCalcDiff(const VectorCRef& x, const VectorCRef& u,
                  octane::ConstraintData& d) const override {
    doCalc(x, u, d);
    d.gx.setZero();
    d.gx(0, 0) = 1.0;
    d.gu(0, 0) = 0.1;
  }
};

TEST(QlpvMpc, AnyLinearTermGivesTheSamePlanAsALinearConstraint) {
  auto own = cartPoleProblem(10, 5.0);
  own->addStageConstraint(std::make_unique<OwnLinearRow>());
  auto library = cartPoleProblem(10, 5.0);
  library->addStageConstraint(std::make_unique<octane::LinearConstraint>(
      "row", Matrix(Eigen::RowVector4d(1.0, 0.0, 0.0, 0.0)), Matrix::Constant(1, 1, 0.1),
      Vector::Constant(1, -0.2), Vector::Constant(1, 0.2)));
  const LinearisedQlpv qlpv(cartPole());
  QlpvMpcSettings s;
  s.tolerance = 1e-10;
  s.max_iterations = 60;
  QlpvMpcController a("own", *own, qlpv, s);
  QlpvMpcController b("library", *library, qlpv, s);
  const ConstantReference far(Vector(Eigen::Vector4d(3.0, 0.0, 0.0, 0.0)), Vector::Zero(1));
  Vector ua(1), ub(1);
  ControllerStats sa, sb;
  a.reset(0.0, Vector::Zero(4));
  b.reset(0.0, Vector::Zero(4));
  a.computeInput(0.0, Vector::Zero(4), far, ua, sa);
  b.computeInput(0.0, Vector::Zero(4), far, ub, sb);
  ASSERT_EQ(sa.status, SolveStatus::Success);
  ASSERT_EQ(sb.status, SolveStatus::Success);
  EXPECT_LT((a.predictedInputs() - b.predictedInputs()).cwiseAbs().maxCoeff(), 1e-6);
  // The row binds: the cart is pulled towards x = 3 but held by the row.
  const Matrix& X = b.predictedStates();
  const Matrix& U = b.predictedInputs();
  double worst = 0.0;
  for (int k = 1; k < 10; ++k) worst = std::max(worst, X(0, k) + 0.1 * U(0, k));
  EXPECT_NEAR(worst, 0.2, 1e-6);
}

/// Always the same input: a stand-in fallback that is easy to recognise.
class Constant final : public octane::Controller {
 public:
  Constant() : Controller("constant", 4, 1) {}

 protected:
  void doReset(double, const VectorCRef&) override {}
  void doComputeInput(double, const VectorCRef&, const octane::ReferenceTrajectory&, VectorRef u,
                      ControllerStats&) override {
    u(0) = 0.125;
  }
};

TEST(QlpvMpc, AFailedQpFallsBackAndTheLoopGoesOn) {
  // The rail bound cannot hold from a state far outside it with this force limit.
  auto problem = cartPoleProblem(5, 0.1);
  const Vector x0 = Vector(Eigen::Vector4d(1.99, 0.0, 5.0, 0.0));
  const LinearisedQlpv qlpv(cartPole());
  QlpvMpcController with("with", *problem, qlpv, {}, std::make_unique<Constant>());
  QlpvMpcController without("without", *problem, qlpv);
  Vector u(1);
  ControllerStats stats;
  with.reset(0.0, x0);
  with.computeInput(0.0, x0, upright(), u, stats);
  EXPECT_EQ(stats.status, SolveStatus::Fallback);
  EXPECT_NE(with.qpStatus(), SolveStatus::Success);
  EXPECT_EQ(u(0), 0.125);
  EXPECT_EQ(with.fallbacks(), 1);

  without.reset(0.0, x0);
  without.computeInput(0.0, x0, upright(), u, stats);
  EXPECT_EQ(stats.status, SolveStatus::Fallback);
  EXPECT_EQ(u(0), 0.0);  // the reference input, within the bounds
}

/// Records what the controller hands over; wants every `every`-th sample (0: none).
class RecordingObserver final : public octane::solvers::QpObserver {
 public:
  explicit RecordingObserver(int every) : every_(every) {}
  bool wantsSample(int sample) const noexcept override {
    return every_ > 0 && sample % every_ == 0;
  }
  void onQpSolve(const octane::solvers::QpSolveRecord& r) override {
    samples.push_back(r.sample);
    statuses.push_back(r.result->status);
    x0.push_back(r.qp->x0());
    details.emplace_back(r.detail);
    controller = std::string(r.controller);
    backend = std::string(r.backend);
  }
  std::vector<int> samples;
  std::vector<SolveStatus> statuses;
  std::vector<Vector> x0;
  std::vector<std::string> details;
  std::string controller, backend;

 private:
  int every_;
};

TEST(QlpvMpc, AFailedQpIsNamedByItsConstraintAndHandedToTheObserver) {
  // The rail (cart position <= 2) cannot hold from 1.99 m at 5 m/s with a 0.1 N force limit.
  auto problem = cartPoleProblem(5, 0.1);
  const Vector x0 = Vector(Eigen::Vector4d(1.99, 0.0, 5.0, 0.0));
  const LinearisedQlpv qlpv(cartPole());
  QlpvMpcController c("railed", *problem, qlpv);
  RecordingObserver observer(0);  // failures only
  c.setSolveObserver(&observer);
  Vector u(1);
  ControllerStats stats;
  c.reset(0.0, x0);
  c.computeInput(0.0, x0, upright(), u, stats);
  ASSERT_EQ(stats.status, SolveStatus::Fallback);
  const std::string detail(stats.detailText());
  EXPECT_EQ(detail.rfind(std::string(toString(c.qpStatus())), 0), 0u) << detail;
  // Named, not numbered: the rail's state or the force limit's input, at a stage.
  EXPECT_TRUE(detail.find("'cart position'") != std::string::npos ||
              detail.find("'cart force'") != std::string::npos)
      << detail;
  EXPECT_NE(detail.find("stage "), std::string::npos) << detail;
  ASSERT_EQ(observer.samples.size(), 1u);
  EXPECT_EQ(observer.samples[0], 0);
  EXPECT_EQ(observer.statuses[0], c.qpStatus());
  EXPECT_EQ(observer.x0[0], x0);
  EXPECT_EQ(observer.details[0], detail);
  EXPECT_EQ(observer.controller, "railed");
  EXPECT_EQ(observer.backend, "riccati_ipm");
  // Detached: nothing is handed over any more.
  c.setSolveObserver(nullptr);
  c.computeInput(0.05, x0, upright(), u, stats);
  EXPECT_EQ(observer.samples.size(), 1u);
}

TEST(QlpvMpc, TheObserverGetsTheSamplesItWantsAndSuccessStaysAllocationFree) {
  ASSERT_TRUE(octane::testing::allocationCountingWorks());
  auto problem = cartPoleProblem(20, 3.0);
  const LinearisedQlpv qlpv(cartPole());
  QlpvMpcController c("nmpc", *problem, qlpv);
  RecordingObserver every_third(3);
  c.setSolveObserver(&every_third);
  Vector x = tilted();
  Vector u(1);
  ControllerStats stats;
  c.reset(0.0, x);
  for (int k = 0; k < 7; ++k) {
    c.computeInput(0.05 * k, x, upright(), u, stats);
    ASSERT_EQ(stats.status, SolveStatus::Success);
    EXPECT_TRUE(stats.detailText().empty());
  }
  EXPECT_EQ(every_third.samples, (std::vector<int>{0, 3, 6}));
  EXPECT_EQ(every_third.statuses[1], SolveStatus::Success);
  EXPECT_TRUE(every_third.details[1].empty());

  // An observer that wants nothing costs nothing on the success path.
  RecordingObserver none(0);
  c.setSolveObserver(&none);
  octane::testing::AllocationCounter count;
  for (int k = 7; k < 12; ++k) {
    x(1) *= 0.9;
    c.computeInput(0.05 * k, x, upright(), u, stats);
  }
  EXPECT_EQ(count.allocations(), 0);
  EXPECT_TRUE(none.samples.empty());
}

TEST(QlpvMpc, OneProblemServesTwoControllers) {
  auto problem = cartPoleProblem(12, 5.0);
  const LinearisedQlpv qlpv(cartPole());
  QlpvMpcSettings rti;
  rti.mode = SchedulingMode::RealTimeIteration;
  QlpvMpcController a("a", *problem, qlpv);
  QlpvMpcController b("b", *problem, qlpv, rti);
  QlpvMpcController alone("alone", *problem, qlpv);
  const ConstantReference shifted(Vector(Eigen::Vector4d(0.5, 0.0, 0.0, 0.0)), Vector::Zero(1));
  Vector ua(1), ub(1), u_alone(1);
  ControllerStats stats;
  a.reset(0.0, tilted());
  b.reset(0.0, tilted());
  alone.reset(0.0, tilted());
  for (int k = 0; k < 5; ++k) {
    a.computeInput(0.05 * k, tilted(), upright(), ua, stats);
    b.computeInput(0.05 * k, tilted(), shifted, ub, stats);
    alone.computeInput(0.05 * k, tilted(), upright(), u_alone, stats);
    EXPECT_EQ(ua(0), u_alone(0)) << k;
  }
}

TEST(QlpvMpc, ComputeInputDoesNotAllocate) {
  ASSERT_TRUE(octane::testing::allocationCountingWorks());
  auto problem = cartPoleProblem(20, 3.0);
  problem->addStageConstraint(tiltLimit(1.0));
  problem->addStageCost(std::make_unique<StateResidual>(Matrix::Identity(4, 4)));
  const LinearisedQlpv qlpv(cartPole());
  for (const auto mode : {SchedulingMode::Converged, SchedulingMode::RealTimeIteration}) {
    QlpvMpcSettings s;
    s.mode = mode;
    QlpvMpcController c("nmpc", *problem, qlpv, s, std::make_unique<Constant>());
    Vector x = tilted();
    Vector u(1);
    ControllerStats stats;
    c.reset(0.0, x);
    c.computeInput(0.0, x, upright(), u, stats);  // first sample: sizes everything
    octane::testing::AllocationCounter count;
    for (int k = 1; k < 10; ++k) {
      x(1) *= 0.9;
      c.computeInput(0.05 * k, x, upright(), u, stats);
    }
    EXPECT_EQ(count.allocations(), 0) << toString(mode);
  }
}

// The stages scheduled and discretised on several threads (blocks of 20 / 3 stages, and more
// threads than stages): every sample is that of one thread, bit for bit, and allocation-free.
TEST(QlpvMpc, ThreadsChangeNoBitAndDoNotAllocate) {
  auto problem = cartPoleProblem(20, 3.0);
  const LinearisedQlpv qlpv(cartPole());
  octane::HeldInputOde ode(cartPole());
  for (const auto point : {octane::formulations::SchedulingPoint::Start,
                           octane::formulations::SchedulingPoint::Midpoint}) {
    std::vector<Vector> inputs[3];
    std::vector<Matrix> plans[3];
    const int threads[3] = {1, 3, 32};
    for (int t = 0; t < 3; ++t) {
      QlpvMpcSettings s;
      s.scheduling_point = point;
      s.threads = threads[t];
      QlpvMpcController c("nmpc", *problem, qlpv, s);
      octane::Rk4Integrator plant(ode, {.substeps = 10});
      Vector x = tilted();
      Vector u(1);
      ControllerStats stats;
      c.reset(0.0, x);
      for (int k = 0; k < 30; ++k) {
        octane::testing::AllocationCounter count;
        c.computeInput(0.05 * k, x, upright(), u, stats);
        if (k > 0) {
          EXPECT_EQ(count.allocations(), 0) << threads[t] << " threads, sample " << k;
        }
        ASSERT_EQ(stats.status, SolveStatus::Success) << k;
        inputs[t].push_back(u);
        plans[t].push_back(c.predictedStates());
        plant.integrate(0.0, 0.05, x, u);
      }
    }
    for (int t = 1; t < 3; ++t) {
      for (std::size_t k = 0; k < inputs[0].size(); ++k) {
        ASSERT_EQ(inputs[t][k], inputs[0][k]) << threads[t] << " threads, sample " << k;
        ASSERT_EQ(plans[t][k], plans[0][k]) << threads[t] << " threads, sample " << k;
      }
    }
  }
}

// A realisation that fails on several stages, each with its own message: the error leaves
// computeInput as it would on one thread, that of the earliest failing stage, whichever lane
// computed it.
TEST(QlpvMpc, AnErrorOnAWorkerThreadReachesTheCaller) {
  class Failing final : public octane::QlpvRealisation {
   public:
    explicit Failing(const LinearisedQlpv& inner)
        : QlpvRealisation("failing", inner.nx(), inner.nu(), 0, inner.nrho()), inner_(&inner) {}
    bool schedulesOnInput() const override { return true; }

   protected:
    std::unique_ptr<octane::QlpvData> doMakeData() const override { return inner_->makeData(); }
    void doScheduling(const VectorCRef& x, const VectorCRef& u, VectorRef rho) const override {
      inner_->scheduling(x, u, rho);
    }
    void doDiscretise(const VectorCRef& rho, double dt, octane::QlpvData& data, octane::MatrixRef A,
                      octane::MatrixRef B, VectorRef c, octane::MatrixRef C, octane::MatrixRef D,
                      VectorRef z0) const override {
      // Thrown from the second build on: the plan brings the pole below 0.2 rad within the
      // horizon (the measured state of the cold build has 0.25).
      if (std::abs(rho(1)) < 0.2) {
        throw octane::Error("failing: pole upright at " + std::to_string(rho(1)));
      }
      inner_->discretise(rho, dt, data, A, B, c, C, D, z0);
    }

   private:
    const LinearisedQlpv* inner_;
  };
  auto problem = cartPoleProblem(20, 3.0);
  const LinearisedQlpv qlpv(cartPole());
  const Failing failing(qlpv);
  std::string sequential;
  for (const int threads : {1, 2, 3, 32}) {
    QlpvMpcSettings s;
    s.threads = threads;
    QlpvMpcController c("nmpc", *problem, failing, s);
    Vector u(1);
    ControllerStats stats;
    c.reset(0.0, tilted());
    const std::string message =
        messageOf([&] { c.computeInput(0.0, tilted(), upright(), u, stats); });
    EXPECT_EQ(message.rfind("failing: pole upright at ", 0), 0u) << threads << ": " << message;
    if (threads == 1) sequential = message;
    EXPECT_EQ(message, sequential) << threads;
  }
}

TEST(QlpvMpc, MismatchesAreNamedErrors) {
  auto problem = cartPoleProblem(5, 5.0);
  const octane::models::DoubleIntegrator other;
  const LinearisedQlpv wrong(other);
  EXPECT_NE(messageOf([&] { QlpvMpcController c("x", *problem, wrong); }).find("realisation"),
            std::string::npos);
  const LinearisedQlpv qlpv(cartPole());
  QlpvMpcSettings s;
  s.tolerance = 0.0;
  EXPECT_NE(messageOf([&] {
              QlpvMpcController c("x", *problem, qlpv, s);
            }).find("QlpvMpcSettings.tolerance"),
            std::string::npos);
  s = {};
  s.qp.max_iterations = 0;
  EXPECT_NE(
      messageOf([&] { QlpvMpcController c("x", *problem, qlpv, s); }).find("QlpvMpcSettings.qp"),
      std::string::npos);
  s = {};
  s.threads = 0;
  EXPECT_NE(messageOf([&] {
              QlpvMpcController c("x", *problem, qlpv, s);
            }).find("QlpvMpcSettings.threads: expected an integer >= 1, got 0"),
            std::string::npos);
  // A fallback must have the problem's sizes; a bundled one of the right sizes is accepted.
  class Small final : public octane::Controller {
   public:
    Small() : Controller("small", 2, 1) {}

   protected:
    void doReset(double, const VectorCRef&) override {}
    void doComputeInput(double, const VectorCRef&, const octane::ReferenceTrajectory&, VectorRef,
                        ControllerStats&) override {}
  };
  EXPECT_NE(messageOf([&] {
              QlpvMpcController c("x", *problem, qlpv, {}, std::make_unique<Small>());
            }).find("fallback 'small'"),
            std::string::npos);
  EXPECT_EQ(messageOf([&] {
              QlpvMpcController c(
                  "x", *problem, qlpv, {},
                  std::make_unique<octane::OwningController>(std::make_unique<Constant>()));
            }),
            "");
}

}  // namespace
