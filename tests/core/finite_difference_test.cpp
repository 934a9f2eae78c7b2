#include "octane/core/finite_difference.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "octane/core/error.hpp"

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

}  // namespace
