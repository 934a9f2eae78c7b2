#include "octane/experiments/harness/plant_simulator.hpp"

#include <cmath>
#include <sstream>

#include "octane/core/error.hpp"
#include "octane/core/ode.hpp"

namespace octane::experiments {

// The model with the input held over the sample: x' = f(x, u, p_model), OdeSystem parameters
// (u, p_model). Jacobians come from the model's calcDiff, so CVODE's Newton matrix and the
// sensitivities use the model's analytic fx, fu, fp.
class PlantSimulator::Ode final : public OdeSystem {
 public:
  explicit Ode(const ContinuousDynamics& model)
      : model_(model), nu_(model.nu()), np_model_(model.np()), data_(model.makeWorkspace()) {}

  int nx() const override { return model_.nx(); }
  int np() const override { return nu_ + np_model_; }
  void rhs(double, const VectorCRef& x, const VectorCRef& p, VectorRef xdot) override {
    model_.calc(x, p.head(nu_), p.tail(np_model_), *data_);
    xdot = data_->f;
  }
  bool hasJacobians() const override { return true; }
  void jacobians(double, const VectorCRef& x, const VectorCRef& p, MatrixRef J_x,
                 MatrixRef J_p) override {
    model_.calcDiff(x, p.head(nu_), p.tail(np_model_), *data_);
    J_x = data_->fx;
    J_p.leftCols(nu_) = data_->fu;
    if (np_model_ > 0) J_p.rightCols(np_model_) = data_->fp;
  }

 private:
  const ContinuousDynamics& model_;
  int nu_;
  int np_model_;
  std::unique_ptr<DynamicsData> data_;
};

PlantSimulator::PlantSimulator(const ContinuousDynamics& model,
                               const solvers::CvodeSettings& settings)
    : model_(&model), ode_(std::make_unique<Ode>(model)) {
  integrator_ = std::make_unique<solvers::CvodeIntegrator>(*ode_, settings);
  p_ = Vector::Zero(model.nu() + model.np());
  p_.tail(model.np()) = model.defaultParameters();
  S_p_ = Matrix::Zero(model.nx(), model.nu() + model.np());
}

PlantSimulator::~PlantSimulator() = default;

void PlantSimulator::checkStep(double t, double dt, const VectorCRef& x,
                               const VectorCRef& u) const {
  const std::string& name = model_->name();
  if (!std::isfinite(t)) {
    std::ostringstream os;
    os << "plant simulator '" << name << "': time t = " << t << " (expected a finite number)";
    throw Error(os.str());
  }
  if (!(dt > 0.0) || !std::isfinite(dt)) {
    std::ostringstream os;
    os << "plant simulator '" << name << "': step dt = " << dt
       << " (expected a positive finite number)";
    throw Error(os.str());
  }
  // The messages are built only on failure: step() is on the hot path and must not allocate.
  if (x.size() != model_->nx()) {
    requireSize("plant simulator '" + name + "': state x", x.size(), model_->nx());
  }
  if (u.size() != model_->nu()) {
    requireSize("plant simulator '" + name + "': input u", u.size(), model_->nu());
  }
  if (!x.allFinite()) requireFinite("plant simulator '" + name + "': state x", x);
  if (!u.allFinite()) requireFinite("plant simulator '" + name + "': input u", u);
}

void PlantSimulator::rethrowWithModel(const std::exception& e) const {
  std::ostringstream os;
  os << "plant simulator '" << model_->name() << "': " << e.what();
  // The usual cure of a step budget spent within one sample is a larger budget: name the key.
  const solvers::CvodeSettings& settings = integrator_->settings();
  if (integrator_->lastCallStats().steps >= settings.max_steps) {
    os << "; CVODE used its max_steps = " << settings.max_steps
       << " internal steps within one sample: raise [plant] max_steps (or loosen [plant] rtol = "
       << settings.rtol << ", atol = " << settings.atol << ")";
  }
  throw Error(os.str());
}

void PlantSimulator::step(double t, double dt, VectorRef x, const VectorCRef& u) {
  checkStep(t, dt, x, u);
  p_.head(model_->nu()) = u;
  p_.tail(model_->np()) = model_->defaultParameters();
  try {
    integrator_->integrate(t, t + dt, x, p_);
  } catch (const Error& e) {
    rethrowWithModel(e);
  }
}

void PlantSimulator::step(double t, double dt, VectorRef x, const VectorCRef& u,
                          const VectorCRef& p) {
  checkStep(t, dt, x, u);
  if (p.size() != model_->np()) {
    requireSize("plant simulator '" + model_->name() + "': model parameters p", p.size(),
                model_->np());
  }
  if (!p.allFinite()) {
    requireFinite("plant simulator '" + model_->name() + "': model parameters p", p);
  }
  p_.head(model_->nu()) = u;
  p_.tail(model_->np()) = p;
  try {
    integrator_->integrate(t, t + dt, x, p_);
  } catch (const Error& e) {
    rethrowWithModel(e);
  }
}

void PlantSimulator::stepWithSensitivities(double t, double dt, VectorRef x, const VectorCRef& u,
                                           MatrixRef A, MatrixRef B) {
  checkStep(t, dt, x, u);
  if (A.rows() != model_->nx() || A.cols() != model_->nx()) {
    requireShape("plant simulator '" + model_->name() + "': A", A, model_->nx(), model_->nx());
  }
  if (B.rows() != model_->nx() || B.cols() != model_->nu()) {
    requireShape("plant simulator '" + model_->name() + "': B", B, model_->nx(), model_->nu());
  }
  p_.head(model_->nu()) = u;
  p_.tail(model_->np()) = model_->defaultParameters();
  try {
    integrator_->integrateWithSensitivities(t, t + dt, x, p_, A, S_p_);
  } catch (const Error& e) {
    rethrowWithModel(e);
  }
  B = S_p_.leftCols(model_->nu());
}

const solvers::IntegratorStats& PlantSimulator::stats() const noexcept {
  return integrator_->stats();
}

}  // namespace octane::experiments
