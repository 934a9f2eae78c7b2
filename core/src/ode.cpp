#include "octane/core/ode.hpp"

#include "octane/core/error.hpp"

namespace octane {

void OdeSystem::jacobians(double, const VectorCRef&, const VectorCRef&, MatrixRef, MatrixRef) {
  throw Error("ODE system: jacobians() called but hasJacobians() is false");
}

}  // namespace octane
