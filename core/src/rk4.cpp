#include "octane/core/rk4.hpp"

#include <cmath>
#include <memory>
#include <sstream>

#include "octane/core/error.hpp"

namespace octane {

void Rk4Settings::validate() const {
  if (substeps < 1) {
    throw Error("Rk4Settings.substeps: expected at least 1, got " + std::to_string(substeps));
  }
}

Rk4Integrator::Rk4Integrator(OdeSystem& system, const Rk4Settings& settings)
    : system_(&system),
      settings_(settings),
      nx_(system.nx()),
      np_(system.np()),
      has_jacobians_(system.hasJacobians()) {
  settings_.validate();
  if (nx_ < 1) {
    throw Error("RK4 integrator: the ODE system has nx = " + std::to_string(nx_) +
                " (expected at least 1 state)");
  }
  if (np_ < 0) {
    throw Error("RK4 integrator: the ODE system has np = " + std::to_string(np_) +
                " (expected 0 or more parameters)");
  }
  const int ns = nx_ + np_;
  p_ = Vector::Zero(np_);
  for (Vector* v : {&k1_, &k2_, &k3_, &k4_, &xs_}) *v = Vector::Zero(nx_);
  for (Matrix* m : {&S_, &Ss_, &dk1_, &dk2_, &dk3_, &dk4_}) *m = Matrix::Zero(nx_, ns);
  J_x_ = Matrix::Zero(nx_, nx_);
  J_p_ = Matrix::Zero(nx_, np_);
}

void Rk4Integrator::checkArguments(double t0, double t1, const VectorCRef& x,
                                   const VectorCRef& p) const {
  if (!std::isfinite(t0) || !std::isfinite(t1) || t1 < t0) {
    std::ostringstream os;
    os << "RK4 integrator: interval [t0, t1] = [" << t0 << ", " << t1
       << "] (expected finite times with t1 >= t0)";
    throw Error(os.str());
  }
  requireSize("RK4 integrator: state x", x.size(), nx_);
  requireSize("RK4 integrator: parameters p", p.size(), np_);
  requireFinite("RK4 integrator: state x", x);
  requireFinite("RK4 integrator: parameters p", p);
}

void Rk4Integrator::checkResult(double t, const VectorCRef& x) const {
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i])) {
      std::ostringstream os;
      os << "RK4 integrator: state entry " << i << " became " << x[i]
         << " in the step from t = " << t
         << " (the ODE system returned non-finite values or the step is unstable)";
      throw Error(os.str());
    }
  }
}

void Rk4Integrator::integrate(double t0, double t1, VectorRef x, const VectorCRef& p) {
  checkArguments(t0, t1, x, p);
  if (t1 == t0) return;
  p_ = p;
  const double h = (t1 - t0) / settings_.substeps;
  for (int i = 0; i < settings_.substeps; ++i) {
    const double t = t0 + i * h;
    system_->rhs(t, x, p_, k1_);
    xs_ = x + 0.5 * h * k1_;
    system_->rhs(t + 0.5 * h, xs_, p_, k2_);
    xs_ = x + 0.5 * h * k2_;
    system_->rhs(t + 0.5 * h, xs_, p_, k3_);
    xs_ = x + h * k3_;
    system_->rhs(t + h, xs_, p_, k4_);
    x += (h / 6.0) * (k1_ + 2.0 * k2_ + 2.0 * k3_ + k4_);
    rhs_evaluations_ += 4;
    checkResult(t, x);
  }
}

void Rk4Integrator::stage(double t, const Vector& xs, const Matrix& Ss, Vector& k, Matrix& dk) {
  system_->rhs(t, xs, p_, k);
  system_->jacobians(t, xs, p_, J_x_, J_p_);
  ++rhs_evaluations_;
  ++jacobian_evaluations_;
  // Stage k = f(t, xs(x0, p), p): d k / d(x0, p) = J_x dxs/d(x0, p) + [0  J_p].
  dk.noalias() = J_x_ * Ss;
  dk.rightCols(np_) += J_p_;
}

void Rk4Integrator::integrateWithSensitivities(double t0, double t1, VectorRef x,
                                               const VectorCRef& p, MatrixRef S_x, MatrixRef S_p) {
  if (!has_jacobians_) {
    throw Error(
        "RK4 integrator: integrateWithSensitivities() needs an ODE system with analytic "
        "Jacobians (hasJacobians() is false)");
  }
  checkArguments(t0, t1, x, p);
  requireShape("RK4 integrator: S_x", S_x, nx_, nx_);
  requireShape("RK4 integrator: S_p", S_p, nx_, np_);
  p_ = p;
  S_.setZero();
  S_.leftCols(nx_).setIdentity();
  if (t1 > t0) {
    const double h = (t1 - t0) / settings_.substeps;
    for (int i = 0; i < settings_.substeps; ++i) {
      const double t = t0 + i * h;
      xs_ = x;
      stage(t, xs_, S_, k1_, dk1_);
      xs_ = x + 0.5 * h * k1_;
      Ss_ = S_ + 0.5 * h * dk1_;
      stage(t + 0.5 * h, xs_, Ss_, k2_, dk2_);
      xs_ = x + 0.5 * h * k2_;
      Ss_ = S_ + 0.5 * h * dk2_;
      stage(t + 0.5 * h, xs_, Ss_, k3_, dk3_);
      xs_ = x + h * k3_;
      Ss_ = S_ + h * dk3_;
      stage(t + h, xs_, Ss_, k4_, dk4_);
      x += (h / 6.0) * (k1_ + 2.0 * k2_ + 2.0 * k3_ + k4_);
      S_ += (h / 6.0) * (dk1_ + 2.0 * dk2_ + 2.0 * dk3_ + dk4_);
      checkResult(t, x);
      if (!S_.allFinite()) {
        std::ostringstream os;
        os << "RK4 integrator: sensitivities became non-finite in the step from t = " << t
           << " (the ODE system returned non-finite Jacobians)";
        throw Error(os.str());
      }
    }
  }
  S_x = S_.leftCols(nx_);
  S_p = S_.rightCols(np_);
}

IntegratorFactory rk4Integrator(Rk4Settings settings) {
  settings.validate();
  return [settings](OdeSystem& system) -> std::unique_ptr<Integrator> {
    return std::make_unique<Rk4Integrator>(system, settings);
  };
}

}  // namespace octane
