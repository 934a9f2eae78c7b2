#include "octane/core/dynamics.hpp"

#include <string>
#include <utility>

#include "octane/core/error.hpp"

namespace octane {

DynamicsData::DynamicsData(int nx, int nu, int np)
    : f(Vector::Zero(nx)),
      fx(Matrix::Zero(nx, nx)),
      fu(Matrix::Zero(nx, nu)),
      fp(Matrix::Zero(nx, np)) {}

DynamicsBase::DynamicsBase(std::string name, int nx, int nu, int np)
    : name_(std::move(name)), nx_(nx), nu_(nu), np_(np), default_p_(Vector::Zero(np)) {
  if (nx < 1 || nu < 0 || np < 0) {
    throw Error(
        "model '" + name_ + "': dimensions must satisfy nx >= 1, nu >= 0, np >= 0 (got nx=" +
        std::to_string(nx) + ", nu=" + std::to_string(nu) + ", np=" + std::to_string(np) + ")");
  }
  state_names_.reserve(static_cast<std::size_t>(nx));
  for (int i = 0; i < nx; ++i) state_names_.push_back("x[" + std::to_string(i) + "]");
  input_names_.reserve(static_cast<std::size_t>(nu));
  for (int i = 0; i < nu; ++i) input_names_.push_back("u[" + std::to_string(i) + "]");
}

void DynamicsBase::setNames(std::vector<std::string> state_names,
                            std::vector<std::string> input_names) {
  requireSize("model '" + name_ + "' state names", static_cast<Eigen::Index>(state_names.size()),
              nx_);
  requireSize("model '" + name_ + "' input names", static_cast<Eigen::Index>(input_names.size()),
              nu_);
  state_names_ = std::move(state_names);
  input_names_ = std::move(input_names);
}

void DynamicsBase::setDefaultParameters(const VectorCRef& p) {
  requireSize("model '" + name_ + "' parameters p", p.size(), np_);
  requireFinite("model '" + name_ + "' parameters p", p);
  default_p_ = p;
}

void DynamicsBase::checkArguments(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p,
                                  const DynamicsData& d) const {
  // Cheap checks only (sizes, finiteness): these run on every evaluation. Messages are built
  // only on failure, so the good path does not allocate.
  if (x.size() != nx_) requireSize("model '" + name_ + "' state x", x.size(), nx_);
  if (u.size() != nu_) requireSize("model '" + name_ + "' input u", u.size(), nu_);
  if (p.size() != np_) requireSize("model '" + name_ + "' parameters p", p.size(), np_);
  if (d.f.size() != nx_ || d.fu.cols() != nu_ || d.fp.cols() != np_) {
    throw Error("model '" + name_ + "': workspace was not made by a model of these dimensions");
  }
  if (!x.allFinite()) requireFinite("model '" + name_ + "' state x", x);
  if (!u.allFinite()) requireFinite("model '" + name_ + "' input u", u);
  if (!p.allFinite()) requireFinite("model '" + name_ + "' parameters p", p);
}

std::unique_ptr<DynamicsData> DynamicsBase::doMakeWorkspace() const {
  return std::make_unique<DynamicsData>(nx_, nu_, np_);
}

void ContinuousDynamics::calc(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p,
                              DynamicsData& d) const {
  checkArguments(x, u, p, d);
  doCalc(x, u, p, d);
}

void ContinuousDynamics::calcDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p,
                                  DynamicsData& d) const {
  checkArguments(x, u, p, d);
  doCalcDiff(x, u, p, d);
}

DiscreteDynamics::DiscreteDynamics(std::string name, int nx, int nu, int np, double dt)
    : DynamicsBase(std::move(name), nx, nu, np), dt_(dt) {
  requirePositive("model '" + this->name() + "' sample time dt", dt);
}

void DiscreteDynamics::calc(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p,
                            DynamicsData& d) const {
  checkArguments(x, u, p, d);
  doCalc(x, u, p, d);
}

void DiscreteDynamics::calcDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p,
                                DynamicsData& d) const {
  checkArguments(x, u, p, d);
  doCalcDiff(x, u, p, d);
}

}  // namespace octane
