// The conformance suite of quasi-LPV realisations (octane/core/qlpv.hpp): every realisation runs
// through the same checks, as every model, cost and constraint does in conformance_test.cpp:
//   (a) at its scheduling point the discrete stage reproduces the model's flow over dt with the
//       input held (A x + B u + c), and its outputs the residuals they realise (C x + D u + z0);
//   (b) realisations that claim A, B are Jacobians of the flow (LinearisedQlpv) match central
//       differences of it;
//   (c) scheduling() and discretise() do not allocate once the data exists;
//   (d) wrong sizes, a non-finite rho and a bad dt raise octane::Error;
//   (e) evaluation is reproducible, also after the data was used at another point.
// To add a realisation, append a case to realisationCases().
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "octane/core/error.hpp"
#include "octane/core/qlpv.hpp"
#include "octane/core/rk4.hpp"
#include "octane/models/simple/cart_pole.hpp"
#include "octane/models/simple/double_integrator.hpp"
#include "octane/experiments/rover/qlpv.hpp"
#include "octane/experiments/rover/system.hpp"
#include "octane/testing/allocation_counter.hpp"

namespace octane::conformance {
namespace {

struct Point {
  Vector x, u;
};

struct RealisationCase {
  std::string name;
  const ContinuousDynamics* model;
  std::shared_ptr<const QlpvRealisation> realisation;
  double dt;
  double flow_tolerance;  // (a), relative to max(1, |flow|)
  bool jacobians;         // (b) applies
  /// The residuals the outputs realise at (x, u) (empty when nz = 0).
  std::function<void(const Vector& x, const Vector& u, Vector& z)> outputs;
  std::vector<Point> points;
};

/// The model's flow over dt with u held: RK4 with many substeps, far finer than any check.
Vector flow(const ContinuousDynamics& model, const Vector& x, const Vector& u, double dt) {
  HeldInputOde ode(model);
  Rk4Integrator rk4(ode, {.substeps = 64});
  Vector y = x;
  rk4.integrate(0.0, dt, y, u);
  return y;
}

std::vector<Point> randomPoints(int nx, int nu, int count, double scale, const Vector& offset,
                                double input_scale) {
  std::mt19937 rng(20261217u);
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  std::vector<Point> points;
  for (int i = 0; i < count; ++i) {
    Point p{Vector(nx), Vector(nu)};
    for (int j = 0; j < nx; ++j) p.x[j] = offset[j] + scale * d(rng);
    for (int j = 0; j < nu; ++j) p.u[j] = input_scale * d(rng);
    points.push_back(p);
  }
  return points;
}

const std::vector<RealisationCase>& realisationCases() {
  static const models::DoubleIntegrator double_integrator(2.0);
  static const models::CartPole cart_pole;
  static const experiments::RoverSystem rover;
  static const std::vector<RealisationCase> cases = [] {
    std::vector<RealisationCase> c;
    // RK4 is exact on the double integrator's polynomial flow.
    c.push_back({"LinearisedDoubleIntegrator",
                 &double_integrator,
                 std::make_shared<LinearisedQlpv>(double_integrator),
                 0.1,
                 1e-12,
                 true,
                 {},
                 randomPoints(2, 1, 4, 2.0, Vector::Zero(2), 2.0)});
    // One RK4 step of 0.01 s against the fine flow: local error O(h^5), about 1e-10 here.
    c.push_back({"LinearisedCartPole",
                 &cart_pole,
                 std::make_shared<LinearisedQlpv>(cart_pole),
                 0.01,
                 1e-8,
                 true,
                 {},
                 randomPoints(4, 1, 4, 2.0, Vector::Zero(4), 5.0)});
    // Four RK4 steps per 0.05 s sample (any integrator factory serves): O(h^4) ~ 3e-8.
    c.push_back({"LinearisedCartPoleRk4x4",
                 &cart_pole,
                 std::make_shared<LinearisedQlpv>(cart_pole, rk4Integrator({.substeps = 4})),
                 0.05,
                 1e-7,
                 true,
                 {},
                 randomPoints(4, 1, 3, 1.0, Vector::Zero(4), 5.0)});
    // The exact realisation: its hold is the exact affine flow at frozen rho, which equals the
    // nonlinear flow to O(dt^2) only (rho frozen over the sample), so the check is at the
    // scheduling point's derivative: x' = f(x, u) exactly, via a short sample.
    RealisationCase r{"RoverQlpv",
                      &rover,
                      std::make_shared<experiments::RoverQlpv>(rover),
                      1e-5,
                      1e-9,
                      false,
                      [](const Vector& x, const Vector& u, Vector& z) {
                        auto d = rover.makeData();
                        rover.calc(x, u, *d);
                        z = d->terms.Q;
                      },
                      randomPoints(40, 20, 3, 0.05, rover.nominalState(), 100.0)};
    c.push_back(r);
    return c;
  }();
  return cases;
}

class RealisationConformance : public ::testing::TestWithParam<std::size_t> {
 protected:
  const RealisationCase& c() const { return realisationCases()[GetParam()]; }
};

struct Stage {
  Matrix A, B, C, D;
  Vector c, z0, rho;
  explicit Stage(const QlpvRealisation& q)
      : A(q.nx(), q.nx()),
        B(q.nx(), q.nu()),
        C(q.nz(), q.nx()),
        D(q.nz(), q.nu()),
        c(q.nx()),
        z0(q.nz()),
        rho(q.nrho()) {}
};

void discretiseAt(const QlpvRealisation& q, QlpvData& data, const Point& p, double dt, Stage& s) {
  q.scheduling(p.x, p.u, s.rho);
  q.discretise(s.rho, dt, data, s.A, s.B, s.c, s.C, s.D, s.z0);
}

TEST_P(RealisationConformance, ReproducesTheModelAtTheSchedulingPoint) {
  const auto& q = *c().realisation;
  auto data = q.makeData();
  Stage s(q);
  for (const Point& p : c().points) {
    discretiseAt(q, *data, p, c().dt, s);
    const Vector next = s.A * p.x + s.B * p.u + s.c;
    const Vector exact = flow(*c().model, p.x, p.u, c().dt);
    const double scale = std::max(1.0, exact.cwiseAbs().maxCoeff());
    EXPECT_LT((next - exact).cwiseAbs().maxCoeff() / scale, c().flow_tolerance) << c().name;
    if (q.nz() > 0) {
      Vector z;
      c().outputs(p.x, p.u, z);
      const Vector realised = s.C * p.x + s.D * p.u + s.z0;
      EXPECT_LT((realised - z).cwiseAbs().maxCoeff() / std::max(1.0, z.cwiseAbs().maxCoeff()),
                1e-10)
          << c().name;
    }
  }
}

TEST_P(RealisationConformance, JacobiansMatchDifferencesOfTheFlow) {
  // Skipped for a realisation whose A(rho), B(rho) are an exact split of the flow rather than
  // its linearisation (the rover's RoverQlpv): its A, B need not be the flow's derivatives.
  if (!c().jacobians) GTEST_SKIP() << c().name << " is not a linearisation (A, B are its split)";
  const auto& q = *c().realisation;
  auto data = q.makeData();
  Stage s(q);
  for (const Point& p : c().points) {
    discretiseAt(q, *data, p, c().dt, s);
    for (int j = 0; j < q.nx() + q.nu(); ++j) {
      Point plus = p, minus = p;
      const double h =
          1e-6 * std::max(1.0, j < q.nx() ? std::abs(p.x[j]) : std::abs(p.u[j - q.nx()]));
      if (j < q.nx()) {
        plus.x[j] += h;
        minus.x[j] -= h;
      } else {
        plus.u[j - q.nx()] += h;
        minus.u[j - q.nx()] -= h;
      }
      // Differences of the realisation's own map (the integrator it was given), not the fine flow.
      Stage sp(q), sm(q);
      auto dp = q.makeData();
      discretiseAt(q, *dp, plus, c().dt, sp);
      discretiseAt(q, *dp, minus, c().dt, sm);
      const Vector fp = sp.A * plus.x + sp.B * plus.u + sp.c;
      const Vector fm = sm.A * minus.x + sm.B * minus.u + sm.c;
      const Vector column = (fp - fm) / (2.0 * h);
      const Vector analytic = j < q.nx() ? Vector(s.A.col(j)) : Vector(s.B.col(j - q.nx()));
      EXPECT_LT(
          (column - analytic).cwiseAbs().maxCoeff() / std::max(1.0, column.cwiseAbs().maxCoeff()),
          1e-6)
          << c().name << " column " << j;
    }
  }
}

TEST_P(RealisationConformance, DoesNotAllocate) {
  ASSERT_TRUE(testing::allocationCountingWorks());
  const auto& q = *c().realisation;
  auto data = q.makeData();
  Stage s(q);
  discretiseAt(q, *data, c().points.front(), c().dt, s);
  testing::AllocationCounter count;
  for (const Point& p : c().points) discretiseAt(q, *data, p, c().dt, s);
  EXPECT_EQ(count.allocations(), 0) << c().name;
}

TEST_P(RealisationConformance, RejectsBadArguments) {
  const auto& q = *c().realisation;
  auto data = q.makeData();
  Stage s(q);
  const Point& p = c().points.front();
  q.scheduling(p.x, p.u, s.rho);
  Vector short_rho = Vector::Zero(q.nrho() - 1);
  EXPECT_THROW(q.discretise(short_rho, c().dt, *data, s.A, s.B, s.c, s.C, s.D, s.z0), Error);
  Vector nan_rho = s.rho;
  nan_rho[0] = NAN;
  EXPECT_THROW(q.discretise(nan_rho, c().dt, *data, s.A, s.B, s.c, s.C, s.D, s.z0), Error);
  EXPECT_THROW(q.discretise(s.rho, 0.0, *data, s.A, s.B, s.c, s.C, s.D, s.z0), Error);
  EXPECT_THROW(q.discretise(s.rho, NAN, *data, s.A, s.B, s.c, s.C, s.D, s.z0), Error);
  Matrix wrong_A(q.nx() + 1, q.nx());
  EXPECT_THROW(q.discretise(s.rho, c().dt, *data, wrong_A, s.B, s.c, s.C, s.D, s.z0), Error);
  Vector wrong_x = Vector::Zero(q.nx() + 1);
  EXPECT_THROW(q.scheduling(wrong_x, p.u, s.rho), Error);
  Vector nan_x = p.x;
  nan_x[0] = INFINITY;
  EXPECT_THROW(q.scheduling(nan_x, p.u, s.rho), Error);
}

TEST_P(RealisationConformance, IsReproducible) {
  const auto& q = *c().realisation;
  auto data = q.makeData();
  Stage first(q), again(q);
  const Point& p = c().points.front();
  discretiseAt(q, *data, p, c().dt, first);
  discretiseAt(q, *data, c().points.back(), c().dt, again);  // use the data elsewhere
  discretiseAt(q, *data, p, c().dt, again);
  EXPECT_EQ(first.A, again.A);
  EXPECT_EQ(first.B, again.B);
  EXPECT_EQ(first.c, again.c);
  EXPECT_EQ(first.C, again.C);
  EXPECT_EQ(first.D, again.D);
  EXPECT_EQ(first.z0, again.z0);
}

INSTANTIATE_TEST_SUITE_P(Registry, RealisationConformance,
                         ::testing::Range<std::size_t>(0, realisationCases().size()),
                         [](const auto& info) { return realisationCases()[info.param].name; });

}  // namespace
}  // namespace octane::conformance
