#include "octane/core/qlpv.hpp"

#include <cmath>
#include <sstream>
#include <utility>

#include "octane/core/error.hpp"
#include "octane/core/rk4.hpp"

namespace octane {

QlpvRealisation::QlpvRealisation(std::string name, int nx, int nu, int nz, int nrho)
    : name_(std::move(name)), nx_(nx), nu_(nu), nz_(nz), nrho_(nrho) {
  if (nx < 1 || nu < 1 || nz < 0 || nrho < 1) {
    std::ostringstream os;
    os << "quasi-LPV realisation '" << name_ << "': expected nx >= 1, nu >= 1, nz >= 0 and "
       << "nrho >= 1, got nx = " << nx << ", nu = " << nu << ", nz = " << nz << ", nrho = " << nrho;
    throw Error(os.str());
  }
}

void QlpvRealisation::scheduling(const VectorCRef& x, const VectorCRef& u, VectorRef rho) const {
  if (x.size() != nx_) requireSize("realisation '" + name_ + "' scheduling state x", x.size(), nx_);
  if (u.size() != nu_) requireSize("realisation '" + name_ + "' scheduling input u", u.size(), nu_);
  if (rho.size() != nrho_) requireSize("realisation '" + name_ + "' rho", rho.size(), nrho_);
  if (!x.allFinite()) requireFinite("realisation '" + name_ + "' scheduling state x", x);
  if (!u.allFinite()) requireFinite("realisation '" + name_ + "' scheduling input u", u);
  doScheduling(x, u, rho);
}

void QlpvRealisation::discretise(const VectorCRef& rho, double dt, QlpvData& data, MatrixRef A,
                                 MatrixRef B, VectorRef c, MatrixRef C, MatrixRef D,
                                 VectorRef z0) const {
  // Checks first; messages are built only on failure.
  if (rho.size() != nrho_) requireSize("realisation '" + name_ + "' rho", rho.size(), nrho_);
  if (!rho.allFinite()) requireFinite("realisation '" + name_ + "' rho", rho);
  if (!(dt > 0.0) || !std::isfinite(dt)) requirePositive("realisation '" + name_ + "' dt", dt);
  if (A.rows() != nx_ || A.cols() != nx_)
    requireShape("realisation '" + name_ + "' A", A, nx_, nx_);
  if (B.rows() != nx_ || B.cols() != nu_)
    requireShape("realisation '" + name_ + "' B", B, nx_, nu_);
  if (c.size() != nx_) requireSize("realisation '" + name_ + "' c", c.size(), nx_);
  if (C.rows() != nz_ || C.cols() != nx_)
    requireShape("realisation '" + name_ + "' C", C, nz_, nx_);
  if (D.rows() != nz_ || D.cols() != nu_)
    requireShape("realisation '" + name_ + "' D", D, nz_, nu_);
  if (z0.size() != nz_) requireSize("realisation '" + name_ + "' z0", z0.size(), nz_);
  doDiscretise(rho, dt, data, A, B, c, C, D, z0);
}

namespace {

struct LinearisedData final : QlpvData {
  LinearisedData(const ContinuousDynamics& model, const IntegratorFactory& factory)
      : ode(model), x(Vector::Zero(model.nx())) {
    integrator = factory ? factory(ode) : rk4Integrator();
    if (!integrator) throw Error("LinearisedQlpv: the integrator factory returned nothing");
    if (!integrator->supportsSensitivities()) {
      throw Error("LinearisedQlpv: integrator '" + std::string(integrator->name()) +
                  "' provides no sensitivities (the realisation needs dPhi/dx and dPhi/du)");
    }
  }
  // rk4Integrator() binds lazily: the factory is called with the ODE above.
  std::unique_ptr<Integrator> rk4Integrator() { return octane::rk4Integrator()(ode); }

  HeldInputOde ode;
  std::unique_ptr<Integrator> integrator;
  Vector x;
};

}  // namespace

LinearisedQlpv::LinearisedQlpv(const ContinuousDynamics& model, IntegratorFactory integrator)
    : QlpvRealisation("linearised " + model.name(), model.nx(), model.nu(), 0,
                      model.nx() + model.nu()),
      model_(&model),
      integrator_(std::move(integrator)) {
  // Fail at construction, not at the first sample, if the integrator cannot serve.
  LinearisedData probe(model, integrator_);
}

std::unique_ptr<QlpvData> LinearisedQlpv::doMakeData() const {
  return std::make_unique<LinearisedData>(*model_, integrator_);
}

void LinearisedQlpv::doScheduling(const VectorCRef& x, const VectorCRef& u, VectorRef rho) const {
  rho.head(nx()) = x;
  rho.tail(nu()) = u;
}

void LinearisedQlpv::doDiscretise(const VectorCRef& rho, double dt, QlpvData& data, MatrixRef A,
                                  MatrixRef B, VectorRef c, MatrixRef, MatrixRef, VectorRef) const {
  auto* d = dynamic_cast<LinearisedData*>(&data);
  if (d == nullptr) throw Error("realisation '" + name() + "': data was not made by makeData()");
  const auto xs = rho.head(nx());
  const auto us = rho.tail(nu());
  d->x = xs;
  d->integrator->integrateWithSensitivities(0.0, dt, d->x, us, A, B);
  c = d->x;
  c.noalias() -= A * xs;
  c.noalias() -= B * us;
}

}  // namespace octane
