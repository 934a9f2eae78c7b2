#include "octane/formulations/multiple_shooting/multiple_shooting_controller.hpp"
#include "octane/formulations/multiple_shooting/multiple_shooting_nlp.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "octane/core/error.hpp"
#include "octane/core/finite_difference.hpp"
#include "octane/core/reference.hpp"
#include "octane/models/simple/cart_pole.hpp"
#include "octane/models/simple/double_integrator.hpp"
#include "octane/core/rk4.hpp"
#include "octane/solvers/ipopt/ipopt_solver.hpp"
#include "octane/solvers/nlopt/nlopt_solver.hpp"
#include "octane/solvers/sundials/cvode_integrator.hpp"
#include "octane/testing/allocation_counter.hpp"
#include "octane/models/validation/validation_problems.hpp"
#include "octane/testing/error_message.hpp"

namespace {

using octane::Matrix;
using octane::SolveStatus;
using octane::Vector;
using octane::formulations::MultipleShootingNlp;
using octane::formulations::MultipleShootingSettings;

constexpr double kInf = std::numeric_limits<double>::infinity();

using octane::testing::messageOf;

/// Integrates (by RK4) but claims no sensitivities: the NLP must refuse it.
class NoSensitivities final : public octane::Integrator {
 public:
  explicit NoSensitivities(octane::OdeSystem& ode) : rk4_(ode) {}
  std::string_view name() const noexcept override { return "no-sensitivities"; }
  int nx() const noexcept override { return rk4_.nx(); }
  int np() const noexcept override { return rk4_.np(); }
  bool supportsSensitivities() const noexcept override { return false; }
  void integrate(double t0, double t1, octane::VectorRef x, const octane::VectorCRef& p) override {
    rk4_.integrate(t0, t1, x, p);
  }
  void integrateWithSensitivities(double, double, octane::VectorRef, const octane::VectorCRef&,
                                  octane::MatrixRef, octane::MatrixRef) override {
    throw octane::Error("no-sensitivities: not available");
  }

 private:
  octane::Rk4Integrator rk4_;
};

// Cart-pole with input bounds, a nonlinear path constraint |cart velocity * force| <= 5 and a
// terminal cost: every block of the Jacobian is exercised.
struct CartPoleSetup {
  octane::models::CartPole model;
  octane::OptimalControlProblem ocp{model, 8, 0.1};
  CartPoleSetup() {
    ocp.addStageCost(std::make_unique<octane::QuadraticStateCost>("x", Matrix::Identity(4, 4), 1));
    ocp.addStageCost(std::make_unique<octane::QuadraticInputCost>("u", 4, Matrix::Identity(1, 1)),
                     0.1);
    ocp.addTerminalCost(
        std::make_unique<octane::QuadraticStateCost>("xN", 10.0 * Matrix::Identity(4, 4), 1));
    ocp.addStageConstraint(std::make_unique<octane::InputBounds>(
        "force", 4, Vector::Constant(1, -20.0), Vector::Constant(1, 20.0)));
    ocp.addStageConstraint(std::make_unique<octane::NonlinearConstraint>(
        "power", 4, 1, Vector::Constant(1, -5.0), Vector::Constant(1, 5.0),
        [](const octane::VectorCRef& x, const octane::VectorCRef& u, octane::VectorRef g) {
          g[0] = x[2] * u[0];
        },
        [](const octane::VectorCRef& x, const octane::VectorCRef& u, octane::VectorRef g,
           octane::MatrixRef gx, octane::MatrixRef gu) {
          g[0] = x[2] * u[0];
          gx.setZero();
          gx(0, 2) = u[0];
          gu(0, 0) = x[2];
        }));
    ocp.addTerminalConstraint(std::make_unique<octane::LinearConstraint>(
        "final angle", (Matrix(1, 4) << 0, 1, 0, 0).finished(), Matrix::Zero(1, 1),
        Vector::Constant(1, 0.0), Vector::Constant(1, 0.0)));
  }
};

TEST(MultipleShootingNlp, JacobianMatchesFiniteDifferencesFixedAndFreeTime) {
  for (bool free_time : {false, true}) {
    CartPoleSetup s;
    MultipleShootingSettings settings;
    settings.free_final_time = free_time;
    settings.initial_final_time = 0.9;
    MultipleShootingNlp nlp(s.ocp, settings, octane::rk4Integrator({.substeps = 2}));
    nlp.setReferences(0.3 * Matrix::Random(4, 9), 0.3 * Matrix::Random(1, 8));
    EXPECT_EQ(nlp.n(), 8 * 5 + 4 + (free_time ? 1 : 0));
    EXPECT_EQ(nlp.m(), 8 * (1 + 4) + 1);
    Eigen::VectorXd z = Vector::Random(nlp.n());
    if (free_time) z[nlp.finalTimeIndex()] = 0.9;
    const Vector lambda = Vector::Random(nlp.m());
    const auto check = octane::checkDerivatives(nlp, z, lambda);
    EXPECT_TRUE(check.passed) << (free_time ? "free time: " : "fixed time: ") << check.worst;
  }
}

TEST(MultipleShootingNlp, EvaluationsDoNotAllocate) {
  CartPoleSetup s;
  MultipleShootingSettings settings;
  settings.free_final_time = true;
  MultipleShootingNlp nlp(s.ocp, settings);
  Vector z = Vector::Random(nlp.n());
  z[nlp.finalTimeIndex()] = 1.0;
  Vector grad(nlp.n()), g(nlp.m()), jac(nlp.jacobianPattern().nnz());
  Vector hess(nlp.hessianPattern().nnz()), lambda = Vector::Random(nlp.m());
  nlp.objective(z);
  octane::testing::AllocationCounter count;
  for (int k = 0; k < 3; ++k) {
    z[0] += 0.01;
    nlp.objective(z);
    nlp.gradient(z, grad);
    nlp.constraints(z, g);
    nlp.jacobianValues(z, jac);
    nlp.hessianValues(z, 1.0, lambda, hess);
  }
  EXPECT_EQ(count.allocations(), 0);
}

// The intervals integrated on 2 or 3 threads (each with its own integrator): values, Jacobian and
// Hessian equal the one-thread evaluation bit for bit, with RK4 and with CVODES (whose every call
// starts afresh, so which integrator takes an interval does not matter).
TEST(MultipleShootingNlp, ThreadsGiveTheOneThreadResultBitForBit) {
  octane::solvers::CvodeSettings cvodes;
  cvodes.method = octane::solvers::CvodeMethod::Adams;
  cvodes.corrector = octane::solvers::CvodeCorrector::FixedPoint;
  for (const bool use_cvodes : {false, true}) {
    SCOPED_TRACE(use_cvodes ? "CVODES" : "RK4");
    auto integrator = [&] {
      return use_cvodes ? octane::solvers::cvodesIntegrator(cvodes)
                        : octane::rk4Integrator({.substeps = 2});
    };
    CartPoleSetup s;
    MultipleShootingNlp one(s.ocp, MultipleShootingSettings{}, integrator());
    const Vector z = 0.5 * Vector::Random(one.n());
    const Vector lambda = Vector::Random(one.m());
    Vector g1(one.m()), j1(one.jacobianPattern().nnz()), h1(one.hessianPattern().nnz());
    one.constraints(z, g1);
    one.jacobianValues(z, j1);
    one.hessianValues(z, 1.0, lambda, h1);
    for (const int threads : {2, 3}) {
      SCOPED_TRACE(threads);
      MultipleShootingSettings settings;
      settings.threads = threads;
      MultipleShootingNlp many(s.ocp, settings, integrator());
      Vector g(many.m()), j(many.jacobianPattern().nnz()), h(many.hessianPattern().nnz());
      many.constraints(z, g);
      many.jacobianValues(z, j);
      many.hessianValues(z, 1.0, lambda, h);
      EXPECT_EQ(g, g1);
      EXPECT_EQ(j, j1);
      EXPECT_EQ(h, h1);
      // Evaluated again at a new point: still equal, and without allocating.
      const Vector z2 = z + 0.01 * Vector::Ones(z.size());
      one.constraints(z2, g1);
      one.jacobianValues(z2, j1);
      {
        octane::testing::AllocationCounter count;
        many.constraints(z2, g);
        many.jacobianValues(z2, j);
        EXPECT_EQ(count.allocations(), 0);
      }
      EXPECT_EQ(g, g1);
      EXPECT_EQ(j, j1);
      one.constraints(z, g1);
      one.jacobianValues(z, j1);
    }
  }
}

// An integrator failure on a worker thread reaches the caller as the same octane::Error as on one
// thread; a bad thread count is refused.
TEST(MultipleShootingNlp, ThreadsReportIntegratorFailuresAndBadCounts) {
  CartPoleSetup s;
  octane::solvers::CvodeSettings cvodes;
  cvodes.max_steps = 1;
  MultipleShootingSettings settings;
  settings.threads = 2;
  MultipleShootingNlp nlp(s.ocp, settings, octane::solvers::cvodesIntegrator(cvodes));
  const Vector z = 0.5 * Vector::Random(nlp.n());
  Vector g(nlp.m());
  const std::string message = messageOf([&] { nlp.constraints(z, g); });
  EXPECT_NE(message.find("CV_TOO_MUCH_WORK"), std::string::npos) << message;
  settings.threads = 0;
  const std::string bad = messageOf([&] { MultipleShootingNlp(s.ocp, settings); });
  EXPECT_NE(bad.find("MultipleShootingSettings.threads"), std::string::npos) << bad;
}

// CVODES at tight tolerances: its sensitivities are those of the true flow, so the NLP's values,
// Jacobian and Hessian agree with central differences to the integrator's accuracy (a larger
// difference step than the default keeps the integration error out of the quotient).
MultipleShootingSettings cvodesSettings(bool free_time) {
  MultipleShootingSettings settings;
  settings.free_final_time = free_time;
  settings.initial_final_time = 0.9;
  return settings;
}

octane::IntegratorFactory tightCvodes() {
  octane::solvers::CvodeSettings cvodes;
  cvodes.rtol = 1e-12;
  cvodes.atol = 1e-12;
  cvodes.method = octane::solvers::CvodeMethod::Adams;
  return octane::solvers::cvodesIntegrator(cvodes);
}

TEST(MultipleShootingNlp, CvodesJacobianAndHessianMatchFiniteDifferences) {
  for (bool free_time : {false, true}) {
    CartPoleSetup s;
    MultipleShootingNlp nlp(s.ocp, cvodesSettings(free_time), tightCvodes());
    EXPECT_EQ(nlp.integrator().name(), "cvodes");
    Eigen::VectorXd z = 0.5 * Vector::Random(nlp.n());
    if (free_time) z[nlp.finalTimeIndex()] = 0.9;
    const Vector lambda = Vector::Random(nlp.m());
    octane::FiniteDifferenceSettings fd;
    fd.relative_step = 1e-4;
    fd.tolerance = 1e-4;
    const auto check = octane::checkDerivatives(nlp, z, lambda, fd);
    EXPECT_TRUE(check.passed) << (free_time ? "free time: " : "fixed time: ") << check.worst;
    EXPECT_LT(check.max_error, 1e-4);
  }
}

// constraint_curvature = false (Gauss-Newton): the declared Hessian is the cost blocks alone. It
// ignores the multipliers and equals the full finite-difference Hessian at lambda = 0 (where the
// constraints' curvature terms vanish), for both integrators and free final time.
TEST(MultipleShootingNlp, GaussNewtonHessianIsTheCostBlocksAlone) {
  for (bool free_time : {false, true}) {
    for (bool cvodes : {false, true}) {
      CartPoleSetup s;
      MultipleShootingSettings full =
          cvodes ? cvodesSettings(free_time) : MultipleShootingSettings{};
      full.free_final_time = free_time;
      full.initial_final_time = 0.9;
      MultipleShootingSettings gn = full;
      gn.constraint_curvature = false;
      const octane::IntegratorFactory integrator =
          cvodes ? tightCvodes() : octane::IntegratorFactory{};
      MultipleShootingNlp a(s.ocp, full, integrator), b(s.ocp, gn, integrator);
      ASSERT_TRUE(b.hasExactHessian());
      ASSERT_EQ(a.hessianPattern().nnz(), b.hessianPattern().nnz());
      Vector z = 0.5 * Vector::Random(a.n());
      if (free_time) z[a.finalTimeIndex()] = 0.9;
      const Vector lambda = Vector::Random(a.m());
      const Vector zero = Vector::Zero(a.m());
      const int nnz = a.hessianPattern().nnz();
      Vector h_full0(nnz), h_full(nnz), h_gn(nnz), h_gn0(nnz);
      a.hessianValues(z, 0.7, zero, h_full0);
      a.hessianValues(z, 0.7, lambda, h_full);
      b.hessianValues(z, 0.7, lambda, h_gn);
      b.hessianValues(z, 0.7, zero, h_gn0);
      const std::string what =
          std::string(free_time ? "free" : "fixed") + " time, " + (cvodes ? "CVODES" : "RK4");
      EXPECT_LE((h_gn - h_gn0).cwiseAbs().maxCoeff(), 0.0) << what;
      EXPECT_LE((h_gn - h_full0).cwiseAbs().maxCoeff(), 1e-12 * (1 + h_full0.cwiseAbs().maxCoeff()))
          << what;
      EXPECT_GT((h_full - h_gn).cwiseAbs().maxCoeff(), 1e-3) << what;  // the curvature is there
    }
  }
}

TEST(MultipleShootingNlp, CvodesEvaluationsDoNotAllocate) {
  CartPoleSetup s;
  MultipleShootingNlp nlp(s.ocp, cvodesSettings(true), tightCvodes());
  Vector z = 0.5 * Vector::Random(nlp.n());
  z[nlp.finalTimeIndex()] = 1.0;
  Vector grad(nlp.n()), g(nlp.m()), jac(nlp.jacobianPattern().nnz());
  Vector hess(nlp.hessianPattern().nnz()), lambda = Vector::Random(nlp.m());
  nlp.objective(z);
  nlp.constraints(z, g);
  nlp.jacobianValues(z, jac);
  nlp.hessianValues(z, 1.0, lambda, hess);
  octane::testing::AllocationCounter count;
  for (int k = 0; k < 3; ++k) {
    z[0] += 0.01;
    nlp.objective(z);
    nlp.gradient(z, grad);
    nlp.constraints(z, g);
    nlp.jacobianValues(z, jac);
    nlp.hessianValues(z, 1.0, lambda, hess);
  }
  EXPECT_EQ(count.allocations(), 0);
}

// A bad CVODES setting is an error of cvodesIntegrator() itself, before the NLP exists; an
// integrator without sensitivities is rejected by the NLP, naming it.
TEST(MultipleShootingNlp, RejectsBadCvodesSettingsAndIntegratorsWithoutSensitivities) {
  octane::solvers::CvodeSettings bad;
  bad.rtol = -1.0;
  EXPECT_NE(
      messageOf([&] { (void)octane::solvers::cvodesIntegrator(bad); }).find("CvodeSettings.rtol"),
      std::string::npos);
  CartPoleSetup s;
  const std::string message = messageOf([&] {
    MultipleShootingNlp nlp(s.ocp, {},
                            [](octane::OdeSystem& ode) -> std::unique_ptr<octane::Integrator> {
                              return std::make_unique<NoSensitivities>(ode);
                            });
  });
  EXPECT_NE(message.find("'no-sensitivities'"), std::string::npos) << message;
  EXPECT_NE(message.find("sensitivities"), std::string::npos) << message;
}

TEST(MultipleShootingNlp, NamesBoundsAndLayout) {
  CartPoleSetup s;
  MultipleShootingNlp nlp(s.ocp);
  nlp.setInitialState(Vector::Zero(4));
  EXPECT_EQ(nlp.variableLower()[nlp.inputIndex(3)], -20.0);
  EXPECT_EQ(nlp.variableUpper()[nlp.inputIndex(3)], 20.0);
  EXPECT_EQ(nlp.variableLower()[1], 0.0);  // x_0 fixed
  EXPECT_EQ(nlp.variableName(nlp.stateIndex(2) + 1), "x_2[" + s.model.stateNames()[1] + "]");
  EXPECT_EQ(nlp.constraintName(5 * 3), "power[0] at node 3");
  EXPECT_NE(nlp.constraintName(5 * 3 + 2).find("continuity 3->4"), std::string::npos);
  EXPECT_NE(nlp.constraintName(nlp.m() - 1).find("at the final node"), std::string::npos);
}

TEST(MultipleShootingNlp, RejectsBadInput) {
  octane::models::CartPole model;
  EXPECT_NE(messageOf([&] { octane::OptimalControlProblem ocp(model, 0, 0.1); }).find("horizon"),
            std::string::npos);
  EXPECT_NE(messageOf([&] { octane::OptimalControlProblem ocp(model, 10, -0.1); }).find("dt"),
            std::string::npos);
  CartPoleSetup s;
  EXPECT_NE(messageOf([&] { (void)octane::rk4Integrator({.substeps = 0}); }).find("substeps"),
            std::string::npos);
  MultipleShootingSettings bad;
  bad.free_final_time = true;
  bad.min_final_time = -1.0;
  EXPECT_NE(messageOf([&] { MultipleShootingNlp nlp(s.ocp, bad); }).find("min_final_time"),
            std::string::npos);
  MultipleShootingNlp nlp(s.ocp);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(messageOf([&] {
              nlp.setInitialState(Eigen::Vector4d(0, nan, 0, 0));
            }).find("initial state: entry 1 is nan"),
            std::string::npos);
  EXPECT_NE(messageOf([&] {
              nlp.setInitialTrajectory(Matrix::Zero(4, 8), Matrix::Zero(1, 8));
            }).find("expected a 4 x 9 matrix"),
            std::string::npos);
  EXPECT_NE(messageOf([&] { nlp.setInitialState(Vector::Zero(3)); }).find("expected size 4"),
            std::string::npos);
  octane::formulations::MultipleShootingMpcSettings mpc;
  mpc.shooting.free_final_time = true;
  EXPECT_NE(messageOf([&] {
              octane::formulations::MultipleShootingController c(
                  "mpc", s.ocp, std::make_unique<octane::solvers::IpoptSolver>(), mpc);
            }).find("fixed horizon"),
            std::string::npos);
  EXPECT_NE(messageOf([&] {
              octane::formulations::MultipleShootingController c("mpc", s.ocp, nullptr);
            }).find("solver is null"),
            std::string::npos);
}

// --- References per solve ----------------------------------------------------------------------
TEST(MultipleShootingNlp, SetReferencesChecksSizesAndFiniteness) {
  CartPoleSetup s;  // nx = 4, nu = 1, N = 8
  MultipleShootingNlp nlp(s.ocp);
  EXPECT_EQ(nlp.stateReferences(), Matrix::Zero(4, 9));  // never set: zero
  EXPECT_EQ(nlp.inputReferences(), Matrix::Zero(1, 8));
  const std::string wrong_x =
      messageOf([&] { nlp.setReferences(Matrix::Zero(4, 8), Matrix::Zero(1, 8)); });
  EXPECT_NE(wrong_x.find("X_ref is 4 x 8"), std::string::npos) << wrong_x;
  EXPECT_NE(wrong_x.find("4 x 9 or 4 x 1"), std::string::npos) << wrong_x;
  const std::string wrong_u =
      messageOf([&] { nlp.setReferences(Matrix::Zero(4, 9), Matrix::Zero(2, 8)); });
  EXPECT_NE(wrong_u.find("U_ref is 2 x 8"), std::string::npos) << wrong_u;
  Matrix X = Matrix::Ones(4, 9);
  X(2, 5) = std::numeric_limits<double>::quiet_NaN();
  const std::string nan_x = messageOf([&] { nlp.setReferences(X, Matrix::Zero(1, 1)); });
  EXPECT_NE(nan_x.find("X_ref"), std::string::npos) << nan_x;
  EXPECT_NE(nan_x.find("nan"), std::string::npos) << nan_x;
  const std::string inf_u =
      messageOf([&] { nlp.setReferences(Matrix::Zero(4, 1), Matrix::Constant(1, 1, kInf)); });
  EXPECT_NE(inf_u.find("U_ref"), std::string::npos) << inf_u;
  // A failed call keeps the previous references.
  EXPECT_EQ(nlp.stateReferences(), Matrix::Zero(4, 9));
  // One column is held over the horizon.
  nlp.setReferences(Eigen::Vector4d(1, 2, 3, 4), Matrix::Constant(1, 1, -2.0));
  EXPECT_EQ(nlp.stateReferences(), Eigen::Vector4d(1, 2, 3, 4).replicate(1, 9));
  EXPECT_EQ(nlp.inputReferences(), Matrix::Constant(1, 8, -2.0));
}

// The costs see the references: with the references equal to z's own trajectory every
// (quadratic tracking) cost vanishes, and with zero references it does not; the gradient moves
// with them too.
TEST(MultipleShootingNlp, ObjectiveUsesTheReferences) {
  CartPoleSetup s;
  MultipleShootingNlp nlp(s.ocp);
  const Vector z = Vector::Random(nlp.n());
  const double at_zero = nlp.objective(z);
  EXPECT_GT(at_zero, 1e-3);
  nlp.setReferences(nlp.states(z), nlp.inputs(z));
  EXPECT_NEAR(nlp.objective(z), 0.0, 1e-14);
  Vector grad(nlp.n());
  nlp.gradient(z, grad);
  EXPECT_LT(grad.cwiseAbs().maxCoeff(), 1e-14);
  // Held references equal the same references spelt out per node.
  MultipleShootingNlp held(s.ocp);
  held.setReferences(Eigen::Vector4d(0.1, -0.2, 0.3, 0.4), Matrix::Constant(1, 1, 0.5));
  nlp.setReferences(Eigen::Vector4d(0.1, -0.2, 0.3, 0.4).replicate(1, 9),
                    Matrix::Constant(1, 8, 0.5));
  EXPECT_DOUBLE_EQ(held.objective(z), nlp.objective(z));
  EXPECT_NE(held.objective(z), at_zero);
}

// --- The MPC with any solver --------------------------------------------------------------------
// Double integrator, |F| <= 1, tracking a moving position reference: a small convex NLP that
// SLSQP and Ipopt both solve to high accuracy.
struct DoubleIntegratorMpc {
  octane::models::DoubleIntegrator model{1.0};
  octane::OptimalControlProblem ocp{model, 12, 0.1};
  DoubleIntegratorMpc() {
    ocp.addStageCost(std::make_unique<octane::QuadraticStateCost>(
        "x", Eigen::Vector2d(10.0, 1.0).asDiagonal().toDenseMatrix(), 1));
    ocp.addStageCost(std::make_unique<octane::QuadraticInputCost>("u", 2, Matrix::Identity(1, 1)),
                     0.1);
    ocp.addTerminalCost(
        std::make_unique<octane::QuadraticStateCost>("xN", 20.0 * Matrix::Identity(2, 2), 1));
    ocp.addStageConstraint(std::make_unique<octane::InputBounds>(
        "force", 2, Vector::Constant(1, -1.0), Vector::Constant(1, 1.0)));
  }
};

/// Position reference a + b sin(t): the NLP sees it at t + k dt.
class SineReference final : public octane::ReferenceTrajectory {
 public:
  SineReference(double a, double b) : a_(a), b_(b) {}
  int nx() const override { return 2; }
  int nu() const override { return 1; }
  void evaluate(double t, octane::VectorRef x, octane::VectorRef u) const override {
    x << a_ + b_ * std::sin(t), b_ * std::cos(t);
    u.setZero();
  }

 private:
  double a_, b_;
};

std::unique_ptr<octane::NlpSolver> tightIpopt() {
  octane::solvers::IpoptSettings s;
  s.tolerance = 1e-10;
  s.constraint_tolerance = 1e-10;
  return std::make_unique<octane::solvers::IpoptSolver>(s);
}

std::unique_ptr<octane::NlpSolver> slsqp() {
  octane::solvers::NloptSettings s;
  s.algorithm = octane::solvers::NloptAlgorithm::Slsqp;
  s.relative_x_tolerance = 1e-12;
  s.relative_f_tolerance = 1e-14;
  s.max_evaluations = 5000;
  return std::make_unique<octane::solvers::NloptSolver>(s);
}

/// One closed-loop step: the input for (t, x), then x advanced by the NLP's own prediction.
Vector step(octane::formulations::MultipleShootingController& mpc, double t, Vector& x,
            const octane::ReferenceTrajectory& reference) {
  Vector u(1);
  octane::ControllerStats stats;
  mpc.computeInput(t, x, reference, u, stats);
  EXPECT_EQ(stats.status, SolveStatus::Success)
      << mpc.name() << " at t = " << t << ": " << mpc.lastResult().solver_status;
  x = mpc.nlp().states(mpc.lastResult().x).col(1);
  return u;
}

// NLopt's SLSQP drives the same controller (equality continuity rows, input bounds, a shifted
// warm start of x): the inputs agree with Ipopt's to 1e-6 over cold and warm samples.
TEST(MultipleShootingController, NloptSlsqpGivesTheSameInputsAsIpopt) {
  DoubleIntegratorMpc p;
  using octane::formulations::MultipleShootingController;
  MultipleShootingController ipopt("ipopt", p.ocp, tightIpopt());
  MultipleShootingController nlopt("nlopt", p.ocp, slsqp());
  const SineReference reference(0.5, 0.3);
  Vector x_i = Eigen::Vector2d(-1.0, 0.0), x_n = x_i;
  ipopt.reset(0.0, x_i);
  nlopt.reset(0.0, x_n);
  for (int k = 0; k < 4; ++k) {
    const double t = 0.1 * k;
    const Vector u_i = step(ipopt, t, x_i, reference);
    const Vector u_n = step(nlopt, t, x_n, reference);
    EXPECT_NEAR(u_n[0], u_i[0], 1e-6) << "sample " << k;
  }
}

// One problem, two controllers with different solvers and references, used in alternation: the
// problem is only read, so each gives exactly the inputs it gives alone.
TEST(MultipleShootingController, OneProblemServesTwoControllersIndependently) {
  DoubleIntegratorMpc p;
  using octane::formulations::MultipleShootingController;
  const SineReference ref_a(0.5, 0.3), ref_b(-0.4, 0.1);
  const Eigen::Vector2d x0_a(-1.0, 0.0), x0_b(0.8, 0.2);
  constexpr int kSamples = 3;
  auto alone = [&](std::unique_ptr<octane::NlpSolver> solver, const octane::ReferenceTrajectory& r,
                   const Vector& x0) {
    MultipleShootingController c("alone", p.ocp, std::move(solver));
    Vector x = x0;
    c.reset(0.0, x);
    std::vector<Vector> u;
    for (int k = 0; k < kSamples; ++k) u.push_back(step(c, 0.1 * k, x, r));
    return u;
  };
  const auto u_a = alone(tightIpopt(), ref_a, x0_a);
  const auto u_b = alone(slsqp(), ref_b, x0_b);
  MultipleShootingController a("a", p.ocp, tightIpopt());
  MultipleShootingController b("b", p.ocp, slsqp());
  Vector x_a = x0_a, x_b = x0_b;
  a.reset(0.0, x_a);
  b.reset(0.0, x_b);
  for (int k = 0; k < kSamples; ++k) {
    EXPECT_EQ(step(a, 0.1 * k, x_a, ref_a), u_a[k]) << "sample " << k;
    EXPECT_EQ(step(b, 0.1 * k, x_b, ref_b), u_b[k]) << "sample " << k;
  }
  EXPECT_GT((u_a[0] - u_b[0]).cwiseAbs().maxCoeff(), 1e-3);  // they do differ
}

// --- COPS validation problems (octane/models/validation_problems.hpp) --------------------------
// Solves a validation problem by multiple shooting with Ipopt; returns h_f or t_f.
double solveValidation(const octane::models::ValidationProblem& problem,
                       const octane::IntegratorFactory& integrator = {}, double tolerance = 1e-8) {
  const MultipleShootingSettings base;
  MultipleShootingSettings settings = base;
  settings.free_final_time = true;
  settings.final_time_weight = problem.final_time_weight;
  settings.min_final_time = problem.min_final_time;
  settings.max_final_time = problem.max_final_time;
  settings.initial_final_time = problem.T_guess;
  MultipleShootingNlp nlp(*problem.ocp, settings, integrator);
  nlp.setInitialState(problem.x0);
  nlp.setInitialTrajectory(problem.X_guess, problem.U_guess, problem.T_guess);
  octane::solvers::IpoptSettings ipopt_settings;
  ipopt_settings.tolerance = tolerance;
  octane::solvers::IpoptSolver ipopt(ipopt_settings);
  const auto r = ipopt.solve(nlp);
  const int N = nlp.horizon();
  EXPECT_EQ(r.status, SolveStatus::Success) << "N = " << N << ": " << r.solver_status;
  std::cout << "[" << problem.model->name() << "] N = " << N << ": " << r.iterations
            << " iterations, " << r.timing.total << " s (integration " << r.timing.integration
            << " s)\n";
  return problem.reportedValue(r.objective, nlp.finalTime(r.x));
}

double solveGoddard(int N, const octane::IntegratorFactory& integrator = {}) {
  return solveValidation(octane::models::goddardRocketProblem(N), integrator);
}

TEST(MultipleShootingValidation, GoddardRocketFinalHeight) {
  constexpr double kPublished = 1.01283;  // COPS 3.0, nh = 400
  const double h100 = solveGoddard(100);
  const double h200 = solveGoddard(200);
  EXPECT_NEAR(h200, kPublished, 1e-3 * kPublished) << "h(100) = " << h100;
  // Converges as N grows: the finer grid is closer to the published value.
  EXPECT_LE(std::abs(h200 - kPublished), std::abs(h100 - kPublished) + 1e-6);
  std::cout.precision(8);
  std::cout << "[goddard] h_f(N=100) = " << h100 << ", h_f(N=200) = " << h200 << "\n";
}

// The same transcription with CVODES per interval: RK4 with 8 substeps is accurate to ~1e-9 at
// N = 50 here, CVODES to its tolerance, so both optima agree far below the discretisation error.
// Only the factory differs: MultipleShootingNlp does not know which integrator it runs.
TEST(MultipleShootingValidation, GoddardCvodesAgreesWithRk4) {
  octane::solvers::CvodeSettings cvodes;
  cvodes.rtol = 1e-10;
  cvodes.atol = 1e-12;
  cvodes.method = octane::solvers::CvodeMethod::Adams;
  const double h_rk4 = solveGoddard(50, octane::rk4Integrator({8}));
  const double h_cvodes = solveGoddard(50, octane::solvers::cvodesIntegrator(cvodes));
  std::cout.precision(10);
  std::cout << "[goddard N=50] h_f RK4x8 = " << h_rk4 << ", CVODES = " << h_cvodes << "\n";
  EXPECT_NEAR(h_cvodes, h_rk4, 1e-6 * h_rk4);
}

// --- COPS robot arm: minimum time --------------------------------------------------------------
double solveRobotArm(int N) {
  return solveValidation(octane::models::robotArmProblem(N), {}, 1e-8);
}

TEST(MultipleShootingValidation, RobotArmMinimumTime) {
  constexpr double kPublished = 9.14138;  // COPS 3.0, nh = 200
  const double t50 = solveRobotArm(50);
  const double t200 = solveRobotArm(200);
  EXPECT_NEAR(t200, kPublished, 1e-3 * kPublished) << "t_f(50) = " << t50;
  EXPECT_LE(std::abs(t200 - kPublished), std::abs(t50 - kPublished) + 1e-6);
  std::cout.precision(8);
  std::cout << "[robot arm] t_f(N=50) = " << t50 << ", t_f(N=200) = " << t200 << "\n";
}

}  // namespace
