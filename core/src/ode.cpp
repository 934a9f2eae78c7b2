#include "octane/core/ode.hpp"

#include "octane/core/error.hpp"

namespace octane {

void OdeSystem::jacobians(double, const VectorCRef&, const VectorCRef&, MatrixRef, MatrixRef) {
  throw Error("ODE system: jacobians() called but hasJacobians() is false");
}

HeldInputOde::HeldInputOde(const ContinuousDynamics& model)
    : model_(&model), ws_(model.makeWorkspace()) {}

void HeldInputOde::rhs(double, const VectorCRef& x, const VectorCRef& u, VectorRef xdot) {
  model_->calc(x, u, *ws_);
  xdot = ws_->f;
}

void HeldInputOde::jacobians(double, const VectorCRef& x, const VectorCRef& u, MatrixRef J_x,
                             MatrixRef J_p) {
  model_->calcDiff(x, u, *ws_);
  J_x = ws_->fx;
  J_p = ws_->fu;
}

}  // namespace octane
