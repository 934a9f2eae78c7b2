#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <string>

#include "octane/core/error.hpp"
#include "octane/core/finite_difference.hpp"
#include "octane/models/validation/goddard_rocket.hpp"
#include "octane/models/validation/robot_arm.hpp"
#include "octane/testing/error_message.hpp"

namespace {

using octane::Vector;
using octane::models::GoddardRocket;
using octane::models::GoddardRocketParameters;
using octane::models::RobotArm;
using octane::models::RobotArmParameters;

using octane::testing::messageOf;

TEST(GoddardRocket, EquationsAtAKnownPoint) {
  GoddardRocket model;
  auto ws = model.makeWorkspace();
  // h = 1 (no drag decay), v = 0.1, m = 0.8, T = 2: D = 310 * 0.01 = 3.1.
  model.calc(Eigen::Vector3d(1.0, 0.1, 0.8), Vector::Constant(1, 2.0), *ws);
  EXPECT_DOUBLE_EQ(ws->f[0], 0.1);
  EXPECT_NEAR(ws->f[1], (2.0 - 3.1) / 0.8 - 1.0, 1e-14);
  EXPECT_DOUBLE_EQ(ws->f[2], -4.0);
  EXPECT_DOUBLE_EQ(model.parameters().maxThrust(), 3.5);
  EXPECT_DOUBLE_EQ(model.parameters().finalMass(), 0.6);
}

TEST(GoddardRocket, DerivativesMatchFiniteDifferences) {
  GoddardRocket model;
  for (const Eigen::Vector3d& x : {Eigen::Vector3d(1.01, 0.1, 0.8), Eigen::Vector3d(1.0, 0.0, 1.0),
                                   Eigen::Vector3d(1.005, 0.12, 0.6)}) {
    const auto check = octane::checkDerivatives(model, x, Vector::Constant(1, 2.0), Vector());
    EXPECT_TRUE(check.passed) << check.worst;
  }
}

TEST(GoddardRocket, RejectsBadParametersAndStates) {
  GoddardRocketParameters p;
  p.m_c = 1.5;
  EXPECT_NE(messageOf([&] { GoddardRocket m(p); }).find("m_c"), std::string::npos);
  p = GoddardRocketParameters{};
  p.c = 0.0;
  EXPECT_NE(messageOf([&] { GoddardRocket m(p); }).find("c"), std::string::npos);
  GoddardRocket model;
  auto ws = model.makeWorkspace();
  EXPECT_NE(messageOf([&] {
              model.calc(Eigen::Vector3d(0.0, 0.0, 1.0), Vector::Zero(1), *ws);
            }).find("height"),
            std::string::npos);
  EXPECT_NE(messageOf([&] {
              model.calc(Eigen::Vector3d(1.0, 0.0, -1.0), Vector::Zero(1), *ws);
            }).find("mass"),
            std::string::npos);
}

TEST(RobotArm, EquationsAtAKnownPoint) {
  RobotArm model;
  auto ws = model.makeWorkspace();
  Vector x(6);
  x << 2.5, 0.0, std::numbers::pi / 2.0, 0.1, 0.2, 0.3;
  model.calc(x, Eigen::Vector3d(1.0, 1.0, 1.0), *ws);
  const double I = 2.0 * 2.5 * 2.5 * 2.5 / 3.0;  // rho = L / 2
  EXPECT_DOUBLE_EQ(ws->f[0], 0.1);
  EXPECT_DOUBLE_EQ(ws->f[3], 0.2);
  EXPECT_NEAR(ws->f[4], 1.0 / I, 1e-14);
  EXPECT_NEAR(ws->f[5], 1.0 / I, 1e-14);
}

TEST(RobotArm, DerivativesMatchFiniteDifferences) {
  RobotArm model;
  Vector x(6);
  x << 4.0, 0.3, 0.9, 0.1, -0.2, 0.3;
  const auto a = octane::checkDerivatives(model, x, Eigen::Vector3d(0.5, -0.3, 0.8), Vector());
  EXPECT_TRUE(a.passed) << a.worst;
  x << 0.5, -2.0, 2.5, 1.0, 0.5, -0.4;
  const auto b = octane::checkDerivatives(model, x, Eigen::Vector3d(-1.0, 1.0, 0.2), Vector());
  EXPECT_TRUE(b.passed) << b.worst;
}

TEST(RobotArm, RejectsBadParametersAndSingularStates) {
  RobotArmParameters p;
  p.length = -1.0;
  EXPECT_NE(messageOf([&] { RobotArm m(p); }).find("length"), std::string::npos);
  RobotArm model;
  auto ws = model.makeWorkspace();
  EXPECT_NE(messageOf([&] { model.calc(Vector::Zero(6), Vector::Zero(3), *ws); }).find("sin(phi)"),
            std::string::npos);
}

}  // namespace
