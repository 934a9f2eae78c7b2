#include "octane/core/finite_difference.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "octane/core/error.hpp"
#include "octane/core/rk4.hpp"

namespace {

using octane::DynamicsData;
using octane::Vector;
using octane::VectorCRef;

/// A pendulum whose derivative can be deliberately broken, to show the checker can fail.
class Pendulum final : public octane::ContinuousDynamics {
 public:
  explicit Pendulum(bool broken) : ContinuousDynamics("pendulum", 2, 1, 1), broken_(broken) {
    setDefaultParameters(Vector::Constant(1, 9.81));
  }

 protected:
  void doCalc(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p,
              DynamicsData& d) const override {
    d.f[0] = x[1];
    d.f[1] = -p[0] * std::sin(x[0]) + u[0];
  }
  void doCalcDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p,
                  DynamicsData& d) const override {
    doCalc(x, u, p, d);
    d.fx << 0.0, 1.0, -p[0] * std::cos(x[0]) * (broken_ ? 1.01 : 1.0), 0.0;
    d.fu << 0.0, 1.0;
    d.fp << 0.0, -std::sin(x[0]);
  }

 private:
  bool broken_;
};

TEST(FiniteDifference, AcceptsCorrectAndRejectsWrongJacobians) {
  Vector x(2), u(1);
  x << 0.7, -0.3;
  u << 0.2;
  Pendulum good(false);
  const auto ok = octane::checkDerivatives(good, x, u, good.defaultParameters());
  EXPECT_TRUE(ok.passed) << ok.worst;
  EXPECT_LT(ok.max_error, 1e-8);

  Pendulum bad(true);
  const auto fail = octane::checkDerivatives(bad, x, u, bad.defaultParameters());
  EXPECT_FALSE(fail.passed);
  EXPECT_NE(fail.worst.find("fx(1,0)"), std::string::npos) << fail.worst;
}

TEST(FiniteDifference, SettingsAreValidated) {
  octane::FiniteDifferenceSettings s;
  s.relative_step = 0.0;
  EXPECT_THROW(s.validate(), octane::Error);
}

// flowDifferences (the central differences of an integrator's flow) on x' = -k x + p, whose flow
// over dt is x e^{-k dt} + p (1 - e^{-k dt}) / k: its columns are the exact sensitivities up to
// the integrator's and the differences' errors; bad sizes and steps are named errors.
// columnRelativeDifference scales each column by max(1, its largest entry).
TEST(FiniteDifference, FlowDifferencesAreTheFlowsSensitivities) {
  class Decay final : public octane::OdeSystem {
   public:
    int nx() const override { return 1; }
    int np() const override { return 1; }
    void rhs(double, const octane::VectorCRef& x, const octane::VectorCRef& p,
             octane::VectorRef xdot) override {
      xdot[0] = -2.0 * x[0] + p[0];
    }
    bool hasJacobians() const override { return true; }
    void jacobians(double, const octane::VectorCRef&, const octane::VectorCRef&,
                   octane::MatrixRef J_x, octane::MatrixRef J_p) override {
      J_x(0, 0) = -2.0;
      J_p(0, 0) = 1.0;
    }
  } ode;
  octane::Rk4Integrator rk4(ode, {.substeps = 200});
  const octane::Vector x = octane::Vector::Constant(1, 0.7), p = octane::Vector::Constant(1, 3.0);
  const octane::Matrix D = octane::flowDifferences(rk4, 0.0, 0.5, x, p, 1e-6);
  ASSERT_EQ(D.rows(), 1);
  ASSERT_EQ(D.cols(), 2);
  EXPECT_NEAR(D(0, 0), std::exp(-1.0), 1e-9);
  EXPECT_NEAR(D(0, 1), (1.0 - std::exp(-1.0)) / 2.0, 1e-9);
  EXPECT_THROW((void)octane::flowDifferences(rk4, 0.0, 0.5, octane::Vector::Zero(2), p, 1e-6),
               octane::Error);
  EXPECT_THROW((void)octane::flowDifferences(rk4, 0.0, 0.5, x, p, 0.0), octane::Error);

  octane::Matrix A(2, 2), B(2, 2);
  B << 10.0, 0.1, -20.0, 0.2;
  A = B;
  A(1, 0) += 0.5;   // column 0: 0.5 / 20
  A(0, 1) += 0.01;  // column 1: 0.01 / max(1, 0.2)
  EXPECT_DOUBLE_EQ(octane::columnRelativeDifference(A, B), 0.025);
  EXPECT_THROW((void)octane::columnRelativeDifference(A, octane::Matrix::Zero(2, 3)),
               octane::Error);
}

}  // namespace
