#pragma once
/// @file
/// The ODE right-hand side that integrators see: x' = f(t, x, p). Integrators (solvers/sundials,
/// the RK4 integrator in core) never see models; adapters such as the plant simulator wrap a model
/// and a held input into an OdeSystem, with p = (u, model parameters) when sensitivities are
/// wanted.

#include <memory>

#include "octane/core/dynamics.hpp"
#include "octane/core/types.hpp"

namespace octane {

class OdeSystem {
 public:
  virtual ~OdeSystem() = default;
  virtual int nx() const = 0;
  /// Number of parameters p that sensitivities may be taken with respect to (0 if none).
  virtual int np() const { return 0; }
  /// x' = f(t, x, p). Must not allocate.
  virtual void rhs(double t, const VectorCRef& x, const VectorCRef& p, VectorRef xdot) = 0;
  /// Whether jacobians() is implemented (otherwise integrators use their own approximations).
  virtual bool hasJacobians() const { return false; }
  /// J_x = df/dx (nx x nx) and J_p = df/dp (nx x np). Must not allocate.
  virtual void jacobians(double t, const VectorCRef& x, const VectorCRef& p, MatrixRef J_x,
                         MatrixRef J_p);
};

/// A model with its input held over an interval: x' = f(x, u) with the input as the integrator's
/// parameters (p = u, np = nu) and the model's default parameters. The Jacobians are the model's
/// (J_x = f_x, J_p = f_u). Borrows model; owns one workspace, so rhs() and jacobians() do not
/// allocate. What a plant step or a discrete map over one sample integrates.
class HeldInputOde final : public OdeSystem {
 public:
  explicit HeldInputOde(const ContinuousDynamics& model);
  int nx() const override { return model_->nx(); }
  int np() const override { return model_->nu(); }
  bool hasJacobians() const override { return true; }
  void rhs(double t, const VectorCRef& x, const VectorCRef& u, VectorRef xdot) override;
  void jacobians(double t, const VectorCRef& x, const VectorCRef& u, MatrixRef J_x,
                 MatrixRef J_p) override;

 private:
  const ContinuousDynamics* model_;
  std::unique_ptr<DynamicsData> ws_;
};

}  // namespace octane
