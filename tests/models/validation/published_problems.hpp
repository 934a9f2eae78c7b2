#pragma once
// Five optimal control problems with exactly known optima, written in octane's problem API as a
// user would write them: dynamics and nonlinear terms once, templated on the scalar
// (octane/core/autodiff.hpp), continuous-time costs (Lagrange and Mayer terms), free final time,
// integral and path constraints. docs/published_problems.md states each problem, the source of
// its optimum and the convergence of the discrete optimum in the number of intervals N.
//
// Each builder returns the problem on N intervals, its fixed initial state, an initial guess and
// the known optimal objective. solve() transcribes it by direct multiple shooting (RK4, one step
// per interval) and solves it with Ipopt.

#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <string>

#include "octane/core/autodiff.hpp"
#include "octane/core/constraint.hpp"
#include "octane/core/cost.hpp"
#include "octane/core/problem.hpp"
#include "octane/formulations/multiple_shooting/multiple_shooting_nlp.hpp"
#include "octane/models/simple/double_integrator.hpp"
#include "octane/solvers/ipopt/ipopt_solver.hpp"

namespace published {

using octane::Matrix;
using octane::Vector;
inline constexpr double kInf = std::numeric_limits<double>::infinity();

struct Problem {
  std::string name;
  std::unique_ptr<octane::ContinuousDynamics> model;
  std::unique_ptr<octane::OptimalControlProblem> ocp;  // borrows *model
  Vector x0;
  Matrix U_guess;  // nu x N, simulated from x0 for the state guess
  double T_guess = 1.0;
  double optimum = 0.0;  // the exact optimal objective
};

/// Fixes x_N entrywise (NaN: free) by terminal state bounds.
inline void fixFinalState(octane::OptimalControlProblem& ocp, const Vector& xN) {
  Vector lo = xN, hi = xN;
  for (int i = 0; i < xN.size(); ++i) {
    if (std::isnan(xN[i])) {
      lo[i] = -kInf;
      hi[i] = kInf;
    }
  }
  ocp.addTerminalConstraint(std::make_unique<octane::StateBounds>("final state", lo, hi, ocp.nu()));
}

// (1) Free final time with a running cost: a unit mass moved rest to rest over a unit distance,
// x'' = u, minimising int_0^T (1 + u^2) dt over the final time T too. For a fixed T the optimal
// effort is int u^2 = 12 / T^3, so J(T) = T + 12 / T^3, minimal where T^4 = 36:
// T* = sqrt(6), J* = sqrt(6) + 2 / sqrt(6) = 8 / sqrt(6).
inline Problem restToRestFreeTime(int N) {
  Problem p;
  p.name = "rest-to-rest, free T";
  p.model = std::make_unique<octane::models::DoubleIntegrator>(1.0);
  p.ocp = std::make_unique<octane::OptimalControlProblem>(
      *p.model, N, octane::FreeFinalTime{.lower = 0.5, .upper = 10.0, .guess = 2.0});
  p.ocp->addLagrangeTerm(octane::makeAutoDiffCost<2, 1>(
      "time and effort", [](const auto&, const auto& u) { return 1.0 + u[0] * u[0]; }));
  fixFinalState(*p.ocp, Vector::Unit(2, 0));
  p.x0 = Vector::Zero(2);
  p.U_guess = Matrix::Zero(1, N);
  for (int k = 0; k < N; ++k) p.U_guess(0, k) = k < N / 2 ? 1.0 : -1.0;
  p.T_guess = 2.0;
  p.optimum = 8.0 / std::sqrt(6.0);
  return p;
}

// (2) An integral (isoperimetric) constraint, Dido's problem: the curve y(t) on [0, 1] with
// y(0) = y(1) = 0 and length int sqrt(1 + y'^2) dt = L enclosing the largest area int y dt. The
// optimum is a circular arc; for the arc of half-angle pi/4 over the unit chord (radius
// 1/sqrt(2)), L = pi / (2 sqrt(2)) and the area is pi/8 - 1/4. Minimising -area: J* = 1/4 - pi/8.
inline Problem didoIsoperimetric(int N) {
  Problem p;
  p.name = "Dido (isoperimetric)";
  p.model = octane::makeAutoDiffDynamics<1, 1>(
      "curve", [](const auto&, const auto& u, const auto&, auto& xdot) { xdot[0] = u[0]; },
      {"height"}, {"slope"});
  p.ocp = std::make_unique<octane::OptimalControlProblem>(*p.model, N, 1.0 / N);
  p.ocp->addLagrangeTerm(octane::makeAutoDiffCost<1, 1>(
      "minus area", [](const auto& x, const auto&) { return -x[0]; },
      /*depends_on_input=*/false));
  const double L = std::numbers::pi / (2.0 * std::sqrt(2.0));
  p.ocp->addIntegralConstraint(octane::makeAutoDiffConstraint<1, 1, 1>(
      "length",
      [](const auto&, const auto& u, auto& g) {
        using std::sqrt;
        g[0] = sqrt(1.0 + u[0] * u[0]);
      },
      Vector::Constant(1, L), Vector::Constant(1, L)));
  fixFinalState(*p.ocp, Vector::Zero(1));
  p.x0 = Vector::Zero(1);
  p.U_guess = Matrix::Zero(1, N);
  for (int k = 0; k < N; ++k) p.U_guess(0, k) = 1.0 - 2.0 * (k + 0.5) / N;  // y = t (1 - t)
  p.optimum = 0.25 - std::numbers::pi / 8.0;
  return p;
}

// (3) A path state constraint: Bryson's double integrator with a bounded position. x'' = u,
// (x, v)(0) = (0, 1), (x, v)(1) = (0, -1), x(t) <= l, minimising 1/2 int_0^1 u^2 dt. For
// l <= 1/6 the bound is touched along an arc and J* = 4 / (9 l); here l = 1/9, J* = 4.
inline Problem brysonStateConstrained(int N) {
  Problem p;
  p.name = "Bryson, x <= 1/9";
  p.model = std::make_unique<octane::models::DoubleIntegrator>(1.0);
  p.ocp = std::make_unique<octane::OptimalControlProblem>(*p.model, N, 1.0 / N);
  p.ocp->addLagrangeTerm(
      std::make_unique<octane::QuadraticInputCost>("effort", 2, Matrix::Identity(1, 1)));
  p.ocp->addStateBound("position", -kInf, 1.0 / 9.0);
  fixFinalState(*p.ocp, (Vector(2) << 0.0, -1.0).finished());
  p.x0 = (Vector(2) << 0.0, 1.0).finished();
  p.U_guess = Matrix::Constant(1, N, -2.0);
  p.optimum = 4.0;
  return p;
}

// (4) A Mayer objective: the brachistochrone in minimum time, no running cost. With y downward,
// x' = v sin(theta), y' = v cos(theta), v' = g cos(theta), from rest at the origin to (pi, 2)
// with g = 1: the cycloid of radius 1 reaches its lowest point there at T* = pi sqrt(R / g) = pi.
inline Problem brachistochrone(int N) {
  Problem p;
  p.name = "brachistochrone";
  p.model =
      octane::makeAutoDiffDynamics<3, 1>("bead",
                                         [](const auto& x, const auto& u, const auto&, auto& xdot) {
                                           using std::cos;
                                           using std::sin;
                                           xdot[0] = x[2] * sin(u[0]);
                                           xdot[1] = x[2] * cos(u[0]);
                                           xdot[2] = cos(u[0]);  // g = 1
                                         },
                                         {"x", "y", "speed"}, {"angle"});
  p.ocp = std::make_unique<octane::OptimalControlProblem>(
      *p.model, N, octane::FreeFinalTime{.lower = 0.5, .upper = 10.0, .guess = 4.0});
  p.ocp->addMayerTerm(octane::makeAutoDiffCost<4, 0>(
      "final time", [](const auto& w, const auto&) { return w[3]; }));
  p.ocp->addInputBound("angle", 0.0, std::numbers::pi);
  fixFinalState(*p.ocp, (Vector(3) << std::numbers::pi, 2.0, std::nan("")).finished());
  p.x0 = Vector::Zero(3);
  p.U_guess = Matrix::Zero(1, N);
  for (int k = 0; k < N; ++k) p.U_guess(0, k) = std::numbers::pi / 2.0 * (k + 0.5) / N;
  p.T_guess = 4.0;
  p.optimum = std::numbers::pi;
  return p;
}

// (5) A nonlinear running cost: the minimal surface of revolution. The curve y(t), t in [0, 1],
// with y(0) = y(1) = cosh(1/2) whose surface of revolution about the t axis has the least area
// 2 pi int y sqrt(1 + y'^2) dt: the catenary y = cosh(t - 1/2), with
// J* = int_{-1/2}^{1/2} cosh^2 = (1 + sinh 1) / 2 (the area over 2 pi).
inline Problem minimalSurface(int N) {
  Problem p;
  p.name = "minimal surface";
  p.model = octane::makeAutoDiffDynamics<1, 1>(
      "profile", [](const auto&, const auto& u, const auto&, auto& xdot) { xdot[0] = u[0]; },
      {"radius"}, {"slope"});
  p.ocp = std::make_unique<octane::OptimalControlProblem>(*p.model, N, 1.0 / N);
  p.ocp->addLagrangeTerm(
      octane::makeAutoDiffCost<1, 1>("area / (2 pi)", [](const auto& x, const auto& u) {
        using std::sqrt;
        return x[0] * sqrt(1.0 + u[0] * u[0]);
      }));
  fixFinalState(*p.ocp, Vector::Constant(1, std::cosh(0.5)));
  p.x0 = Vector::Constant(1, std::cosh(0.5));
  p.U_guess = Matrix::Zero(1, N);
  p.optimum = 0.5 * (1.0 + std::sinh(1.0));
  return p;
}

struct Solution {
  octane::NlpResult result;
  double objective = 0.0;
  double final_time = 0.0;
};

/// Direct multiple shooting (RK4, one step per interval, the exact Hessian of the costs with
/// differenced constraint curvature) and Ipopt at tolerance 1e-10.
inline Solution solve(Problem& p) {
  octane::formulations::MultipleShootingNlp nlp(*p.ocp);
  nlp.setInitialState(p.x0);
  nlp.setInitialGuessBySimulation(p.U_guess, p.ocp->hasFreeFinalTime() ? p.T_guess : 0.0);
  octane::solvers::IpoptSettings s;
  s.tolerance = 1e-10;
  s.constraint_tolerance = 1e-10;
  octane::solvers::IpoptSolver ipopt(s);
  Solution sol;
  sol.result = ipopt.solve(nlp);
  sol.objective = sol.result.objective;
  sol.final_time = nlp.finalTime(sol.result.x);
  return sol;
}

}  // namespace published
