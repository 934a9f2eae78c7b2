#pragma once
// ODE systems with known solutions or known derivatives, shared by the integrator tests.

#include <cmath>
#include <limits>

#include "octane/core/ode.hpp"

namespace octane::testing {

// x = (q, v), p = (u): q' = v, v' = u. Exact: q = q0 + v0 t + u t^2 / 2, v = v0 + u t.
class DoubleIntegratorOde final : public OdeSystem {
 public:
  int nx() const override { return 2; }
  int np() const override { return 1; }
  void rhs(double, const VectorCRef& x, const VectorCRef& p, VectorRef xdot) override {
    xdot[0] = x[1];
    xdot[1] = p[0];
  }
  bool hasJacobians() const override { return true; }
  void jacobians(double, const VectorCRef&, const VectorCRef&, MatrixRef J_x,
                 MatrixRef J_p) override {
    J_x << 0.0, 1.0, 0.0, 0.0;
    J_p << 0.0, 1.0;
  }
};

// x = (q, v), p = (omega): q' = v, v' = -omega^2 q.
class HarmonicOscillatorOde final : public OdeSystem {
 public:
  int nx() const override { return 2; }
  int np() const override { return 1; }
  void rhs(double, const VectorCRef& x, const VectorCRef& p, VectorRef xdot) override {
    xdot[0] = x[1];
    xdot[1] = -p[0] * p[0] * x[0];
  }
  bool hasJacobians() const override { return with_jacobians_; }
  void jacobians(double, const VectorCRef& x, const VectorCRef& p, MatrixRef J_x,
                 MatrixRef J_p) override {
    J_x << 0.0, 1.0, -p[0] * p[0], 0.0;
    J_p << 0.0, -2.0 * p[0] * x[0];
  }
  void setWithJacobians(bool on) { with_jacobians_ = on; }
  static Vector exact(double t, double q0, double v0, double omega) {
    Vector x(2);
    x << q0 * std::cos(omega * t) + v0 / omega * std::sin(omega * t),
        -q0 * omega * std::sin(omega * t) + v0 * std::cos(omega * t);
    return x;
  }

 private:
  bool with_jacobians_ = true;
};

// Damped pendulum with an applied torque, x = (theta, omega), p = (length L, damping c, input u):
// theta' = omega, omega' = -(g / L) sin(theta) - c omega + u. Nonlinear in x and in p, so every
// sensitivity direction is different and a mix-up between directions shows.
class DampedPendulumOde final : public OdeSystem {
 public:
  static constexpr double g = 9.81;
  int nx() const override { return 2; }
  int np() const override { return 3; }
  void rhs(double, const VectorCRef& x, const VectorCRef& p, VectorRef xdot) override {
    xdot[0] = x[1];
    xdot[1] = -(g / p[0]) * std::sin(x[0]) - p[1] * x[1] + p[2];
  }
  bool hasJacobians() const override { return true; }
  void jacobians(double, const VectorCRef& x, const VectorCRef& p, MatrixRef J_x,
                 MatrixRef J_p) override {
    J_x << 0.0, 1.0, -(g / p[0]) * std::cos(x[0]), -p[1];
    J_p << 0.0, 0.0, 0.0, (g / (p[0] * p[0])) * std::sin(x[0]), -x[1], 1.0;
  }
};

// x' = A x + B p with a fixed, non-normal, stable 3 x 3 A and 3 x 2 B, explicitly time-varying
// nowhere: S_x(T) = exp(A T), S_p(T) = A^{-1} (exp(A T) - I) B.
class LinearOde final : public OdeSystem {
 public:
  LinearOde() : A_(3, 3), B_(3, 2) {
    A_ << -0.5, 2.0, 0.3, -1.5, -0.2, 0.7, 0.4, -0.6, -1.0;
    B_ << 1.0, 0.0, 0.5, -1.0, 0.0, 2.0;
  }
  int nx() const override { return 3; }
  int np() const override { return 2; }
  void rhs(double, const VectorCRef& x, const VectorCRef& p, VectorRef xdot) override {
    xdot.noalias() = A_ * x;
    xdot.noalias() += B_ * p;
  }
  bool hasJacobians() const override { return true; }
  void jacobians(double, const VectorCRef&, const VectorCRef&, MatrixRef J_x,
                 MatrixRef J_p) override {
    J_x = A_;
    J_p = B_;
  }
  const Matrix& A() const { return A_; }
  const Matrix& B() const { return B_; }

 private:
  Matrix A_;
  Matrix B_;
};

// q' = v, v' = -q, but the right-hand side is NaN for t > t_bad: integrators must stop with an
// error naming the time, never hang or return NaN.
class FailingOde final : public OdeSystem {
 public:
  explicit FailingOde(double t_bad) : t_bad_(t_bad) {}
  int nx() const override { return 2; }
  void rhs(double t, const VectorCRef& x, const VectorCRef&, VectorRef xdot) override {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    xdot[0] = x[1];
    xdot[1] = t > t_bad_ ? nan : -x[0];
  }

 private:
  double t_bad_;
};

// Central finite differences of an integrator map x(t1) = Phi(x0, p) in all nx + np directions.
template <class Integrate>
void centralDifferences(Integrate&& integrate, const Vector& x0, const Vector& p, double h,
                        Matrix& S_x, Matrix& S_p) {
  const auto nx = x0.size();
  const auto np = p.size();
  S_x.resize(nx, nx);
  S_p.resize(nx, np);
  for (Eigen::Index j = 0; j < nx + np; ++j) {
    Vector xp = x0, xm = x0, pp = p, pm = p;
    const double step = h * std::max(1.0, j < nx ? std::abs(x0[j]) : std::abs(p[j - nx]));
    if (j < nx) {
      xp[j] += step;
      xm[j] -= step;
    } else {
      pp[j - nx] += step;
      pm[j - nx] -= step;
    }
    integrate(xp, pp);
    integrate(xm, pm);
    const Vector column = (xp - xm) / (2.0 * step);
    if (j < nx) {
      S_x.col(j) = column;
    } else {
      S_p.col(j - nx) = column;
    }
  }
}

// max |a - b| / max(1, |b|) entrywise.
inline double mixedError(const Matrix& a, const Matrix& b) {
  double e = 0.0;
  for (Eigen::Index j = 0; j < a.cols(); ++j) {
    for (Eigen::Index i = 0; i < a.rows(); ++i) {
      e = std::max(e, std::abs(a(i, j) - b(i, j)) / std::max(1.0, std::abs(b(i, j))));
    }
  }
  return e;
}

}  // namespace octane::testing
