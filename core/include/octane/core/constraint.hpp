#pragma once
/// @file
/// Constraint terms lower <= g(x, u) <= upper, with Jacobians. lower == upper marks an equality.
///
/// Kinds let a transcription treat simple bounds as variable bounds and linear terms as linear
/// rows; every kind can also be evaluated generically. Row names ("cart-pole input bounds[0]",
/// or per-row names given by the term) are what solvers and reports use to say which constraint
/// is violated.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "octane/core/types.hpp"

namespace octane {

struct ConstraintData {
  ConstraintData(int nx, int nu, int ng);
  virtual ~ConstraintData() = default;
  ConstraintData(const ConstraintData&) = delete;
  ConstraintData& operator=(const ConstraintData&) = delete;

  Vector g;   ///< value, size ng
  Matrix gx;  ///< ng x nx
  Matrix gu;  ///< ng x nu
};

enum class ConstraintKind {
  StateBounds,  ///< g = x
  InputBounds,  ///< g = u
  Linear,       ///< g = C x + D u
  Nonlinear,    ///< general g(x, u)
};

class ConstraintTerm {
 public:
  virtual ~ConstraintTerm() = default;

  const std::string& name() const noexcept { return name_; }
  int nx() const noexcept { return nx_; }
  int nu() const noexcept { return nu_; }
  int ng() const noexcept { return static_cast<int>(lower_.size()); }
  const Vector& lower() const noexcept { return lower_; }
  const Vector& upper() const noexcept { return upper_; }
  virtual ConstraintKind kind() const = 0;
  /// True when g does not read u (so the term may be used as a terminal constraint).
  virtual bool dependsOnInput() const = 0;
  /// "name[i]" unless the term was given row names.
  std::string rowName(int i) const;
  void setRowNames(std::vector<std::string> names);

  std::unique_ptr<ConstraintData> makeWorkspace() const;
  void calc(const VectorCRef& x, const VectorCRef& u, ConstraintData& d) const;
  void calcDiff(const VectorCRef& x, const VectorCRef& u, ConstraintData& d) const;

 protected:
  /// Checks lower <= upper entrywise (infinite entries allowed, NaN not).
  ConstraintTerm(std::string name, int nx, int nu, Vector lower, Vector upper);
  virtual void doCalc(const VectorCRef& x, const VectorCRef& u, ConstraintData& d) const = 0;
  virtual void doCalcDiff(const VectorCRef& x, const VectorCRef& u, ConstraintData& d) const = 0;

 private:
  std::string name_;
  int nx_;
  int nu_;
  Vector lower_;
  Vector upper_;
  std::vector<std::string> row_names_;
};

/// lower <= x <= upper.
class StateBounds final : public ConstraintTerm {
 public:
  StateBounds(std::string name, Vector lower, Vector upper, int nu);
  ConstraintKind kind() const override { return ConstraintKind::StateBounds; }
  bool dependsOnInput() const override { return false; }

 protected:
  void doCalc(const VectorCRef& x, const VectorCRef& u, ConstraintData& d) const override;
  void doCalcDiff(const VectorCRef& x, const VectorCRef& u, ConstraintData& d) const override;
};

/// lower <= u <= upper.
class InputBounds final : public ConstraintTerm {
 public:
  InputBounds(std::string name, int nx, Vector lower, Vector upper);
  ConstraintKind kind() const override { return ConstraintKind::InputBounds; }
  bool dependsOnInput() const override { return true; }

 protected:
  void doCalc(const VectorCRef& x, const VectorCRef& u, ConstraintData& d) const override;
  void doCalcDiff(const VectorCRef& x, const VectorCRef& u, ConstraintData& d) const override;
};

/// lower <= C x + D u <= upper.
class LinearConstraint final : public ConstraintTerm {
 public:
  LinearConstraint(std::string name, Matrix C, Matrix D, Vector lower, Vector upper);
  ConstraintKind kind() const override { return ConstraintKind::Linear; }
  bool dependsOnInput() const override { return D_.size() > 0 && !D_.isZero(0.0); }
  const Matrix& C() const noexcept { return C_; }
  const Matrix& D() const noexcept { return D_; }

 protected:
  void doCalc(const VectorCRef& x, const VectorCRef& u, ConstraintData& d) const override;
  void doCalcDiff(const VectorCRef& x, const VectorCRef& u, ConstraintData& d) const override;

 private:
  Matrix C_;
  Matrix D_;
};

/// lower <= g(x, u) <= upper for a user function with its Jacobians. The callables must not
/// allocate (they run inside solver iterations).
class NonlinearConstraint final : public ConstraintTerm {
 public:
  using ValueFn = std::function<void(const VectorCRef& x, const VectorCRef& u, VectorRef g)>;
  using JacobianFn = std::function<void(const VectorCRef& x, const VectorCRef& u, VectorRef g,
                                        MatrixRef gx, MatrixRef gu)>;
  NonlinearConstraint(std::string name, int nx, int nu, Vector lower, Vector upper, ValueFn value,
                      JacobianFn jacobian, bool depends_on_input = true);
  ConstraintKind kind() const override { return ConstraintKind::Nonlinear; }
  bool dependsOnInput() const override { return depends_on_input_; }

 protected:
  void doCalc(const VectorCRef& x, const VectorCRef& u, ConstraintData& d) const override;
  void doCalcDiff(const VectorCRef& x, const VectorCRef& u, ConstraintData& d) const override;

 private:
  ValueFn value_;
  JacobianFn jacobian_;
  bool depends_on_input_;
};

}  // namespace octane
