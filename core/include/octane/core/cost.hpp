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

  std::unique_ptr<CostData> makeWorkspace() const { return doMakeWorkspace(); }
  /// Fills d.value.
  void calc(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
            const VectorCRef& u_ref, CostData& d) const;
  /// Fills d.value, gradients and Hessians.
  void calcDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
                const VectorCRef& u_ref, CostData& d) const;

 protected:
  CostTerm(std::string name, int nx, int nu);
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
  const Matrix& weight() const noexcept { return Q_; }

 protected:
  void doCalc(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
              const VectorCRef& u_ref, CostData& d) const override;
  void doCalcDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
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
  const Matrix& weight() const noexcept { return R_; }

 protected:
  void doCalc(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
              const VectorCRef& u_ref, CostData& d) const override;
  void doCalcDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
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

}  // namespace octane
