// A user model written once, templated on the scalar (the cart-pole of
// octane/models/autodiff_cart_pole.hpp, derivatives by octane/core/autodiff.hpp), is solved by
// DMS-Ipopt, DMS-NLopt and, through the default realisation (LinearisedQlpv), the qLPV-NMPC, and
// each gives what the same transcription gives on the hand-written cart-pole. (The derivative
// conformance check of the model is in tests/conformance.)
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <utility>

#include "octane/core/finite_difference.hpp"
#include "octane/core/ode.hpp"
#include "octane/core/qlpv.hpp"
#include "octane/core/reference.hpp"
#include "octane/core/rk4.hpp"
#include "octane/formulations/multiple_shooting/multiple_shooting_nlp.hpp"
#include "octane/formulations/qlpv_mpc/qlpv_mpc.hpp"
#include "octane/models/validation/autodiff_cart_pole.hpp"
#include "octane/models/simple/cart_pole.hpp"
#include "octane/solvers/ipopt/ipopt_solver.hpp"
#include "octane/solvers/nlopt/nlopt_solver.hpp"

namespace {

using octane::Matrix;
using octane::SolveStatus;
using octane::Vector;

void addStabilisationTerms(octane::OptimalControlProblem& ocp) {
  ocp.addStageCost(std::make_unique<octane::QuadraticStateCost>(
      "state", Eigen::Vector4d(1.0, 5.0, 0.1, 0.1).asDiagonal().toDenseMatrix(), 1));
  ocp.addStageCost(std::make_unique<octane::QuadraticInputCost>("force", 4, Matrix::Identity(1, 1)),
                   0.01);
  ocp.addTerminalCost(
      std::make_unique<octane::QuadraticStateCost>("terminal", 10.0 * Matrix::Identity(4, 4), 1));
  ocp.addInputBound("cart force", -10.0, 10.0);
}

const Eigen::Vector4d kTilted(0.1, 0.3, 0.0, 0.0);

TEST(UserModel, AutodiffCartPoleEqualsTheHandWrittenOne) {
  octane::models::CartPole hand;
  auto ad = octane::models::makeAutoDiffCartPole();
  EXPECT_EQ(ad->stateNames(), hand.stateNames());
  EXPECT_EQ(ad->defaultParameters(), hand.defaultParameters());
  auto wh = hand.makeWorkspace();
  auto wa = ad->makeWorkspace();
  for (int i = 0; i < 20; ++i) {
    const Vector x = 2.0 * Vector::Random(4);
    const Vector u = 5.0 * Vector::Random(1);
    hand.calcDiff(x, u, *wh);
    ad->calcDiff(x, u, *wa);
    EXPECT_LT((wh->f - wa->f).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((wh->fx - wa->fx).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((wh->fu - wa->fu).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((wh->fp - wa->fp).cwiseAbs().maxCoeff(), 1e-11);
    const auto check = octane::checkDerivatives(*ad, x, u, ad->defaultParameters());
    EXPECT_TRUE(check.passed) << check.worst;
  }
}

// Open loop, both DMS solvers: the inputs on the autodiff model agree with those on the
// hand-written model (same transcription, same solver) and the two solvers agree.
TEST(UserModel, SolvedByDmsIpoptAndDmsNlopt) {
  octane::models::CartPole hand;
  auto ad = octane::models::makeAutoDiffCartPole();
  auto solveWith = [&](const octane::ContinuousDynamics& model, octane::NlpSolver& solver) {
    octane::OptimalControlProblem ocp(model, 10, 0.05);
    addStabilisationTerms(ocp);
    octane::formulations::MultipleShootingNlp nlp(ocp);
    nlp.setInitialState(kTilted);
    nlp.setInitialGuessBySimulation(Matrix::Zero(1, 10));
    const auto r = solver.solve(nlp);
    EXPECT_EQ(r.status, SolveStatus::Success) << model.name() << ": " << r.solver_status;
    return Matrix(nlp.inputs(r.x));
  };
  octane::solvers::IpoptSettings is;
  is.tolerance = 1e-10;
  octane::solvers::IpoptSolver ipopt(is);
  octane::solvers::NloptSolver nlopt;
  const Matrix u_ad_ipopt = solveWith(*ad, ipopt);
  const Matrix u_hand_ipopt = solveWith(hand, ipopt);
  const Matrix u_ad_nlopt = solveWith(*ad, nlopt);
  EXPECT_LT((u_ad_ipopt - u_hand_ipopt).cwiseAbs().maxCoeff(), 1e-8);
  // SLSQP stops on its relative tolerances: 6e-5 N of 10 N here.
  EXPECT_LT((u_ad_ipopt - u_ad_nlopt).cwiseAbs().maxCoeff(), 2e-4);
  EXPECT_GT(u_ad_ipopt.cwiseAbs().maxCoeff(), 1.0);  // it does push the pole back
}

// Closed loop with the qLPV-NMPC over the linearised realisation of the autodiff model: the same
// inputs as over the hand-written model's, and the pole comes upright.
TEST(UserModel, SolvedByTheQlpvNmpcThroughTheLinearisedRealisation) {
  octane::models::CartPole hand;
  auto ad = octane::models::makeAutoDiffCartPole();
  octane::ConstantReference reference(Vector::Zero(4), Vector::Zero(1));
  auto run = [&](const octane::ContinuousDynamics& model) {
    octane::OptimalControlProblem ocp(model, 20, 0.05);
    addStabilisationTerms(ocp);
    octane::LinearisedQlpv realisation(model, octane::rk4Integrator());
    octane::formulations::QlpvMpcController mpc("qlpv", ocp, realisation);
    auto ws = model.makeWorkspace();
    Vector x = kTilted;
    Vector u(1);
    Matrix inputs(1, 40);
    mpc.reset(0.0, x);
    octane::HeldInputOde ode(model);
    octane::Rk4Integrator plant(ode, {.substeps = 10});
    for (int k = 0; k < 40; ++k) {
      octane::ControllerStats stats;
      mpc.computeInput(0.05 * k, x, reference, u, stats);
      inputs.col(k) = u;
      plant.integrate(0.05 * k, 0.05 * (k + 1), x, u);
    }
    return std::make_pair(inputs, Vector(x));
  };
  const auto [u_ad, x_ad] = run(*ad);
  const auto [u_hand, x_hand] = run(hand);
  EXPECT_LT((u_ad - u_hand).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_LT(std::abs(x_ad[1]), 0.05) << x_ad.transpose();  // from 0.3 rad, after 2 s
}

}  // namespace
