#pragma once
/// @file
/// Cost terms l(x, u; x_ref, u_ref) with value, gradient and Hessian, and their weighted sum.
///
/// Convention: quadratic terms carry a factor 1/2, l = 1/2 (x - x_ref)^T Q (x - x_ref), so the
/// Hessian is Q itself. Terminal terms are evaluated with an input of size nu that they ignore
/// (dependsOnInput() is false for them).

#include <memory>
#include <string>
#include <vector>

#include "octane/core/types.hpp"

namespace octane {

/// Workspace of a cost term: value and derivatives. lux is d^2 l / (du dx), nu x nx.
struct CostData {
  CostData(int nx, int nu);
  virtual ~CostData() = default;
  CostData(const CostData&) = delete;
  CostData& operator=(const CostData&) = delete;

  double value = 0.0;
  Vector lx;
  Vector lu;
  Matrix lxx;
  Matrix luu;
  Matrix lux;
};

/// One term of a cost. Non-virtual calc()/calcDiff() check arguments, then call the term.
class CostTerm {
 public:
  virtual ~CostTerm() = default;

  const std::string& name() const noexcept { return name_; }
  int nx() const noexcept { return nx_; }
  int nu() const noexcept { return nu_; }
  /// False for terms that may be used as terminal costs (they never read u).
  virtual bool dependsOnInput() const = 0;
  /// True when the term is exactly quadratic in (x, u) for a fixed reference: its Hessian is
  /// constant and its gradient affine, so one evaluation at any point describes it everywhere.
  /// Transcriptions that build QPs (the qLPV-NMPC) copy such terms instead of re-expanding them.
  virtual bool isQuadratic() const { return false; }
  /// False when calcDiff's Hessian is a documented approximation (Gauss-Newton), not the exact
  /// second derivative; the derivative checks then compare it with the approximation's own
  /// definition instead of differences of the gradient.
  virtual bool exactHessian() const { return true; }

  std::unique_ptr<CostData> makeWorkspace() const { return doMakeWorkspace(); }
  /// Fills d.value.
  void calc(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
            const VectorCRef& u_ref, CostData& d) const;
  /// Fills d.value, gradients and Hessians.
  void calcDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
                const VectorCRef& u_ref, CostData& d) const;
  /// Fills d.value, d.lx and d.lu only (the Hessian fields are unspecified afterwards). For terms
  /// whose Hessian is costly to copy or form (the QP-building transcriptions need a quadratic
  /// term's gradient every sample, its Hessian once).
  void calcGradient(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
                    const VectorCRef& u_ref, CostData& d) const;

 protected:
  CostTerm(std::string name, int nx, int nu);
  /// Default: doCalcDiff.
  virtual void doCalcGradient(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
                              const VectorCRef& u_ref, CostData& d) const;
  virtual std::unique_ptr<CostData> doMakeWorkspace() const;
  virtual void doCalc(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
                      const VectorCRef& u_ref, CostData& d) const = 0;
  virtual void doCalcDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
                          const VectorCRef& u_ref, CostData& d) const = 0;

 private:
  std::string name_;
  int nx_;
  int nu_;
};

/// 1/2 (x - x_ref)^T Q (x - x_ref), Q symmetric positive semi-definite.
class QuadraticStateCost final : public CostTerm {
 public:
  QuadraticStateCost(std::string name, const MatrixCRef& Q, int nu);
  bool dependsOnInput() const override { return false; }
  bool isQuadratic() const override { return true; }
  const Matrix& weight() const noexcept { return Q_; }

 protected:
  void doCalc(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
              const VectorCRef& u_ref, CostData& d) const override;
  void doCalcDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
                  const VectorCRef& u_ref, CostData& d) const override;
  void doCalcGradient(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
                      const VectorCRef& u_ref, CostData& d) const override;
  std::unique_ptr<CostData> doMakeWorkspace() const override;

 private:
  Matrix Q_;
};

/// 1/2 (u - u_ref)^T R (u - u_ref), R symmetric positive semi-definite.
class QuadraticInputCost final : public CostTerm {
 public:
  QuadraticInputCost(std::string name, int nx, const MatrixCRef& R);
  bool dependsOnInput() const override { return true; }
  bool isQuadratic() const override { return true; }
  const Matrix& weight() const noexcept { return R_; }

 protected:
  void doCalc(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
              const VectorCRef& u_ref, CostData& d) const override;
  void doCalcDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
                  const VectorCRef& u_ref, CostData& d) const override;
  void doCalcGradient(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
                      const VectorCRef& u_ref, CostData& d) const override;
  std::unique_ptr<CostData> doMakeWorkspace() const override;

 private:
  Matrix R_;
};

/// Weighted sum of cost terms: l = sum_i w_i l_i. Itself a cost term, so sums nest.
class CostSum final : public CostTerm {
 public:
  CostSum(std::string name, int nx, int nu);

  /// Adds a term; throws octane::Error naming the term on a dimension mismatch or a negative or
  /// non-finite weight.
  void add(std::unique_ptr<CostTerm> term, double weight = 1.0);
  std::size_t size() const noexcept { return terms_.size(); }
  const CostTerm& term(std::size_t i) const { return *terms_.at(i).term; }
  double weight(std::size_t i) const { return terms_.at(i).weight; }
  bool dependsOnInput() const override;
  bool isQuadratic() const override;   ///< every term is
  bool exactHessian() const override;  ///< every term's is

 protected:
  std::unique_ptr<CostData> doMakeWorkspace() const override;
  void doCalc(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
              const VectorCRef& u_ref, CostData& d) const override;
  void doCalcDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
                  const VectorCRef& u_ref, CostData& d) const override;

 private:
  struct Entry {
    std::unique_ptr<CostTerm> term;
    double weight;
  };
  std::vector<Entry> terms_;
};

/// Workspace of a ResidualCost: the residual r and its Jacobians beside the cost's own fields.
/// Derived terms extend it with their own scratch memory.
struct ResidualCostData : CostData {
  ResidualCostData(int nx, int nu, int nr);
  Vector r;           ///< r(x, u), size nr
  Matrix r_x;         ///< dr/dx, nr x nx
  Matrix r_u;         ///< dr/du, nr x nu
  Vector Wr;          ///< scratch: W r
  Matrix W_rx, W_ru;  ///< scratch: W r_x, W r_u
};

/// A least-squares term l = 1/2 r(x, u)^T W r(x, u) for a residual r with Jacobians, W symmetric
/// positive semi-definite (nr x nr). Value and gradient are exact; the Hessian is the
/// Gauss-Newton one, lxx = r_x^T W r_x, luu = r_u^T W r_u, lux = r_u^T W r_x (it leaves out the
/// second derivatives of r weighted by W r; exactHessian() is false).
///
/// Because the term says what its residual is, a QP-building transcription can keep it as an
/// output z = r of its QP: the qLPV-NMPC takes z from a quasi-LPV realisation that realises r
/// exactly (a closed chain's contact wrenches, say), or linearises r at the scheduling trajectory.
class ResidualCost : public CostTerm {
 public:
  int nr() const noexcept { return static_cast<int>(W_.rows()); }
  const Matrix& weight() const noexcept { return W_; }
  bool exactHessian() const override { return false; }

  /// Fills d.r (d from this term's makeWorkspace()).
  void residual(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
                const VectorCRef& u_ref, ResidualCostData& d) const;
  /// Fills d.r, d.r_x and d.r_u.
  void residualDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
                    const VectorCRef& u_ref, ResidualCostData& d) const;

 protected:
  /// W: nr x nr, symmetric positive semi-definite and finite (octane::Error naming the term).
  ResidualCost(std::string name, int nx, int nu, const MatrixCRef& W);
  /// Derived terms that need scratch memory return a ResidualCostData subclass.
  std::unique_ptr<CostData> doMakeWorkspace() const override;
  virtual void doResidual(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
                          const VectorCRef& u_ref, ResidualCostData& d) const = 0;
  virtual void doResidualDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
                              const VectorCRef& u_ref, ResidualCostData& d) const = 0;

 private:
  void doCalc(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
              const VectorCRef& u_ref, CostData& d) const final;
  void doCalcDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
                  const VectorCRef& u_ref, CostData& d) const final;
  ResidualCostData& data(CostData& d) const;

  Matrix W_;
};

}  // namespace octane
