#pragma once
/// @file
/// Quasi-LPV realisations: a model written, per sample of length dt, as
///
///   x_{k+1} = A(rho) x_k + B(rho) u_k + c(rho),      z_k = C(rho) x_k + D(rho) u_k + z0(rho),
///
/// with scheduling variables rho = rho(x, u) taken at a scheduling point of a trajectory and held
/// over the sample. The qLPV-NMPC (octane/formulations/qlpv_mpc/qlpv_mpc.hpp) builds one LTV QP
/// stage per sample from discretise() and iterates on the scheduling trajectory.
///
/// The outputs z are optional (nz() may be 0). When a realisation has them, they realise the
/// residuals of the problem's ResidualCost stage terms, stacked in the order the terms were added
/// (for a closed-chain system, say: the contact wrenches of its effort cost).
///
/// Two kinds exist:
/// - a model's exact realisation (supplied with the model, in models/), where
///   A(rho) x + B(rho) u + c(rho) equals the model at x = rho's state for every u;
/// - LinearisedQlpv below, the default for any model with calcDiff: rho = (x, u) and the stage is
///   the first-order expansion of the integrator's discrete map about rho, exact at rho. With it
///   the qLPV-NMPC is an LTV-MPC whose converged scheduling iteration is a Newton-type (SQP,
///   Gauss-Newton on the costs) solution of the discrete nonlinear problem.
///
/// Public entry points are non-virtual (size and finiteness checks, then the protected virtual
/// implementation); data comes from makeData() and evaluation into it never allocates.

#include <memory>
#include <string>

#include "octane/core/dynamics.hpp"
#include "octane/core/integrator.hpp"
#include "octane/core/types.hpp"

namespace octane {

/// Workspace of a realisation; realisations extend it with their own scratch memory.
struct QlpvData {
  virtual ~QlpvData() = default;
  QlpvData() = default;
  QlpvData(const QlpvData&) = delete;
  QlpvData& operator=(const QlpvData&) = delete;
};

class QlpvRealisation {
 public:
  virtual ~QlpvRealisation() = default;
  QlpvRealisation(const QlpvRealisation&) = delete;
  QlpvRealisation& operator=(const QlpvRealisation&) = delete;

  const std::string& name() const noexcept { return name_; }
  int nx() const noexcept { return nx_; }
  int nu() const noexcept { return nu_; }
  int nz() const noexcept { return nz_; }
  int nrho() const noexcept { return nrho_; }
  /// Whether rho depends on u (then a scheduling iteration must also watch the inputs converge).
  virtual bool schedulesOnInput() const = 0;

  std::unique_ptr<QlpvData> makeData() const { return doMakeData(); }

  /// rho = rho(x, u) at a scheduling point (x: nx, u: nu, rho: nrho).
  void scheduling(const VectorCRef& x, const VectorCRef& u, VectorRef rho) const;
  /// The discrete stage over dt at rho: A (nx x nx), B (nx x nu), c (nx), C (nz x nx),
  /// D (nz x nu), z0 (nz). Throws octane::Error for wrong sizes, a non-finite rho or dt not
  /// positive and finite.
  void discretise(const VectorCRef& rho, double dt, QlpvData& data, MatrixRef A, MatrixRef B,
                  VectorRef c, MatrixRef C, MatrixRef D, VectorRef z0) const;

 protected:
  QlpvRealisation(std::string name, int nx, int nu, int nz, int nrho);
  virtual std::unique_ptr<QlpvData> doMakeData() const = 0;
  virtual void doScheduling(const VectorCRef& x, const VectorCRef& u, VectorRef rho) const = 0;
  virtual void doDiscretise(const VectorCRef& rho, double dt, QlpvData& data, MatrixRef A,
                            MatrixRef B, VectorRef c, MatrixRef C, MatrixRef D,
                            VectorRef z0) const = 0;

 private:
  std::string name_;
  int nx_;
  int nu_;
  int nz_;
  int nrho_;
};

/// The default realisation of any continuous model: rho = (x_s, u_s) and, with Phi the
/// integrator's map over dt with u held,
///
///   A = dPhi/dx (x_s, u_s),  B = dPhi/du (x_s, u_s),  c = Phi(x_s, u_s) - A x_s - B u_s,
///
/// so A x_s + B u_s + c = Phi(x_s, u_s) exactly. No outputs (nz = 0). The integrator comes from a
/// factory (default: RK4 with one step per sample, the same discrete map as multiple shooting's
/// default), so the QP and a multiple-shooting NLP can describe the same discrete problem. The
/// model's default parameters are used. Borrows model.
class LinearisedQlpv final : public QlpvRealisation {
 public:
  explicit LinearisedQlpv(const ContinuousDynamics& model, IntegratorFactory integrator = {});
  bool schedulesOnInput() const override { return true; }
  const ContinuousDynamics& model() const noexcept { return *model_; }

 protected:
  std::unique_ptr<QlpvData> doMakeData() const override;
  void doScheduling(const VectorCRef& x, const VectorCRef& u, VectorRef rho) const override;
  void doDiscretise(const VectorCRef& rho, double dt, QlpvData& data, MatrixRef A, MatrixRef B,
                    VectorRef c, MatrixRef C, MatrixRef D, VectorRef z0) const override;

 private:
  const ContinuousDynamics* model_;
  IntegratorFactory integrator_;
};

}  // namespace octane
