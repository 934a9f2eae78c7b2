// The exact quasi-LPV realisation of the rover system: exactness against RoverSystem at random
// states (dynamics and contact wrenches), the factorisation's pieces (Christoffel-consistent
// Coriolis matrices, gravity, Jdot), the discretisation's order against the exact flow of the
// frozen system, one-step prediction against the nonlinear model, no allocation, bad input.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <utility>
#include <vector>

#include <Eigen/SVD>

#include "octane/core/error.hpp"
#include "octane/core/linear_system.hpp"
#include "octane/experiments/rover/qlpv.hpp"
#include "octane/testing/allocation_counter.hpp"

namespace mb = octane::models::multibody;
namespace ox = octane::experiments;
using octane::Matrix;
using octane::Vector;

namespace {

const ox::RoverSystem& paperSystem() {
  static const ox::RoverSystem system;
  return system;
}

// Random states around the nominal one (q perturbed by ~0.1, qdot by ~0.5) and random inputs of
// the size of the holding torques (docs/system.md: up to ~225 N m at the shoulder).
struct Sampler {
  explicit Sampler(unsigned seed) : rng(seed) {}
  Vector state() {
    Vector y = paperSystem().nominalState();
    std::uniform_real_distribution<double> dq(-0.1, 0.1), dv(-0.5, 0.5);
    for (int k = 0; k < 20; ++k) y(k) += dq(rng);
    for (int k = 20; k < 40; ++k) y(k) = dv(rng);
    return y;
  }
  Vector input() {
    static const double scale[10] = {50, 50, 20, 20, 50, 200, 100, 20, 20, 10};
    std::normal_distribution<double> n(0.0, 1.0);
    Vector u(20);
    for (int k = 0; k < 20; ++k) u(k) = scale[k % 10] * n(rng);
    return u;
  }
  std::mt19937 rng;
};

struct Outputs {
  Matrix A = Matrix::Zero(40, 40), B = Matrix::Zero(40, 20), C = Matrix::Zero(12, 40),
         D = Matrix::Zero(12, 20);
  Vector d = Vector::Zero(40), z0 = Vector::Zero(12);
};

// Classical RK4 of y' = f(y) over T in n steps.
template <typename F>
Vector rk4(const F& f, Vector y, double T, int n) {
  const double h = T / n;
  for (int k = 0; k < n; ++k) {
    const Vector k1 = f(y);
    const Vector k2 = f(y + 0.5 * h * k1);
    const Vector k3 = f(y + 0.5 * h * k2);
    const Vector k4 = f(y + h * k3);
    y += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return y;
}

// The frozen affine system y' = A y + B u + d from the structured blocks.
Vector frozenFlow(const ox::RoverQlpvData& d, const Vector& y0, const Vector& u, double dt, int n) {
  auto f = [&](const Vector& y) {
    Vector out(40);
    out.head(20) = y.tail(20);
    out.tail(20) = d.A_v * y.tail(20) + d.B_v * u + d.d_v;
    return out;
  };
  return rk4(f, y0, dt, n);
}

Vector qlpvStep(const ox::RoverQlpv& qlpv, ox::RoverQlpvData& data, const Vector& rho,
                const Vector& y, const Vector& u, double dt) {
  Matrix Ad(40, 40), Bd(40, 20), Cd(12, 40), Dd(12, 20);
  Vector dd(40), zd(12);
  qlpv.discretise(rho, dt, data, Ad, Bd, dd, Cd, Dd, zd);
  return Ad * y + Bd * u + dd;
}

// Velocity consistent with the loop closure at the nominal pose: a random qdot projected onto
// the null space of the velocity constraint (C_v of the realisation maps qdot to nothing there,
// so use the residual's linear map directly).
Vector consistentState(unsigned seed, double speed) {
  const ox::RoverSystem& sys = paperSystem();
  auto d = sys.makeData();
  Vector y = sys.nominalState();
  Eigen::Matrix<double, 6, 20> Cm;
  Vector pos(6), vel(6), acc(6);
  const Vector qdd = Vector::Zero(20);
  for (int k = 0; k < 20; ++k) {
    Vector yk = y;
    yk.tail(20).setZero();
    yk(20 + k) = 1.0;
    sys.constraintResiduals(yk, qdd, *d, pos, vel, acc);
    Cm.col(k) = vel;
  }
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, speed);
  Vector v(20);
  for (int k = 0; k < 20; ++k) v(k) = n(rng);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Cm, Eigen::ComputeFullV);
  const Eigen::MatrixXd N = svd.matrixV().rightCols(14);
  y.tail(20) = N * (N.transpose() * v);
  return y;
}

// Prediction over a horizon from y0 with the inputs held per stage and the scheduling frozen per
// stage at rho[k]; velocity_in_A = false moves the velocity-quadratic terms into the affine term
// (A_v(q_s, 0) keeps only the linear Baumgarte damping; d gets (A_v(q_s, v_s) - A_v(q_s, 0)) v_s).
std::vector<Vector> predict(const ox::RoverQlpv& qlpv, ox::RoverQlpvData& d,
                            const std::vector<Vector>& rho, const Vector& y0,
                            const std::vector<Vector>& u, double dt, bool velocity_in_A) {
  std::vector<Vector> y{y0};
  for (std::size_t k = 0; k + 1 < rho.size(); ++k) {
    Eigen::Matrix<double, 20, 1> w;
    if (velocity_in_A) {
      qlpv.evaluateBlocks(rho[k], d);
      w = d.d_v;
    } else {
      Vector r0 = rho[k];
      r0.tail(20).setZero();
      qlpv.evaluateBlocks(rho[k], d);
      const Eigen::Matrix<double, 20, 20> A_full = d.A_v;
      qlpv.evaluateBlocks(r0, d);
      w = d.d_v + (A_full - d.A_v) * rho[k].tail(20);
    }
    qlpv.discretiseBlocks(dt, d);
    w += d.B_v * u[k];
    Vector next(40);
    const Vector& x = y.back();
    next.head(20) = x.head(20) + d.Phi1 * x.tail(20) + d.Phi2 * w;
    next.tail(20) = d.E * x.tail(20) + d.Phi1 * w;
    y.push_back(next);
  }
  return y;
}

// Inputs holding the nominal configuration: half the load's weight on each end-effector.
Vector holdingInput() {
  const ox::RoverSystem& sys = paperSystem();
  auto d = sys.makeData();
  Vector Q = Vector::Zero(12);
  Q(5) = Q(11) = 0.5 * sys.parameters().load_mass * sys.parameters().gravity;
  Vector u(20);
  sys.inverseDynamics(sys.nominalState(), Vector::Zero(20), Q, *d, u);
  return u;
}

}  // namespace

TEST(RoverQlpv, RealisationIsExactAtRandomStates) {
  const ox::RoverSystem& sys = paperSystem();
  const ox::RoverQlpv qlpv(sys);
  auto data = qlpv.makeData();
  auto sd = sys.makeData();
  Sampler s(7);
  Outputs o;
  double worst_f = 0.0, worst_z = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    const Vector y = s.state();
    const Vector u = s.input();
    qlpv.evaluate(y, *data, o.A, o.B, o.d, o.C, o.D, o.z0);
    sys.calc(y, u, *sd);
    const Vector f = sd->f;
    const Vector f_lpv = o.A * y + o.B * u + o.d;
    worst_f = std::max(worst_f, (f_lpv - f).norm() / f.norm());
    sys.forwardDynamics(y, u, *sd);
    const Vector Q = sd->terms.Q;
    const Vector z = o.C * y + o.D * u + o.z0;
    worst_z = std::max(worst_z, (z - Q).norm() / Q.norm());
    // The split: kinematic block exact, no position feedback in A, d and z0 free of qdot.
    ASSERT_EQ(o.A.topLeftCorner(20, 20).norm(), 0.0);
    ASSERT_EQ((o.A.topRightCorner(20, 20) - Matrix::Identity(20, 20)).norm(), 0.0);
    ASSERT_EQ(o.A.bottomLeftCorner(20, 20).norm(), 0.0);
    ASSERT_EQ(o.C.leftCols(20).norm(), 0.0);
  }
  std::printf(
      "qLPV exactness over 200 states: max |Ay+Bu+d - f|/|f| = %.2e, "
      "max |Cy+Du+z0 - Q|/|Q| = %.2e\n",
      worst_f, worst_z);
  EXPECT_LT(worst_f, 1e-12);
  EXPECT_LT(worst_z, 1e-12);
}

TEST(RoverQlpv, AffineTermIsTheRestStateDriftAndInputMapsAreExact) {
  // d and z0 are qddot and Q at qdot = 0, u = 0; B and D are d(qddot, Q)/du (the model is affine
  // in u, so a unit difference is exact to round-off).
  const ox::RoverSystem& sys = paperSystem();
  const ox::RoverQlpv qlpv(sys);
  auto data = qlpv.makeData();
  auto sd = sys.makeData();
  Sampler s(11);
  for (int trial = 0; trial < 5; ++trial) {
    const Vector y = s.state();
    qlpv.evaluateBlocks(y, *data);
    Vector y0 = y;
    y0.tail(20).setZero();
    const Vector zero = Vector::Zero(20);
    sys.forwardDynamics(y0, zero, *sd);
    const Vector qdd0 = sd->terms.qdd, Q0 = sd->terms.Q;
    EXPECT_LT((data->d_v - qdd0).norm(), 1e-12 * qdd0.norm());
    EXPECT_LT((data->z0 - Q0).norm(), 1e-12 * Q0.norm());
    sys.forwardDynamics(y, zero, *sd);
    const Vector qdd_free = sd->terms.qdd;
    for (int k = 0; k < 20; ++k) {
      Vector e = Vector::Zero(20);
      e(k) = 100.0;
      sys.forwardDynamics(y, e, *sd);
      const Vector col = (sd->terms.qdd - qdd_free) / 100.0;
      EXPECT_LT((data->B_v.col(k) - col).norm(), 1e-10 * (1.0 + col.norm())) << "input " << k;
    }
  }
}

TEST(RoverQlpv, CoriolisMatricesAreChristoffelConsistent) {
  // C_i qdot_i = c_i(q, qdot) - c_i(q, 0), gravity = c_i(q, 0), dG_i/dt = C_i + C_i^T (the
  // Christoffel property) and J_dot = dJ/dt, the last two against central differences along qdot.
  const ox::RoverSystem& sys = paperSystem();
  const ox::RoverQlpv qlpv(sys);
  auto data = qlpv.makeData();
  auto sd = sys.makeData();
  Sampler s(3);
  for (int trial = 0; trial < 5; ++trial) {
    const Vector y = s.state();
    qlpv.evaluateBlocks(y, *data);
    Vector y0 = y;
    y0.tail(20).setZero();
    sys.computeTerms(y0, *sd);
    const ox::RoverSystemTerms<double> t0 = sd->terms;
    sys.computeTerms(y, *sd);
    const ox::RoverSystemTerms<double> t = sd->terms;
    const double eps = 1e-6;
    Vector yp = y, ym = y;
    yp.head(20) += eps * y.tail(20);
    ym.head(20) -= eps * y.tail(20);
    sys.computeTerms(yp, *sd);
    const ox::RoverSystemTerms<double> tp = sd->terms;
    sys.computeTerms(ym, *sd);
    const ox::RoverSystemTerms<double> tm = sd->terms;
    for (std::size_t i = 0; i < 2; ++i) {
      const Eigen::Matrix<double, 10, 1> v = y.segment<10>(ox::RoverSystem::armRates(i));
      const Eigen::Matrix<double, 10, 1> h = t.arm[i].c - t0.arm[i].c;
      EXPECT_LT((data->coriolis[i] * v - h).norm(), 1e-12 * (1.0 + h.norm())) << "arm " << i;
      EXPECT_LT((data->gravity[i] - t0.arm[i].c).norm(), 1e-12 * t0.arm[i].c.norm());
      const Eigen::Matrix<double, 10, 10> Gdot = (tp.arm[i].G - tm.arm[i].G) / (2 * eps);
      const Eigen::Matrix<double, 10, 10> CCt = data->coriolis[i] + data->coriolis[i].transpose();
      EXPECT_LT((Gdot - CCt).norm(), 1e-6 * (1.0 + Gdot.norm())) << "arm " << i;
      const Eigen::Matrix<double, 6, 10> Jdot = (tp.arm[i].J - tm.arm[i].J) / (2 * eps);
      EXPECT_LT((data->J_dot[i] - Jdot).norm(), 1e-6 * (1.0 + Jdot.norm())) << "arm " << i;
      EXPECT_LT((data->J_dot[i] * v - t.arm[i].Jdot_qdot).norm(),
                1e-12 * (1.0 + t.arm[i].Jdot_qdot.norm()));
    }
  }
}

TEST(RoverQlpv, DiscretisationHasTheStatedOrder) {
  // Local error of a series of order p against the exact flow of the frozen affine system (a
  // very fine RK4): O(dt^(p+1)), so halving dt divides it by about 2^(p+1).
  const ox::RoverSystem& sys = paperSystem();
  Sampler s(5);
  const Vector y = s.state();
  const Vector u = s.input();
  for (int p : {2, 3, 4}) {
    ox::RoverQlpvSettings set;
    set.series_order = p;
    set.max_scaled_norm = std::numeric_limits<double>::infinity();
    const ox::RoverQlpv qlpv(sys, set);
    auto data = qlpv.makeData();
    double previous = 0.0;
    for (double dt : {0.04, 0.02, 0.01}) {
      const Vector y_lpv = qlpvStep(qlpv, *data, y, y, u, dt);
      const Vector y_ref = frozenFlow(*data, y, u, dt, 2000);
      const double err = (y_lpv - y_ref).norm();
      if (previous > 0.0) {
        const double ratio = previous / err;
        std::printf("series order %d: local error %.3e at dt = %.3f, ratio %.2f (expected %d)\n", p,
                    err, dt, ratio, 1 << (p + 1));
        EXPECT_GT(ratio, 0.75 * (1 << (p + 1)));
        EXPECT_LT(ratio, 1.25 * (1 << (p + 1)));
      }
      previous = err;
    }
  }
}

TEST(RoverQlpv, DefaultDiscretisationMatchesTheExactZeroOrderHold) {
  // The default (order 16, scaling and squaring beyond norm 2) against the exact hold of the full 40-state
  // affine system by the augmented matrix exponential, at dt = 0.01 and a long 0.2 s sample.
  const ox::RoverSystem& sys = paperSystem();
  const ox::RoverQlpv qlpv(sys);
  auto data = qlpv.makeData();
  Sampler s(9);
  for (double dt : {0.01, 0.2}) {
    const Vector y = s.state();
    Outputs o;
    qlpv.evaluate(y, *data, o.A, o.B, o.d, o.C, o.D, o.z0);
    Matrix Bdaug(40, 21), Bext(40, 21), Ad_ref(40, 40);
    Bext << o.B, o.d;
    octane::zeroOrderHold(o.A, Bext, dt, Ad_ref, Bdaug);
    Matrix Ad(40, 40), Bd(40, 20), Cd(12, 40), Dd(12, 20);
    Vector dd(40), zd(12);
    qlpv.discretise(y, dt, *data, Ad, Bd, dd, Cd, Dd, zd);
    EXPECT_LT((Ad - Ad_ref).norm(), 1e-11 * Ad_ref.norm()) << "dt " << dt;
    EXPECT_LT((Bd - Bdaug.leftCols(20)).norm(), 1e-11 * Bdaug.leftCols(20).norm()) << "dt " << dt;
    EXPECT_LT((dd - Bdaug.col(20)).norm(), 1e-11 * Bdaug.col(20).norm()) << "dt " << dt;
    std::printf("dt = %.2f: %d squarings, |Ad - expm|/|Ad| = %.1e\n", dt, data->squarings,
                (Ad - Ad_ref).norm() / Ad_ref.norm());
    // Outputs at the sample are the continuous ones.
    EXPECT_EQ((Cd - o.C).norm(), 0.0);
    EXPECT_EQ((Dd - o.D).norm(), 0.0);
    EXPECT_EQ((zd - o.z0).norm(), 0.0);
  }
}

TEST(RoverQlpv, OtherOrdersAndThresholdsMatchTheExactHold) {
  // Other orders and thresholds, up to the longest series (Paterson-Stockmeyer blocks of 6
  // powers) without scaling.
  const ox::RoverSystem& sys = paperSystem();
  Sampler s(19);
  const Vector y = s.state();
  for (const auto& [p, theta] : {std::pair{8, 0.5}, std::pair{12, 1.0}, std::pair{16, 4.0},
                                 std::pair{30, std::numeric_limits<double>::infinity()}}) {
    ox::RoverQlpvSettings set;
    set.series_order = p;
    set.max_scaled_norm = theta;
    const ox::RoverQlpv qlpv(sys, set);
    auto data = qlpv.makeData();
    Outputs o;
    qlpv.evaluate(y, *data, o.A, o.B, o.d, o.C, o.D, o.z0);
    Matrix Bdaug(40, 21), Bext(40, 21), Ad_ref(40, 40);
    Bext << o.B, o.d;
    octane::zeroOrderHold(o.A, Bext, 0.01, Ad_ref, Bdaug);
    Matrix Ad(40, 40), Bd(40, 20), Cd(12, 40), Dd(12, 20);
    Vector dd(40), zd(12);
    qlpv.discretise(y, 0.01, *data, Ad, Bd, dd, Cd, Dd, zd);
    std::printf(
        "order %d, max scaled norm %.1f: %d squarings, |Ad - expm|/|Ad| = %.1e, "
        "|Bd - expm|/|Bd| = %.1e\n",
        p, theta, data->squarings, (Ad - Ad_ref).norm() / Ad_ref.norm(),
        (Bd - Bdaug.leftCols(20)).norm() / Bdaug.leftCols(20).norm());
    EXPECT_LT((Ad - Ad_ref).norm(), 1e-12 * Ad_ref.norm()) << p;
    EXPECT_LT((Bd - Bdaug.leftCols(20)).norm(), 1e-12 * Bdaug.leftCols(20).norm()) << p;
    EXPECT_LT((dd - Bdaug.col(20)).norm(), 1e-12 * Bdaug.col(20).norm()) << p;
  }
}

TEST(RoverQlpv, OneStepPredictionAgainstTheNonlinearModel) {
  // Scheduling frozen at the initial state over one sample: the prediction error against a fine
  // RK4 of RoverSystem is second order in dt (rho drifts by O(dt) within the sample).
  const ox::RoverSystem& sys = paperSystem();
  const ox::RoverQlpv qlpv(sys);
  auto data = qlpv.makeData();
  auto sd = sys.makeData();
  Sampler s(13);
  double worst_rel = 0.0, worst_abs = 0.0;
  for (int trial = 0; trial < 10; ++trial) {
    const Vector y = s.state();
    const Vector u = s.input();
    auto f = [&](const Vector& x) {
      sys.calc(x, u, *sd);
      return Vector(sd->f);
    };
    double previous = 0.0;
    for (double dt : {0.01, 0.005}) {
      const Vector y_nl = rk4(f, y, dt, 100);
      const Vector y_lpv = qlpvStep(qlpv, *data, y, y, u, dt);
      const double err = (y_lpv - y_nl).norm();
      if (dt == 0.01) {
        worst_abs = std::max(worst_abs, err);
        worst_rel = std::max(worst_rel, err / (y_nl - y).norm());
      } else {
        EXPECT_GT(previous / err, 3.0);
        EXPECT_LT(previous / err, 5.0);
      }
      previous = err;
    }
  }
  std::printf(
      "one-step prediction over dt = 0.01 s, 10 random states: max |y+ - y+_nonlinear| = "
      "%.2e, relative to the step |y+ - y| %.2e\n",
      worst_abs, worst_rel);
  EXPECT_LT(worst_rel, 0.05);
}

TEST(RoverQlpv, OneStepPredictionFromConsistentStates) {
  // On the constraint manifold (no Baumgarte correction at work), near the holding inputs.
  const ox::RoverSystem& sys = paperSystem();
  const ox::RoverQlpv qlpv(sys);
  auto data = qlpv.makeData();
  auto sd = sys.makeData();
  Sampler s(17);
  double worst_rel = 0.0, worst_abs = 0.0;
  for (int trial = 0; trial < 10; ++trial) {
    const Vector y = consistentState(100 + static_cast<unsigned>(trial), 0.5);
    const Vector u = holdingInput() + 0.1 * s.input();
    auto f = [&](const Vector& x) {
      sys.calc(x, u, *sd);
      return Vector(sd->f);
    };
    const Vector y_nl = rk4(f, y, 0.01, 100);
    const Vector y_lpv = qlpvStep(qlpv, *data, y, y, u, 0.01);
    worst_abs = std::max(worst_abs, (y_lpv - y_nl).norm());
    worst_rel = std::max(worst_rel, (y_lpv - y_nl).norm() / (y_nl - y).norm());
  }
  std::printf(
      "one-step prediction over dt = 0.01 s, 10 consistent states (|qdot| ~ 0.5, u near "
      "holding): max "
      "|y+ - y+_nonlinear| = %.2e, relative to the step %.2e\n",
      worst_abs, worst_rel);
  EXPECT_LT(worst_rel, 0.05);
}

TEST(RoverQlpv, SchedulingIterationWithBothSplitsAndMidpointScheduling) {
  // The qLPV-NMPC's fixed-point iteration without the QP: freeze rho along the previous
  // prediction (rho_k = y_k at the start of each stage), predict again, repeat. Reported: the
  // iterations to converge and how far each fixed point is from the nonlinear model.
  const ox::RoverSystem& sys = paperSystem();
  const ox::RoverQlpv qlpv(sys);
  auto d = qlpv.makeData();
  auto sd = sys.makeData();
  const int N = 20;
  const double dt = 0.01;
  Sampler s(21);
  std::vector<Vector> u;
  const Vector u_hold = holdingInput();
  for (int k = 0; k < N; ++k) u.push_back(u_hold + 0.1 * s.input());
  const Vector y0 = consistentState(4, 0.5);
  std::vector<Vector> y_nl{y0};
  for (int k = 0; k < N; ++k) {
    auto f = [&](const Vector& x) {
      sys.calc(x, u[static_cast<std::size_t>(k)], *sd);
      return Vector(sd->f);
    };
    y_nl.push_back(rk4(f, y_nl.back(), dt, 100));
  }
  // Variants: 0 velocity terms in A, 1 in d (both scheduled at the stage start), 2 velocity
  // terms in A scheduled at the stage midpoint of the previous iterate.
  int iterations[3] = {0, 0, 0};
  double error_nl[3] = {0.0, 0.0, 0.0};
  const char* names[3] = {"velocity terms in A", "velocity terms in d", "midpoint scheduling"};
  for (int variant = 0; variant < 3; ++variant) {
    std::vector<Vector> rho(N + 1, y0);
    for (int it = 1; it <= 50; ++it) {
      std::vector<Vector> sched = rho;
      if (variant == 2) {
        for (int k = 0; k < N; ++k) {
          sched[static_cast<std::size_t>(k)] =
              0.5 * (rho[static_cast<std::size_t>(k)] + rho[static_cast<std::size_t>(k + 1)]);
        }
      }
      const std::vector<Vector> y = predict(qlpv, *d, sched, y0, u, dt, variant != 1);
      double change = 0.0;
      for (int k = 0; k <= N; ++k) {
        change =
            std::max(change, (y[static_cast<std::size_t>(k)] - rho[static_cast<std::size_t>(k)])
                                 .lpNorm<Eigen::Infinity>());
      }
      std::printf("  %s, iteration %d: max change %.2e\n", names[variant], it, change);
      rho = y;
      if (change < 1e-10) {
        iterations[variant] = it;
        break;
      }
    }
    for (int k = 0; k <= N; ++k) {
      error_nl[variant] = std::max(
          error_nl[variant], (rho[static_cast<std::size_t>(k)] - y_nl[static_cast<std::size_t>(k)])
                                 .lpNorm<Eigen::Infinity>());
    }
  }
  for (int variant = 0; variant < 3; ++variant) {
    std::printf(
        "scheduling iteration, N = %d, dt = %.2f, %s: %d iterations to 1e-10, fixed point "
        "%.2e from the nonlinear model\n",
        N, dt, names[variant], iterations[variant], error_nl[variant]);
    EXPECT_GT(iterations[variant], 0) << names[variant];
  }
  // Scheduling at the stage midpoint makes the fixed point second-order accurate in dt.
  EXPECT_LT(error_nl[2], 0.1 * error_nl[0]);
}

TEST(RoverQlpv, EvaluateAndDiscretiseDoNotAllocate) {
  ASSERT_TRUE(octane::testing::allocationCountingWorks());
  const ox::RoverQlpv qlpv(paperSystem());
  auto data = qlpv.makeData();
  Sampler s(1);
  const Vector y = s.state();
  Outputs o;
  Matrix Ad(40, 40), Bd(40, 20), Cd(12, 40), Dd(12, 20);
  Vector dd(40), zd(12);
  qlpv.discretise(y, 0.01, *data, Ad, Bd, dd, Cd, Dd, zd);
  octane::testing::AllocationCounter count;
  qlpv.evaluate(y, *data, o.A, o.B, o.d, o.C, o.D, o.z0);
  qlpv.discretise(y, 0.01, *data, Ad, Bd, dd, Cd, Dd, zd);
  qlpv.discretise(y, 0.3, *data, Ad, Bd, dd, Cd, Dd, zd);  // with squarings
  EXPECT_EQ(count.allocations(), 0);
}

TEST(RoverQlpv, BadInputGivesErrors) {
  const ox::RoverQlpv qlpv(paperSystem());
  auto data = qlpv.makeData();
  Outputs o;
  const Vector y = paperSystem().nominalState();
  EXPECT_THROW(qlpv.evaluate(Vector::Zero(39), *data, o.A, o.B, o.d, o.C, o.D, o.z0),
               octane::Error);
  Vector bad = y;
  bad(25) = std::nan("");
  EXPECT_THROW(qlpv.evaluate(bad, *data, o.A, o.B, o.d, o.C, o.D, o.z0), octane::Error);
  try {
    qlpv.evaluate(bad, *data, o.A, o.B, o.d, o.C, o.D, o.z0);
  } catch (const octane::Error& e) {
    EXPECT_NE(std::string(e.what()).find("scheduling state rho"), std::string::npos) << e.what();
  }
  Matrix A_bad(40, 39);
  EXPECT_THROW(qlpv.evaluate(y, *data, A_bad, o.B, o.d, o.C, o.D, o.z0), octane::Error);
  Vector z_bad(11);
  EXPECT_THROW(qlpv.evaluate(y, *data, o.A, o.B, o.d, o.C, o.D, z_bad), octane::Error);
  Matrix Ad(40, 40), Bd(40, 20), Cd(12, 40), Dd(12, 20), Bd_bad(40, 21);
  Vector dd(40), zd(12);
  EXPECT_THROW(qlpv.discretise(y, 0.01, *data, Ad, Bd_bad, dd, Cd, Dd, zd), octane::Error);
  for (double dt : {0.0, -0.01, std::nan(""), std::numeric_limits<double>::infinity()}) {
    EXPECT_THROW(qlpv.discretise(y, dt, *data, Ad, Bd, dd, Cd, Dd, zd), octane::Error) << dt;
  }
  EXPECT_THROW(qlpv.discretise(bad, 0.01, *data, Ad, Bd, dd, Cd, Dd, zd), octane::Error);
  ox::RoverQlpvSettings set;
  set.series_order = 0;
  EXPECT_THROW(set.validate(), octane::Error);
  EXPECT_THROW(ox::RoverQlpv(paperSystem(), set), octane::Error);
  set.series_order = 31;
  EXPECT_THROW(set.validate(), octane::Error);
  set = ox::RoverQlpvSettings();
  for (double v : {0.0, -1.0, std::nan("")}) {
    set.max_scaled_norm = v;
    EXPECT_THROW(set.validate(), octane::Error) << v;
  }
  set.max_scaled_norm = std::numeric_limits<double>::infinity();
  EXPECT_NO_THROW(set.validate());
}
