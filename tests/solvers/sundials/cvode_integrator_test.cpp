#include "octane/solvers/sundials/cvode_integrator.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <unsupported/Eigen/MatrixFunctions>

#include "octane/core/error.hpp"
#include "octane/core/rk4.hpp"
#include "octane/testing/allocation_counter.hpp"
#include "test_systems.hpp"

namespace octane::solvers {
namespace {

using octane::testing::AllocationCounter;
using octane::testing::DampedPendulumOde;
using octane::testing::DoubleIntegratorOde;
using octane::testing::FailingOde;
using octane::testing::HarmonicOscillatorOde;
using octane::testing::LinearOde;
using octane::testing::mixedError;

// Expects fn to throw octane::Error whose message contains every one of the fragments.
template <class Fn>
void expectError(Fn&& fn, std::initializer_list<const char*> fragments) {
  try {
    fn();
    ADD_FAILURE() << "expected octane::Error";
  } catch (const Error& e) {
    for (const char* f : fragments) {
      EXPECT_NE(std::string(e.what()).find(f), std::string::npos)
          << "message '" << e.what() << "' lacks '" << f << "'";
    }
  }
}

class BothMethods : public ::testing::TestWithParam<CvodeMethod> {};

// The double integrator's solution is a quadratic polynomial; BDF and Adams of order >= 2 are exact
// for it up to the error control, so 1e-8 with rtol 1e-10 leaves a wide margin.
TEST_P(BothMethods, DoubleIntegratorMatchesPolynomial) {
  DoubleIntegratorOde ode;
  CvodeSettings settings;
  settings.method = GetParam();
  CvodeIntegrator cvode(ode, settings);
  Vector x(2), p(1);
  x << 0.3, -1.2;
  p << 2.5;
  const double t0 = 0.5, t1 = 3.0, T = t1 - t0;
  cvode.integrate(t0, t1, x, p);
  EXPECT_NEAR(x[0], 0.3 - 1.2 * T + 0.5 * 2.5 * T * T, 1e-8);
  EXPECT_NEAR(x[1], -1.2 + 2.5 * T, 1e-8);
  EXPECT_GT(cvode.lastCallStats().steps, 0);
  EXPECT_GT(cvode.lastCallStats().jacobian_evaluations, 0);  // analytic Jacobian is used
}

// Five periods of an oscillator with omega = 2. The tolerances bound the LOCAL error per step; the
// global error accumulates over the ~500 (Adams) to ~2700 (BDF) steps and over restarts. Measured:
// BDF reaches 4e-8 at the default rtol 1e-10 and 1.3e-9 at rtol 1e-12, so 1e-8 is asserted at
// rtol 1e-12 (margin ~8), and the defaults are held to 1e-6 (a factor ~100 above rtol 1e-10 is the
// expected accumulation, a factor 1e4 would mean the error control is broken).
TEST_P(BothMethods, HarmonicOscillatorOverSeveralPeriods) {
  HarmonicOscillatorOde ode;
  CvodeSettings tight;
  tight.method = GetParam();
  tight.rtol = 1e-12;
  tight.atol = 1e-14;
  CvodeSettings defaults;
  defaults.method = GetParam();
  const double omega = 2.0, q0 = 1.0, v0 = 0.5;
  const double T = 5.0 * 2.0 * M_PI / omega;
  const Vector exact = HarmonicOscillatorOde::exact(T, q0, v0, omega);
  Vector p(1);
  p << omega;
  for (const auto& [settings, tolerance] : {std::pair{tight, 1e-8}, std::pair{defaults, 1e-6}}) {
    CvodeIntegrator cvode(ode, settings);
    Vector x(2);
    x << q0, v0;
    cvode.integrate(0.0, T, x, p);
    EXPECT_LT((x - exact).lpNorm<Eigen::Infinity>(), tolerance) << "rtol " << settings.rtol;

    // Many short plant steps (each one a fresh CVodeReInit) end at the same point.
    x << q0, v0;
    const int n = 200;
    for (int k = 0; k < n; ++k) cvode.integrate(k * T / n, (k + 1) * T / n, x, p);
    EXPECT_LT((x - exact).lpNorm<Eigen::Infinity>(), tolerance) << "rtol " << settings.rtol;
    EXPECT_EQ(cvode.stats().calls, n + 1);
  }
}

TEST_P(BothMethods, DifferenceQuotientJacobianWhenSystemHasNone) {
  HarmonicOscillatorOde ode;
  ode.setWithJacobians(false);
  CvodeSettings settings;
  settings.method = GetParam();
  CvodeIntegrator cvode(ode, settings);
  EXPECT_FALSE(cvode.supportsSensitivities());
  Vector x(2), p(1);
  x << 1.0, 0.0;
  p << 1.0;
  cvode.integrate(0.0, 2.0 * M_PI, x, p);
  EXPECT_NEAR(x[0], 1.0, 1e-8);
  EXPECT_NEAR(x[1], 0.0, 1e-8);
  EXPECT_EQ(cvode.lastCallStats().jacobian_evaluations, 0);
  Matrix S_x(2, 2), S_p(2, 1);
  expectError([&] { cvode.integrateWithSensitivities(0.0, 1.0, x, p, S_x, S_p); },
              {"hasJacobians"});
}

INSTANTIATE_TEST_SUITE_P(Cvode, BothMethods,
                         ::testing::Values(CvodeMethod::Bdf, CvodeMethod::Adams),
                         [](const auto& info) {
                           return info.param == CvodeMethod::Bdf ? "Bdf" : "Adams";
                         });

struct SensitivityCase {
  const char* name;
  SensitivityMethod method;
  SensitivityTolerances tolerances;
  CvodeMethod lmm = CvodeMethod::Bdf;
  CvodeCorrector corrector = CvodeCorrector::Newton;
  CvodeLinearSolver linear_solver = CvodeLinearSolver::EigenLu;
};

class AllSensitivityMethods : public ::testing::TestWithParam<SensitivityCase> {};

// All nx + np = 5 directions requested in ONE solve (users.md item 6) and compared column by
// column with central differences of the integrator itself. Tolerance: the adaptive step sequence
// makes x(t1) a function of x0, p with jumps of the size of the local tolerance (1e-13 here), so
// the difference quotient with h = 1e-4 carries ~1e-13/1e-4 = 1e-9 of noise plus O(h^2) = 1e-8 of
// truncation; 1e-6 (relative to max(1, |entry|)) is met only if each direction is right.
TEST_P(AllSensitivityMethods, PendulumAllDirectionsMatchFiniteDifferences) {
  DampedPendulumOde ode;
  CvodeSettings settings;
  settings.rtol = 1e-12;
  settings.atol = 1e-13;
  settings.sensitivity_method = GetParam().method;
  settings.sensitivity_tolerances = GetParam().tolerances;
  settings.sensitivity_rtol = 1e-12;
  settings.sensitivity_atol = 1e-13;
  settings.method = GetParam().lmm;
  settings.corrector = GetParam().corrector;
  settings.linear_solver = GetParam().linear_solver;
  CvodeIntegrator cvode(ode, settings);
  Vector x0(2), p(3);
  x0 << 0.8, -0.4;
  p << 1.3, 0.25, 0.6;
  const double t0 = 0.2, t1 = 2.2;

  Vector x = x0;
  Matrix S_x(2, 2), S_p(2, 3);
  cvode.integrateWithSensitivities(t0, t1, x, p, S_x, S_p);
  EXPECT_GT(cvode.lastCallStats().sensitivity_rhs_evaluations, 0);

  Vector x_plain = x0;
  cvode.integrate(t0, t1, x_plain, p);
  EXPECT_LT((x - x_plain).lpNorm<Eigen::Infinity>(), 1e-9);

  Matrix fd_x, fd_p;
  octane::testing::centralDifferences(
      [&](Vector& xi, const Vector& pi) { cvode.integrate(t0, t1, xi, pi); }, x0, p, 1e-4, fd_x,
      fd_p);
  EXPECT_LT(mixedError(S_x, fd_x), 1e-6) << "S_x\n" << S_x << "\nFD\n" << fd_x;
  EXPECT_LT(mixedError(S_p, fd_p), 1e-6) << "S_p\n" << S_p << "\nFD\n" << fd_p;
  // The directions really differ, so a permutation or a repeated column could not pass.
  EXPECT_GT((S_p.col(0) - S_p.col(1)).norm(), 1e-2);
  EXPECT_GT((S_p.col(1) - S_p.col(2)).norm(), 1e-2);
}

INSTANTIATE_TEST_SUITE_P(
    Cvodes, AllSensitivityMethods,
    ::testing::Values(SensitivityCase{"StaggeredEstimated", SensitivityMethod::Staggered,
                                      SensitivityTolerances::Estimated},
                      SensitivityCase{"SimultaneousEstimated", SensitivityMethod::Simultaneous,
                                      SensitivityTolerances::Estimated},
                      SensitivityCase{"StaggeredScalar", SensitivityMethod::Staggered,
                                      SensitivityTolerances::Scalar},
                      SensitivityCase{"SundialsDenseLu", SensitivityMethod::Staggered,
                                      SensitivityTolerances::Estimated, CvodeMethod::Bdf,
                                      CvodeCorrector::Newton, CvodeLinearSolver::SundialsDense},
                      SensitivityCase{"AdamsFixedPointStaggered", SensitivityMethod::Staggered,
                                      SensitivityTolerances::Estimated, CvodeMethod::Adams,
                                      CvodeCorrector::FixedPoint},
                      SensitivityCase{"AdamsFixedPointSimultaneous",
                                      SensitivityMethod::Simultaneous,
                                      SensitivityTolerances::Estimated, CvodeMethod::Adams,
                                      CvodeCorrector::FixedPoint}),
    [](const auto& info) { return std::string(info.param.name); });

// An independent integrator (fixed-step RK4 differentiated exactly) with 4000 steps has global
// error ~ (5e-4)^4 * C, far below 1e-8; CVODES at rtol 1e-10 must agree to 1e-7.
TEST(Cvodes, PendulumSensitivitiesMatchFineRk4) {
  DampedPendulumOde ode;
  CvodeIntegrator cvode(ode);
  Rk4Settings rk4_settings;
  rk4_settings.substeps = 4000;
  Rk4Integrator rk4(ode, rk4_settings);
  Vector x0(2), p(3);
  x0 << -1.1, 0.9;
  p << 0.9, 0.4, -0.3;
  Vector x_c = x0, x_r = x0;
  Matrix Sx_c(2, 2), Sp_c(2, 3), Sx_r(2, 2), Sp_r(2, 3);
  cvode.integrateWithSensitivities(0.0, 2.0, x_c, p, Sx_c, Sp_c);
  rk4.integrateWithSensitivities(0.0, 2.0, x_r, p, Sx_r, Sp_r);
  EXPECT_LT((x_c - x_r).lpNorm<Eigen::Infinity>(), 1e-8);
  EXPECT_LT(mixedError(Sx_c, Sx_r), 1e-7);
  EXPECT_LT(mixedError(Sp_c, Sp_r), 1e-7);
}

// For x' = A x + B p, S_x = exp(A T) and S_p = A^{-1}(exp(A T) - I) B exactly.
TEST(Cvodes, LinearSystemSensitivitiesAreMatrixExponential) {
  LinearOde ode;
  CvodeIntegrator cvode(ode);
  const double T = 1.7;
  Vector x(3), p(2);
  x << 1.0, -2.0, 0.5;
  p << 0.3, -0.7;
  Matrix S_x(3, 3), S_p(3, 2);
  cvode.integrateWithSensitivities(0.0, T, x, p, S_x, S_p);
  const Matrix expAT = (ode.A() * T).exp();
  const Matrix expected_p = ode.A().lu().solve((expAT - Matrix::Identity(3, 3)) * ode.B());
  EXPECT_LT(mixedError(S_x, expAT), 1e-8) << S_x << "\n" << expAT;
  EXPECT_LT(mixedError(S_p, expected_p), 1e-8) << S_p << "\n" << expected_p;
}

// np = 0: only the initial-state directions. x' = -2 x gives S_x = exp(-2 T).
class DecayOde final : public OdeSystem {
 public:
  int nx() const override { return 1; }
  void rhs(double, const VectorCRef& x, const VectorCRef&, VectorRef xdot) override {
    xdot[0] = -2.0 * x[0];
  }
  bool hasJacobians() const override { return true; }
  void jacobians(double, const VectorCRef&, const VectorCRef&, MatrixRef J_x, MatrixRef) override {
    J_x(0, 0) = -2.0;
  }
};

TEST(Cvodes, NoParametersOnlyStateDirections) {
  DecayOde ode;
  CvodeIntegrator cvode(ode);
  Vector x(1);
  x << 3.0;
  Matrix S_x(1, 1), S_p(1, 0);
  cvode.integrateWithSensitivities(0.0, 1.5, x, Vector(), S_x, S_p);
  EXPECT_NEAR(x[0], 3.0 * std::exp(-3.0), 1e-9);
  EXPECT_NEAR(S_x(0, 0), std::exp(-3.0), 1e-9);
}

TEST(Cvodes, ZeroLengthIntervalIsIdentity) {
  DampedPendulumOde ode;
  CvodeIntegrator cvode(ode);
  Vector x(2), p(3);
  x << 0.1, 0.2;
  p << 1.0, 0.1, 0.0;
  Matrix S_x = Matrix::Constant(2, 2, 7.0), S_p = Matrix::Constant(2, 3, 7.0);
  cvode.integrateWithSensitivities(1.0, 1.0, x, p, S_x, S_p);
  EXPECT_EQ(x, (Vector(2) << 0.1, 0.2).finished());
  EXPECT_EQ(S_x, Matrix::Identity(2, 2));
  EXPECT_EQ(S_p, Matrix::Zero(2, 3));
}

TEST(CvodeSettings, BadValuesNameTheSetting) {
  auto bad = [](auto change, const char* name) {
    CvodeSettings s;
    change(s);
    expectError([&] { s.validate(); }, {name});
    HarmonicOscillatorOde ode;
    expectError([&] { CvodeIntegrator cvode(ode, s); }, {name});
  };
  const double nan = std::nan("");
  bad([](CvodeSettings& s) { s.rtol = 0.0; }, "rtol");
  bad([](CvodeSettings& s) { s.rtol = -1e-6; }, "rtol");
  bad([&](CvodeSettings& s) { s.rtol = nan; }, "rtol");
  bad([&](CvodeSettings& s) { s.atol = nan; }, "atol");
  bad([](CvodeSettings& s) { s.atol = 0.0; }, "atol");
  bad([](CvodeSettings& s) { s.max_steps = 0; }, "max_steps");
  bad([](CvodeSettings& s) { s.max_step_size = -1.0; }, "max_step_size");
  bad([&](CvodeSettings& s) { s.max_step_size = nan; }, "max_step_size");
  bad([](CvodeSettings& s) { s.max_order = 6; }, "max_order");
  bad([](CvodeSettings& s) { s.max_nonfinite_retries = -1; }, "max_nonfinite_retries");
  bad([](CvodeSettings& s) { s.sensitivity_rtol = 0.0; }, "sensitivity_rtol");
  bad([&](CvodeSettings& s) { s.sensitivity_atol = nan; }, "sensitivity_atol");
  bad([](CvodeSettings& s) { s.linear_solver_setup_frequency = -1; },
      "linear_solver_setup_frequency");
  bad([](CvodeSettings& s) { s.jacobian_evaluation_frequency = -2; },
      "jacobian_evaluation_frequency");
  bad([](CvodeSettings& s) { s.initial_step = -1e-3; }, "initial_step");
  bad([&](CvodeSettings& s) { s.initial_step = nan; }, "initial_step");
  bad([](CvodeSettings& s) { s.corrector = static_cast<CvodeCorrector>(7); }, "corrector");
  bad([](CvodeSettings& s) { s.linear_solver = static_cast<CvodeLinearSolver>(7); },
      "linear_solver");
  CvodeSettings adams;
  adams.method = CvodeMethod::Adams;
  adams.max_order = 12;
  EXPECT_NO_THROW(adams.validate());
  EXPECT_NO_THROW(CvodeSettings{}.validate());
}

// Through the Integrator interface (what transcriptions see), made by cvodesIntegrator(): the
// same numbers as direct calls of an integrator with the same settings.
TEST(Cvodes, FactoryIntegratorThroughTheInterfaceMatchesDirectCalls) {
  DampedPendulumOde ode;
  CvodeSettings settings;
  settings.rtol = 1e-9;
  settings.method = CvodeMethod::Adams;
  const std::unique_ptr<octane::Integrator> made = cvodesIntegrator(settings)(ode);
  ASSERT_NE(made, nullptr);
  octane::Integrator& integrator = *made;
  EXPECT_EQ(integrator.name(), "cvodes");
  EXPECT_EQ(integrator.nx(), 2);
  EXPECT_EQ(integrator.np(), 3);
  EXPECT_TRUE(integrator.supportsSensitivities());
  CvodeIntegrator direct(ode, settings);
  Vector x0(2), p(3);
  x0 << -1.1, 0.9;
  p << 0.9, 0.4, -0.3;
  Vector x_i = x0, x_d = x0;
  integrator.integrate(0.0, 1.3, x_i, p);
  direct.integrate(0.0, 1.3, x_d, p);
  EXPECT_EQ(x_i, x_d);
  Matrix Sx_i(2, 2), Sp_i(2, 3), Sx_d(2, 2), Sp_d(2, 3);
  x_i = x0;
  x_d = x0;
  integrator.integrateWithSensitivities(0.0, 1.3, x_i, p, Sx_i, Sp_i);
  direct.integrateWithSensitivities(0.0, 1.3, x_d, p, Sx_d, Sp_d);
  EXPECT_EQ(x_i, x_d);
  EXPECT_EQ(Sx_i, Sx_d);
  EXPECT_EQ(Sp_i, Sp_d);
}

// A bad setting is an error of the cvodesIntegrator() call itself, before any integrator exists.
TEST(Cvodes, FactoryRejectsBadSettingsEagerly) {
  CvodeSettings s;
  s.rtol = -1.0;
  expectError([&] { (void)cvodesIntegrator(s); }, {"CvodeSettings.rtol"});
  s = CvodeSettings{};
  s.max_steps = 0;
  expectError([&] { (void)cvodesIntegrator(s); }, {"CvodeSettings.max_steps"});
}

TEST(Cvode, BadArgumentsAreReported) {
  DampedPendulumOde ode;
  CvodeIntegrator cvode(ode);
  Vector x(2), p(3), short_p(2);
  x << 0.1, 0.2;
  p << 1.0, 0.1, 0.0;
  expectError([&] { cvode.integrate(0.0, 1.0, x, short_p); }, {"parameters p", "size 3"});
  Vector long_x(3);
  long_x.setZero();
  expectError([&] { cvode.integrate(0.0, 1.0, long_x, p); }, {"state x", "size 2"});
  Vector nan_x = x;
  nan_x[1] = std::nan("");
  expectError([&] { cvode.integrate(0.0, 1.0, nan_x, p); }, {"state x", "entry 1"});
  expectError([&] { cvode.integrate(1.0, 0.5, x, p); }, {"t1", "before t0"});
  expectError([&] { cvode.integrate(0.0, std::nan(""), x, p); }, {"t1"});
  Matrix S_x(2, 2), S_p_bad(2, 2);
  expectError([&] { cvode.integrateWithSensitivities(0.0, 1.0, x, p, S_x, S_p_bad); },
              {"S_p", "2 x 3"});
}

// A right-hand side that turns NaN at t = 0.75: CVODE retries smaller steps (the budget
// max_nonfinite_retries), then stops; the error names the flag, the time reached and the bad
// entry, and comes back after a few dozen steps, not after creeping up to max_steps.
TEST(Cvode, NonFiniteRightHandSideFailsWithTimeAndFlag) {
  FailingOde ode(0.75);
  CvodeIntegrator cvode(ode);
  Vector x(2);
  x << 1.0, 0.0;
  const auto start = std::chrono::steady_clock::now();
  expectError([&] { cvode.integrate(0.0, 2.0, x, Vector()); },
              {"CV_RHSFUNC_FAIL", "at t = 0.75", "x'[1] = nan"});
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5));
  EXPECT_LT(cvode.lastCallStats().steps, 1000);
  // The integrator remains usable afterwards.
  x << 1.0, 0.0;
  cvode.integrate(0.0, 0.5, x, Vector());
  EXPECT_NEAR(x[0], std::cos(0.5), 1e-8);
}

TEST(Cvode, TooManyStepsReportsFlagName) {
  HarmonicOscillatorOde ode;
  CvodeSettings settings;
  settings.max_steps = 5;
  CvodeIntegrator cvode(ode, settings);
  Vector x(2), p(1);
  x << 1.0, 0.0;
  p << 10.0;
  expectError([&] { cvode.integrate(0.0, 10.0, x, p); }, {"CV_TOO_MUCH_WORK", "at t = "});
}

// The constructor's warm-up integration (which moves CVODE's lazy allocation out of the first call)
// is not subject to the user's step budget: even max_steps = 1 constructs, and then fails where
// the budget is too small.
TEST(Cvode, TinyStepBudgetConstructsAndFailsOnlyWhereItIsTooSmall) {
  HarmonicOscillatorOde ode;
  CvodeSettings settings;
  settings.max_steps = 1;
  CvodeIntegrator cvode(ode, settings);
  EXPECT_EQ(cvode.settings().max_steps, 1);
  Vector x(2), p(1);
  x << 1.0, 0.0;
  p << 10.0;
  expectError([&] { cvode.integrate(0.0, 10.0, x, p); }, {"CV_TOO_MUCH_WORK"});
  EXPECT_EQ(cvode.lastCallStats().steps, 1);
}

class ThrowingOde final : public OdeSystem {
 public:
  int nx() const override { return 1; }
  void rhs(double t, const VectorCRef& x, const VectorCRef&, VectorRef xdot) override {
    if (t > 0.5) throw std::runtime_error("model lost its mind");
    xdot[0] = -x[0];
  }
};

TEST(Cvode, ExceptionInSystemBecomesErrorWithTime) {
  ThrowingOde ode;
  CvodeIntegrator cvode(ode);
  Vector x(1);
  x << 1.0;
  expectError([&] { cvode.integrate(0.0, 1.0, x, Vector()); }, {"model lost its mind", "at t = "});
}

// Hot-path proof: every call (plain from the first one, sensitivities after the first) runs
// without a single heap allocation, including CVodeReInit/CVodeSensReInit inside.
TEST(Cvode, NoAllocationInIntegrate) {
  ASSERT_TRUE(octane::testing::allocationCountingWorks());
  for (auto method : {CvodeMethod::Bdf, CvodeMethod::Adams}) {
    for (auto ism : {SensitivityMethod::Staggered, SensitivityMethod::Simultaneous}) {
      for (auto corrector : {CvodeCorrector::Newton, CvodeCorrector::FixedPoint}) {
        SCOPED_TRACE(std::string(method == CvodeMethod::Bdf ? "BDF" : "Adams") +
                     (ism == SensitivityMethod::Staggered ? " staggered" : " simultaneous") +
                     (corrector == CvodeCorrector::Newton ? " Newton" : " fixed point"));
        DampedPendulumOde ode;
        CvodeSettings settings;
        settings.method = method;
        settings.sensitivity_method = ism;
        settings.corrector = corrector;
        CvodeIntegrator cvode(ode, settings);
        Vector x(2), p(3);
        x << 0.4, 0.1;
        p << 1.0, 0.2, 0.1;
        Matrix S_x(2, 2), S_p(2, 3);
        {
          AllocationCounter count;
          cvode.integrate(0.0, 0.01, x, p);
          cvode.integrate(0.01, 0.02, x, p);
          EXPECT_EQ(count.allocations(), 0);
        }
        cvode.integrateWithSensitivities(0.02, 0.03, x, p, S_x, S_p);
        {
          AllocationCounter count;
          for (int k = 3; k < 20; ++k) {
            cvode.integrateWithSensitivities(k * 0.01, (k + 1) * 0.01, x, p, S_x, S_p);
            cvode.integrate(k * 0.01, (k + 1) * 0.01, x, p);
          }
          EXPECT_EQ(count.allocations(), 0);
        }
      }
    }
  }
}

// The choices that only change how CVODE works (linear solver, corrector, how often the Newton
// matrix is set up, the first step) reach the same solution to the tolerance: the pendulum from
// the same state, against the defaults.
TEST(Cvodes, WorkChoicesKeepTheSolutionWithinTolerance) {
  DampedPendulumOde ode;
  Vector x0(2), p(3);
  x0 << 0.8, -0.4;
  p << 1.3, 0.25, 0.6;
  auto solve = [&](const CvodeSettings& s, Vector& x, Matrix& S_x, Matrix& S_p) {
    CvodeIntegrator cvode(ode, s);
    x = x0;
    S_x.resize(2, 2);
    S_p.resize(2, 3);
    cvode.integrateWithSensitivities(0.0, 1.5, x, p, S_x, S_p);
    return cvode.lastCallStats();
  };
  CvodeSettings base;
  base.rtol = 1e-10;
  base.atol = 1e-12;
  Vector x_ref;
  Matrix Sx_ref, Sp_ref;
  solve(base, x_ref, Sx_ref, Sp_ref);
  auto expectClose = [&](const CvodeSettings& s, const char* what) {
    SCOPED_TRACE(what);
    Vector x;
    Matrix S_x, S_p;
    solve(s, x, S_x, S_p);
    EXPECT_LT((x - x_ref).lpNorm<Eigen::Infinity>(), 1e-8);
    EXPECT_LT(mixedError(S_x, Sx_ref), 1e-7);
    EXPECT_LT(mixedError(S_p, Sp_ref), 1e-7);
  };
  CvodeSettings s = base;
  s.linear_solver = CvodeLinearSolver::SundialsDense;
  expectClose(s, "SUNDIALS' dense LU");
  s = base;
  s.linear_solver_setup_frequency = 1;
  s.jacobian_evaluation_frequency = 1;
  expectClose(s, "Newton matrix every step");
  s = base;
  s.initial_step = 1e-6;
  expectClose(s, "initial step");
  s = base;
  s.method = CvodeMethod::Adams;
  s.corrector = CvodeCorrector::FixedPoint;
  const IntegratorStats fixed_point = [&] {
    Vector x;
    Matrix S_x, S_p;
    return solve(s, x, S_x, S_p);
  }();
  expectClose(s, "Adams, fixed point");
  EXPECT_EQ(fixed_point.linear_solver_setups, 0);  // no Newton matrix at all
  EXPECT_EQ(fixed_point.jacobian_evaluations, fixed_point.sensitivity_rhs_evaluations);
}

// SUNDIALS' and Eigen's LU give the same steps (the same Newton iterates up to rounding): the
// counters of a whole integration agree exactly on a problem without close decisions.
TEST(Cvodes, EigenLuTakesTheStepsOfSundialsDenseLu) {
  DampedPendulumOde ode;
  Vector p(3);
  p << 1.3, 0.25, 0.6;
  IntegratorStats stats[2];
  Vector x[2];
  for (int i = 0; i < 2; ++i) {
    CvodeSettings s;
    s.rtol = 1e-8;
    s.atol = 1e-10;
    s.linear_solver = i == 0 ? CvodeLinearSolver::EigenLu : CvodeLinearSolver::SundialsDense;
    CvodeIntegrator cvode(ode, s);
    x[i] = Vector(2);
    x[i] << 0.8, -0.4;
    cvode.integrate(0.0, 2.0, x[i], p);
    stats[i] = cvode.lastCallStats();
  }
  EXPECT_EQ(stats[0].steps, stats[1].steps);
  EXPECT_EQ(stats[0].nonlinear_iterations, stats[1].nonlinear_iterations);
  EXPECT_EQ(stats[0].linear_solver_setups, stats[1].linear_solver_setups);
  EXPECT_LT((x[0] - x[1]).lpNorm<Eigen::Infinity>(), 1e-12);
}

}  // namespace
}  // namespace octane::solvers
