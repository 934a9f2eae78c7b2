#pragma once
/// @file
/// Any LtvQp as an NlpProblem, so that a general NLP solver (solvers/ipopt, solvers/nlopt) can
/// solve the same structured QP as the QP backends: a cross-check of their results and the way
/// `octane replay --solver ipopt|nlopt` re-solves a dumped QP.
///
/// Variables w = [u_0, x_1, u_1, x_2, ..., u_{N-1}, x_N] (x_0 = x0 is substituted); the output
/// term is folded into the cost as in the QP backends; rows: per stage the dynamics x_{k+1} -
/// A x_k - B u_k = c (nx), the general rows (ng), the stage equalities (ne), then the terminal
/// rows. The objective differs from LtvQp's by constant() (the terms in x0 alone and the output
/// term's constant). Jacobian and Hessian are constant; their patterns are the structurally
/// non-zero entries of the given data. Names come from the QP's names ("x_3[cart position]",
/// "dynamics of state 'pole angle', stage 2", "row 'cart force limit', stage 4").

#include <string>

#include "octane/core/nlp.hpp"
#include "octane/solvers/qp/ltv_qp.hpp"

namespace octane::solvers {

class LtvQpNlp final : public NlpProblem {
 public:
  /// Copies what it needs of qp (validated first: octane::Error on malformed data, and on a
  /// crossed bound pair, which NlpProblem cannot hold). The initial guess is zero, moved into the
  /// variable bounds.
  explicit LtvQpNlp(const LtvQp& qp);

  /// Splits w into the QP backends' layout: x (nx x N+1, column 0 = x0) and u (nu x N).
  void unpack(const VectorCRef& w, Matrix& x, Matrix& u) const;
  /// LtvQp's objective at the same point = NLP objective + constant().
  double constant() const noexcept { return constant_; }

 protected:
  double doObjective(const VectorCRef& w) override;
  void doGradient(const VectorCRef& w, VectorRef grad) override;
  void doConstraints(const VectorCRef& w, VectorRef g) override;
  void doJacobianValues(const VectorCRef& w, VectorRef values) override;
  void doHessianValues(const VectorCRef& w, double sigma, const VectorCRef& lambda,
                       VectorRef values) override;
  std::string doVariableName(int i) const override;
  std::string doConstraintName(int i) const override;

 private:
  LtvQp qp_;  // for the names
  Matrix H_, J_;
  Vector g_;
  double constant_ = 0.0;
};

}  // namespace octane::solvers
