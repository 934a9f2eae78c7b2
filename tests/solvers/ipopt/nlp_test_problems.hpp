#pragma once
// Small NLPs with published or analytic optima, shared by the NLP interface and solver tests.

#include <cmath>
#include <limits>
#include <stdexcept>

#include "octane/core/error.hpp"
#include "octane/core/nlp.hpp"

namespace octane::testing {

/// Hock-Schittkowski problem 71 (Ipopt's tutorial problem):
///   min x1 x4 (x1 + x2 + x3) + x3  s.t.  x1 x2 x3 x4 >= 25,  sum x_i^2 = 40,  1 <= x <= 5,
/// started at (1, 5, 5, 1). Published optimum f* = 17.0140173 at
/// x* = (1, 4.74299963, 3.82114998, 1.37940829).
class Hs071 final : public NlpProblem {
 public:
  explicit Hs071(bool exact_hessian = true) : NlpProblem("hs071", 4, 2) {
    const double inf = std::numeric_limits<double>::infinity();
    setVariableBounds(Vector::Constant(4, 1.0), Vector::Constant(4, 5.0));
    setConstraintBounds(Eigen::Vector2d(25.0, 40.0), Eigen::Vector2d(inf, 40.0));
    std::vector<std::pair<int, int>> jac;
    for (int i = 0; i < 2; ++i) {
      for (int j = 0; j < 4; ++j) jac.emplace_back(i, j);
    }
    setJacobianPattern(jac);
    if (exact_hessian) {
      std::vector<std::pair<int, int>> hess;
      for (int i = 0; i < 4; ++i) {
        for (int j = 0; j <= i; ++j) hess.emplace_back(i, j);
      }
      setHessianPattern(hess);
    }
    setInitialGuess(Eigen::Vector4d(1.0, 5.0, 5.0, 1.0));
  }
  static constexpr double kOptimum = 17.0140173;
  static Eigen::Vector4d solution() { return {1.0, 4.74299963, 3.82114998, 1.37940829}; }

 protected:
  double doObjective(const VectorCRef& x) override {
    return x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2];
  }
  void doGradient(const VectorCRef& x, VectorRef grad) override {
    grad[0] = x[3] * (2.0 * x[0] + x[1] + x[2]);
    grad[1] = x[0] * x[3];
    grad[2] = x[0] * x[3] + 1.0;
    grad[3] = x[0] * (x[0] + x[1] + x[2]);
  }
  void doConstraints(const VectorCRef& x, VectorRef g) override {
    g[0] = x[0] * x[1] * x[2] * x[3];
    g[1] = x.squaredNorm();
  }
  void doJacobianValues(const VectorCRef& x, VectorRef v) override {
    v[0] = x[1] * x[2] * x[3];
    v[1] = x[0] * x[2] * x[3];
    v[2] = x[0] * x[1] * x[3];
    v[3] = x[0] * x[1] * x[2];
    for (int j = 0; j < 4; ++j) v[4 + j] = 2.0 * x[j];
  }
  void doHessianValues(const VectorCRef& x, double s, const VectorCRef& l, VectorRef v) override {
    // Lower triangle row by row: (0,0) (1,0) (1,1) (2,0) (2,1) (2,2) (3,0) (3,1) (3,2) (3,3).
    v[0] = s * 2.0 * x[3] + l[1] * 2.0;
    v[1] = s * x[3] + l[0] * x[2] * x[3];
    v[2] = l[1] * 2.0;
    v[3] = s * x[3] + l[0] * x[1] * x[3];
    v[4] = l[0] * x[0] * x[3];
    v[5] = l[1] * 2.0;
    v[6] = s * (2.0 * x[0] + x[1] + x[2]) + l[0] * x[1] * x[2];
    v[7] = s * x[0] + l[0] * x[0] * x[2];
    v[8] = s * x[0] + l[0] * x[0] * x[1];
    v[9] = l[1] * 2.0;
  }
  std::string doConstraintName(int i) const override {
    return i == 0 ? "product >= 25" : "sum of squares = 40";
  }
};

/// min (x0 - 3)^2 + (x1 - 2)^2  s.t.  x0 <= 1,  0 <= x1 <= 5,  x0 + x1 <= 2.5.
/// Analytic optimum x* = (1, 1.5), f* = 4.25, with the bound x0 <= 1 active (z_upper[0] = 3) and
/// the constraint active (lambda = 1).
class ActiveBoundProblem final : public NlpProblem {
 public:
  ActiveBoundProblem() : NlpProblem("active bound", 2, 1) {
    const double inf = std::numeric_limits<double>::infinity();
    setVariableBounds(Eigen::Vector2d(-inf, 0.0), Eigen::Vector2d(1.0, 5.0));
    setConstraintBounds(Vector::Constant(1, -inf), Vector::Constant(1, 2.5));
    setJacobianPattern({{0, 0}, {0, 1}});
    setHessianPattern({{0, 0}, {1, 1}});
    setInitialGuess(Eigen::Vector2d(0.0, 0.0));
  }

 protected:
  double doObjective(const VectorCRef& x) override {
    return (x[0] - 3.0) * (x[0] - 3.0) + (x[1] - 2.0) * (x[1] - 2.0);
  }
  void doGradient(const VectorCRef& x, VectorRef grad) override {
    grad[0] = 2.0 * (x[0] - 3.0);
    grad[1] = 2.0 * (x[1] - 2.0);
  }
  void doConstraints(const VectorCRef& x, VectorRef g) override { g[0] = x[0] + x[1]; }
  void doJacobianValues(const VectorCRef&, VectorRef v) override { v.setOnes(); }
  void doHessianValues(const VectorCRef&, double s, const VectorCRef&, VectorRef v) override {
    v.setConstant(2.0 * s);
  }
};

/// min x0^2 + x1^2  s.t.  x0^2 + x1^2 <= 1,  x0 + x1 >= 3: the disc and the half-plane do not
/// meet (the half-plane is at distance 3 / sqrt 2 > 1 from the origin).
class InfeasibleProblem final : public NlpProblem {
 public:
  InfeasibleProblem() : NlpProblem("infeasible", 2, 2) {
    const double inf = std::numeric_limits<double>::infinity();
    setConstraintBounds(Eigen::Vector2d(-inf, 3.0), Eigen::Vector2d(1.0, inf));
    setJacobianPattern({{0, 0}, {0, 1}, {1, 0}, {1, 1}});
    setHessianPattern({{0, 0}, {1, 1}});
    setInitialGuess(Eigen::Vector2d(0.1, 0.2));
  }

 protected:
  double doObjective(const VectorCRef& x) override { return x.squaredNorm(); }
  void doGradient(const VectorCRef& x, VectorRef grad) override { grad = 2.0 * x; }
  void doConstraints(const VectorCRef& x, VectorRef g) override {
    g[0] = x.squaredNorm();
    g[1] = x[0] + x[1];
  }
  void doJacobianValues(const VectorCRef& x, VectorRef v) override {
    v[0] = 2.0 * x[0];
    v[1] = 2.0 * x[1];
    v[2] = 1.0;
    v[3] = 1.0;
  }
  void doHessianValues(const VectorCRef&, double s, const VectorCRef& l, VectorRef v) override {
    v.setConstant(2.0 * s + 2.0 * l[0]);
  }
};

/// min sum_i w_i (x_i - c_i)^2 over the box [0, 1]^3 with c = (-0.5, 0.25, 2): the optimum is the
/// projection of c, (0, 0.25, 1), two bounds active. Stands in for weight tuning (bounds only).
class BoxQuadratic final : public NlpProblem {
 public:
  BoxQuadratic() : NlpProblem("box quadratic", 3, 0) {
    setVariableBounds(Vector::Zero(3), Vector::Ones(3));
    setInitialGuess(Eigen::Vector3d(0.5, 0.5, 0.5));
  }
  static Eigen::Vector3d solution() { return {0.0, 0.25, 1.0}; }

 protected:
  double doObjective(const VectorCRef& x) override {
    return (w_.array() * (x - c_).array().square()).sum();
  }
  void doGradient(const VectorCRef& x, VectorRef grad) override {
    grad = 2.0 * (w_.array() * (x - c_).array()).matrix();
  }
  void doConstraints(const VectorCRef&, VectorRef) override {}
  void doJacobianValues(const VectorCRef&, VectorRef) override {}

 private:
  Eigen::Vector3d c_{-0.5, 0.25, 2.0};
  Eigen::Vector3d w_{1.0, 3.0, 0.5};
};

/// A problem whose objective throws, to check that solvers hand the exception back.
class ThrowingProblem final : public NlpProblem {
 public:
  ThrowingProblem() : NlpProblem("throwing", 1, 0) {}

 protected:
  double doObjective(const VectorCRef&) override {
    throw Error("throwing: objective evaluation failed on purpose");
  }
  void doGradient(const VectorCRef&, VectorRef grad) override { grad.setZero(); }
  void doConstraints(const VectorCRef&, VectorRef) override {}
  void doJacobianValues(const VectorCRef&, VectorRef) override {}
};

}  // namespace octane::testing
