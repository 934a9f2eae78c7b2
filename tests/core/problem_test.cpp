#include "octane/core/problem.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "octane/core/error.hpp"
#include "octane/models/simple/double_integrator.hpp"
#include "octane/testing/error_message.hpp"

namespace {

using octane::Matrix;
using octane::Vector;

using octane::testing::messageOf;

TEST(OptimalControlProblem, ComposesTerms) {
  octane::models::DoubleIntegrator model;
  octane::OptimalControlProblem ocp(model, 10, 0.1);
  ocp.addStageCost(std::make_unique<octane::QuadraticStateCost>("x", Matrix::Identity(2, 2), 1));
  ocp.addStageCost(std::make_unique<octane::QuadraticInputCost>("u", 2, Matrix::Identity(1, 1)));
  ocp.addTerminalCost(
      std::make_unique<octane::QuadraticStateCost>("xN", Matrix::Identity(2, 2), 1));
  ocp.addStageConstraint(std::make_unique<octane::InputBounds>("force", 2, Vector::Constant(1, -1),
                                                               Vector::Constant(1, 1)));
  EXPECT_NO_THROW(ocp.validate());
  EXPECT_EQ(ocp.stageCost().size(), 2u);
  EXPECT_EQ(ocp.terminalCost().size(), 1u);
  EXPECT_EQ(ocp.stageConstraints().size(), 1u);
}

TEST(OptimalControlProblem, BadInputNamesTheOffender) {
  octane::models::DoubleIntegrator model;
  EXPECT_NE(messageOf([&] { octane::OptimalControlProblem(model, 0, 0.1); }).find("horizon"),
            std::string::npos);
  EXPECT_NE(messageOf([&] { octane::OptimalControlProblem(model, 5, -0.1); }).find("sample time"),
            std::string::npos);
  EXPECT_NE(messageOf([&] { octane::OptimalControlProblem(model, 5, NAN); }).find("sample time"),
            std::string::npos);
  octane::OptimalControlProblem ocp(model, 5, 0.1);
  const auto msg = messageOf([&] {
    ocp.addStageCost(std::make_unique<octane::QuadraticStateCost>("3-state tracking",
                                                                  Matrix::Identity(3, 3), 1));
  });
  EXPECT_NE(msg.find("3-state tracking"), std::string::npos) << msg;
  const auto msg2 = messageOf([&] {
    ocp.addTerminalCost(
        std::make_unique<octane::QuadraticInputCost>("effort", 2, Matrix::Identity(1, 1)));
  });
  EXPECT_NE(msg2.find("terminal cost 'effort' depends on the input"), std::string::npos) << msg2;
  EXPECT_NE(messageOf([&] { ocp.validate(); }).find("no cost terms"), std::string::npos);
}

TEST(DynamicsModel, RejectsWrongSizesAndNaN) {
  octane::models::DoubleIntegrator model;
  auto d = model.makeWorkspace();
  EXPECT_NE(messageOf([&] {
              model.calc(Vector::Zero(3), Vector::Zero(1), *d);
            }).find("model 'double integrator' state x: expected size 2, got 3"),
            std::string::npos);
  Vector x(2);
  x << 0.0, NAN;
  EXPECT_NE(messageOf([&] { model.calc(x, Vector::Zero(1), *d); }).find("entry 1 is nan"),
            std::string::npos);
  EXPECT_THROW(octane::models::DoubleIntegrator(-1.0), octane::Error);
}

}  // namespace
