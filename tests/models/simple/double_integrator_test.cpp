#include "octane/models/simple/double_integrator.hpp"

#include <gtest/gtest.h>

#include "octane/core/error.hpp"

namespace {

using octane::Vector;
using octane::models::DoubleIntegrator;

TEST(DoubleIntegrator, AccelerationIsForceOverMass) {
  const DoubleIntegrator model(2.0);
  auto d = model.makeWorkspace();
  Vector x(2), u(1);
  x << 0.5, -1.5;
  u << 3.0;
  model.calcDiff(x, u, *d);
  EXPECT_EQ(d->f[0], -1.5);
  EXPECT_EQ(d->f[1], 1.5);
  EXPECT_EQ(d->fu(1, 0), 0.5);
  EXPECT_EQ(d->fx(0, 1), 1.0);
  EXPECT_EQ(model.stateNames()[0], "position");
}

TEST(DoubleIntegrator, RejectsNonPositiveMass) {
  EXPECT_THROW(DoubleIntegrator(0.0), octane::Error);
  EXPECT_THROW(DoubleIntegrator(-1.0), octane::Error);
}

}  // namespace
