#include "octane/core/constraint.hpp"

#include <cmath>
#include <string>
#include <utility>

#include "octane/core/error.hpp"

namespace octane {

ConstraintData::ConstraintData(int nx, int nu, int ng)
    : g(Vector::Zero(ng)), gx(Matrix::Zero(ng, nx)), gu(Matrix::Zero(ng, nu)) {}

ConstraintTerm::ConstraintTerm(std::string name, int nx, int nu, Vector lower, Vector upper)
    : name_(std::move(name)), nx_(nx), nu_(nu), lower_(std::move(lower)), upper_(std::move(upper)) {
  if (nx < 1 || nu < 0) {
    throw Error("constraint '" + name_ + "': dimensions must satisfy nx >= 1, nu >= 0");
  }
  requireSize("constraint '" + name_ + "' upper bound", upper_.size(), lower_.size());
  for (Eigen::Index i = 0; i < lower_.size(); ++i) {
    if (std::isnan(lower_[i]) || std::isnan(upper_[i]) || lower_[i] > upper_[i]) {
      throw Error("constraint '" + name_ + "' row " + std::to_string(i) +
                  ": expected lower <= upper, got [" + formatNumber(lower_[i]) + ", " +
                  formatNumber(upper_[i]) + "]");
    }
  }
}

std::string ConstraintTerm::rowName(int i) const {
  if (i < 0 || i >= ng()) {
    throw Error("constraint '" + name_ + "': row " + std::to_string(i) +
                " out of range (ng=" + std::to_string(ng()) + ")");
  }
  if (!row_names_.empty()) return row_names_[static_cast<std::size_t>(i)];
  return name_ + "[" + std::to_string(i) + "]";
}

void ConstraintTerm::setRowNames(std::vector<std::string> names) {
  requireSize("constraint '" + name_ + "' row names", static_cast<Eigen::Index>(names.size()),
              ng());
  row_names_ = std::move(names);
}

std::unique_ptr<ConstraintData> ConstraintTerm::makeWorkspace() const {
  return std::make_unique<ConstraintData>(nx_, nu_, ng());
}

namespace {
void checkConstraintArguments(const ConstraintTerm& c, const VectorCRef& x, const VectorCRef& u,
                              const ConstraintData& d) {
  if (x.size() != c.nx()) requireSize("constraint '" + c.name() + "' state x", x.size(), c.nx());
  if (u.size() != c.nu()) requireSize("constraint '" + c.name() + "' input u", u.size(), c.nu());
  if (d.g.size() != c.ng() || d.gx.cols() != c.nx() || d.gu.cols() != c.nu()) {
    throw Error("constraint '" + c.name() +
                "': workspace was not made by a term of these dimensions");
  }
  if (!x.allFinite()) requireFinite("constraint '" + c.name() + "' state x", x);
  if (!u.allFinite()) requireFinite("constraint '" + c.name() + "' input u", u);
}
}  // namespace

void ConstraintTerm::calc(const VectorCRef& x, const VectorCRef& u, ConstraintData& d) const {
  checkConstraintArguments(*this, x, u, d);
  doCalc(x, u, d);
}

void ConstraintTerm::calcDiff(const VectorCRef& x, const VectorCRef& u, ConstraintData& d) const {
  checkConstraintArguments(*this, x, u, d);
  doCalcDiff(x, u, d);
}

StateBounds::StateBounds(std::string name, Vector lower, Vector upper, int nu)
    : ConstraintTerm(std::move(name), static_cast<int>(lower.size()), nu, lower, upper) {}

void StateBounds::doCalc(const VectorCRef& x, const VectorCRef&, ConstraintData& d) const {
  d.g = x;
}

void StateBounds::doCalcDiff(const VectorCRef& x, const VectorCRef&, ConstraintData& d) const {
  d.g = x;
  d.gx.setIdentity();
  d.gu.setZero();
}

InputBounds::InputBounds(std::string name, int nx, Vector lower, Vector upper)
    : ConstraintTerm(std::move(name), nx, static_cast<int>(lower.size()), lower, upper) {}

void InputBounds::doCalc(const VectorCRef&, const VectorCRef& u, ConstraintData& d) const {
  d.g = u;
}

void InputBounds::doCalcDiff(const VectorCRef&, const VectorCRef& u, ConstraintData& d) const {
  d.g = u;
  d.gx.setZero();
  d.gu.setIdentity();
}

LinearConstraint::LinearConstraint(std::string name, Matrix C, Matrix D, Vector lower, Vector upper)
    : ConstraintTerm(std::move(name), static_cast<int>(C.cols()), static_cast<int>(D.cols()),
                     std::move(lower), std::move(upper)),
      C_(std::move(C)),
      D_(std::move(D)) {
  requireShape("constraint '" + this->name() + "' matrix C", C_, ng(), nx());
  requireShape("constraint '" + this->name() + "' matrix D", D_, ng(), nu());
  requireFinite("constraint '" + this->name() + "' matrix C", C_);
  requireFinite("constraint '" + this->name() + "' matrix D", D_);
}

void LinearConstraint::doCalc(const VectorCRef& x, const VectorCRef& u, ConstraintData& d) const {
  d.g.noalias() = C_ * x;
  d.g.noalias() += D_ * u;
}

void LinearConstraint::doCalcDiff(const VectorCRef& x, const VectorCRef& u,
                                  ConstraintData& d) const {
  doCalc(x, u, d);
  d.gx = C_;
  d.gu = D_;
}

NonlinearConstraint::NonlinearConstraint(std::string name, int nx, int nu, Vector lower,
                                         Vector upper, ValueFn value, JacobianFn jacobian,
                                         bool depends_on_input)
    : ConstraintTerm(std::move(name), nx, nu, std::move(lower), std::move(upper)),
      value_(std::move(value)),
      jacobian_(std::move(jacobian)),
      depends_on_input_(depends_on_input) {
  if (!value_ || !jacobian_) {
    throw Error("constraint '" + this->name() + "': value and Jacobian functions are required");
  }
}

void NonlinearConstraint::doCalc(const VectorCRef& x, const VectorCRef& u,
                                 ConstraintData& d) const {
  value_(x, u, d.g);
}

void NonlinearConstraint::doCalcDiff(const VectorCRef& x, const VectorCRef& u,
                                     ConstraintData& d) const {
  jacobian_(x, u, d.g, d.gx, d.gu);
}

}  // namespace octane
