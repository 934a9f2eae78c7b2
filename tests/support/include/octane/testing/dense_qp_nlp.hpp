#pragma once
/// @file
/// A dense QP as an NlpProblem, so that a general NLP solver (Ipopt) can serve as the reference
/// for the exact QP and allocation solvers:
///     min 1/2 x^T H x + g^T x   s.t.   E x = e,   lb <= x <= ub
/// or, with the second constructor, lo <= A x <= hi (equalities where lo = hi).

#include <string>

#include "octane/core/nlp.hpp"
#include "octane/core/types.hpp"

namespace octane::testing {

class DenseQpNlp final : public NlpProblem {
 public:
  /// Copies the data; dense Jacobian and lower-triangular Hessian patterns.
  DenseQpNlp(Matrix H, Vector g, Matrix E, const Vector& e, const Vector& lb, const Vector& ub)
      : DenseQpNlp(std::move(H), std::move(g), std::move(E), e, e, lb, ub) {}
  /// Two-sided rows lo <= A x <= hi.
  DenseQpNlp(Matrix H, Vector g, Matrix A, const Vector& lo, const Vector& hi, const Vector& lb,
             const Vector& ub)
      : NlpProblem("dense qp", static_cast<int>(H.rows()), static_cast<int>(A.rows())),
        H_(std::move(H)),
        g_(std::move(g)),
        E_(std::move(A)) {
    setVariableBounds(lb, ub);
    setConstraintBounds(lo, hi);
    SparsityPattern jac;
    for (Eigen::Index i = 0; i < E_.rows(); ++i)
      for (Eigen::Index j = 0; j < E_.cols(); ++j)
        jac.add(static_cast<int>(i), static_cast<int>(j));
    setJacobianPattern(jac);
    SparsityPattern hess;
    for (Eigen::Index i = 0; i < H_.rows(); ++i)
      for (Eigen::Index j = 0; j <= i; ++j) hess.add(static_cast<int>(i), static_cast<int>(j));
    setHessianPattern(hess);
  }

 protected:
  double doObjective(const VectorCRef& x) override { return 0.5 * x.dot(H_ * x) + g_.dot(x); }
  void doGradient(const VectorCRef& x, VectorRef grad) override { grad = H_ * x + g_; }
  void doConstraints(const VectorCRef& x, VectorRef c) override { c = E_ * x; }
  void doJacobianValues(const VectorCRef&, VectorRef values) override {
    Eigen::Index k = 0;
    for (Eigen::Index i = 0; i < E_.rows(); ++i)
      for (Eigen::Index j = 0; j < E_.cols(); ++j) values(k++) = E_(i, j);
  }
  void doHessianValues(const VectorCRef&, double sigma, const VectorCRef&,
                       VectorRef values) override {
    Eigen::Index k = 0;
    for (Eigen::Index i = 0; i < H_.rows(); ++i)
      for (Eigen::Index j = 0; j <= i; ++j) values(k++) = sigma * H_(i, j);
  }

 private:
  Matrix H_;
  Vector g_;
  Matrix E_;
};

}  // namespace octane::testing
