#include "octane/core/cost.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <string>
#include <utility>

#include "octane/core/error.hpp"

namespace octane {

namespace {

void requireSymmetricPsd(const std::string& what, const MatrixCRef& W) {
  requireFinite(what, W);
  if (!W.isApprox(W.transpose(), 1e-12) && !(W - W.transpose()).isZero(1e-12)) {
    throw Error(what + ": expected a symmetric matrix");
  }
  Eigen::SelfAdjointEigenSolver<Matrix> eig(W, Eigen::EigenvaluesOnly);
  const double scale = std::max(1.0, W.cwiseAbs().maxCoeff());
  if (eig.eigenvalues().minCoeff() < -1e-12 * scale) {
    throw Error(what + ": expected a positive semi-definite matrix (smallest eigenvalue " +
                formatNumber(eig.eigenvalues().minCoeff()) + ")");
  }
}

}  // namespace

CostData::CostData(int nx, int nu)
    : lx(Vector::Zero(nx)),
      lu(Vector::Zero(nu)),
      lxx(Matrix::Zero(nx, nx)),
      luu(Matrix::Zero(nu, nu)),
      lux(Matrix::Zero(nu, nx)) {}

CostTerm::CostTerm(std::string name, int nx, int nu) : name_(std::move(name)), nx_(nx), nu_(nu) {
  if (nx < 1 || nu < 0) {
    throw Error("cost '" + name_ + "': dimensions must satisfy nx >= 1, nu >= 0");
  }
}

std::unique_ptr<CostData> CostTerm::doMakeWorkspace() const {
  return std::make_unique<CostData>(nx_, nu_);
}

namespace {
void checkCostArguments(const CostTerm& c, const VectorCRef& x, const VectorCRef& u,
                        const VectorCRef& x_ref, const VectorCRef& u_ref, const CostData& d) {
  if (x.size() != c.nx()) requireSize("cost '" + c.name() + "' state x", x.size(), c.nx());
  if (u.size() != c.nu()) requireSize("cost '" + c.name() + "' input u", u.size(), c.nu());
  if (x_ref.size() != c.nx())
    requireSize("cost '" + c.name() + "' state reference", x_ref.size(), c.nx());
  if (u_ref.size() != c.nu())
    requireSize("cost '" + c.name() + "' input reference", u_ref.size(), c.nu());
  if (d.lx.size() != c.nx() || d.lu.size() != c.nu()) {
    throw Error("cost '" + c.name() + "': workspace was not made by a term of these dimensions");
  }
  // Finiteness last: cheap on the good path, and the message is built only on failure.
  if (!x.allFinite()) requireFinite("cost '" + c.name() + "' state x", x);
  if (!u.allFinite()) requireFinite("cost '" + c.name() + "' input u", u);
  if (!x_ref.allFinite()) requireFinite("cost '" + c.name() + "' state reference", x_ref);
  if (!u_ref.allFinite()) requireFinite("cost '" + c.name() + "' input reference", u_ref);
}
}  // namespace

void CostTerm::calc(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
                    const VectorCRef& u_ref, CostData& d) const {
  checkCostArguments(*this, x, u, x_ref, u_ref, d);
  doCalc(x, u, x_ref, u_ref, d);
}

void CostTerm::calcDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
                        const VectorCRef& u_ref, CostData& d) const {
  checkCostArguments(*this, x, u, x_ref, u_ref, d);
  doCalcDiff(x, u, x_ref, u_ref, d);
}

void CostTerm::calcGradient(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
                            const VectorCRef& u_ref, CostData& d) const {
  checkCostArguments(*this, x, u, x_ref, u_ref, d);
  doCalcGradient(x, u, x_ref, u_ref, d);
}

void CostTerm::doCalcGradient(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
                              const VectorCRef& u_ref, CostData& d) const {
  doCalcDiff(x, u, x_ref, u_ref, d);
}

// Quadratic terms keep their residual in the workspace so evaluation does not allocate.
namespace {
struct QuadraticData final : CostData {
  QuadraticData(int nx, int nu, int nr)
      : CostData(nx, nu), r(Vector::Zero(nr)), Wr(Vector::Zero(nr)) {}
  Vector r;
  Vector Wr;
};
}  // namespace

QuadraticStateCost::QuadraticStateCost(std::string name, const MatrixCRef& Q, int nu)
    : CostTerm(std::move(name), static_cast<int>(Q.rows()), nu), Q_(Q) {
  requireShape("cost '" + this->name() + "' weight Q", Q, Q.rows(), Q.rows());
  requireSymmetricPsd("cost '" + this->name() + "' weight Q", Q);
}

std::unique_ptr<CostData> QuadraticStateCost::doMakeWorkspace() const {
  return std::make_unique<QuadraticData>(nx(), nu(), nx());
}

void QuadraticStateCost::doCalc(const VectorCRef& x, const VectorCRef&, const VectorCRef& x_ref,
                                const VectorCRef&, CostData& d) const {
  auto& q = static_cast<QuadraticData&>(d);
  q.r.noalias() = x - x_ref;
  q.Wr.noalias() = Q_ * q.r;
  d.value = 0.5 * q.r.dot(q.Wr);
}

void QuadraticStateCost::doCalcDiff(const VectorCRef& x, const VectorCRef& u,
                                    const VectorCRef& x_ref, const VectorCRef& u_ref,
                                    CostData& d) const {
  doCalc(x, u, x_ref, u_ref, d);
  auto& q = static_cast<QuadraticData&>(d);
  d.lx = q.Wr;
  d.lxx = Q_;
  d.lu.setZero();
  d.luu.setZero();
  d.lux.setZero();
}

void QuadraticStateCost::doCalcGradient(const VectorCRef& x, const VectorCRef& u,
                                        const VectorCRef& x_ref, const VectorCRef& u_ref,
                                        CostData& d) const {
  doCalc(x, u, x_ref, u_ref, d);
  d.lx = static_cast<QuadraticData&>(d).Wr;
  d.lu.setZero();
}

QuadraticInputCost::QuadraticInputCost(std::string name, int nx, const MatrixCRef& R)
    : CostTerm(std::move(name), nx, static_cast<int>(R.rows())), R_(R) {
  requireShape("cost '" + this->name() + "' weight R", R, R.rows(), R.rows());
  requireSymmetricPsd("cost '" + this->name() + "' weight R", R);
}

std::unique_ptr<CostData> QuadraticInputCost::doMakeWorkspace() const {
  return std::make_unique<QuadraticData>(nx(), nu(), nu());
}

void QuadraticInputCost::doCalc(const VectorCRef&, const VectorCRef& u, const VectorCRef&,
                                const VectorCRef& u_ref, CostData& d) const {
  auto& q = static_cast<QuadraticData&>(d);
  q.r.noalias() = u - u_ref;
  q.Wr.noalias() = R_ * q.r;
  d.value = 0.5 * q.r.dot(q.Wr);
}

void QuadraticInputCost::doCalcDiff(const VectorCRef& x, const VectorCRef& u,
                                    const VectorCRef& x_ref, const VectorCRef& u_ref,
                                    CostData& d) const {
  doCalc(x, u, x_ref, u_ref, d);
  auto& q = static_cast<QuadraticData&>(d);
  d.lu = q.Wr;
  d.luu = R_;
  d.lx.setZero();
  d.lxx.setZero();
  d.lux.setZero();
}

void QuadraticInputCost::doCalcGradient(const VectorCRef& x, const VectorCRef& u,
                                        const VectorCRef& x_ref, const VectorCRef& u_ref,
                                        CostData& d) const {
  doCalc(x, u, x_ref, u_ref, d);
  d.lu = static_cast<QuadraticData&>(d).Wr;
  d.lx.setZero();
}

namespace {
struct CostSumData final : CostData {
  CostSumData(int nx, int nu) : CostData(nx, nu) {}
  std::vector<std::unique_ptr<CostData>> parts;
};
}  // namespace

CostSum::CostSum(std::string name, int nx, int nu) : CostTerm(std::move(name), nx, nu) {}

void CostSum::add(std::unique_ptr<CostTerm> term, double weight) {
  if (!term) throw Error("cost '" + name() + "': cannot add an empty term");
  if (term->nx() != nx() || term->nu() != nu()) {
    throw Error("cost '" + name() + "': term '" + term->name() +
                "' has nx=" + std::to_string(term->nx()) + ", nu=" + std::to_string(term->nu()) +
                " but the sum has nx=" + std::to_string(nx()) + ", nu=" + std::to_string(nu()));
  }
  if (!std::isfinite(weight) || weight < 0.0) {
    throw Error("cost '" + name() + "': term '" + term->name() +
                "' weight must be finite and non-negative, got " + formatNumber(weight));
  }
  terms_.push_back({std::move(term), weight});
}

bool CostSum::isQuadratic() const {
  for (const auto& e : terms_) {
    if (!e.term->isQuadratic()) return false;
  }
  return true;
}

bool CostSum::exactHessian() const {
  for (const auto& e : terms_) {
    if (!e.term->exactHessian()) return false;
  }
  return true;
}

bool CostSum::dependsOnInput() const {
  for (const auto& e : terms_) {
    if (e.term->dependsOnInput()) return true;
  }
  return false;
}

std::unique_ptr<CostData> CostSum::doMakeWorkspace() const {
  auto d = std::make_unique<CostSumData>(nx(), nu());
  d->parts.reserve(terms_.size());
  for (const auto& e : terms_) d->parts.push_back(e.term->makeWorkspace());
  return d;
}

void CostSum::doCalc(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
                     const VectorCRef& u_ref, CostData& d) const {
  auto& s = static_cast<CostSumData&>(d);
  if (s.parts.size() != terms_.size()) {
    throw Error("cost '" + name() + "': workspace was made before the last term was added");
  }
  d.value = 0.0;
  for (std::size_t i = 0; i < terms_.size(); ++i) {
    terms_[i].term->calc(x, u, x_ref, u_ref, *s.parts[i]);
    d.value += terms_[i].weight * s.parts[i]->value;
  }
}

void CostSum::doCalcDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
                         const VectorCRef& u_ref, CostData& d) const {
  auto& s = static_cast<CostSumData&>(d);
  if (s.parts.size() != terms_.size()) {
    throw Error("cost '" + name() + "': workspace was made before the last term was added");
  }
  d.value = 0.0;
  d.lx.setZero();
  d.lu.setZero();
  d.lxx.setZero();
  d.luu.setZero();
  d.lux.setZero();
  for (std::size_t i = 0; i < terms_.size(); ++i) {
    const double w = terms_[i].weight;
    CostData& p = *s.parts[i];
    terms_[i].term->calcDiff(x, u, x_ref, u_ref, p);
    d.value += w * p.value;
    d.lx += w * p.lx;
    d.lu += w * p.lu;
    d.lxx += w * p.lxx;
    d.luu += w * p.luu;
    d.lux += w * p.lux;
  }
}

ResidualCostData::ResidualCostData(int nx, int nu, int nr)
    : CostData(nx, nu),
      r(Vector::Zero(nr)),
      r_x(Matrix::Zero(nr, nx)),
      r_u(Matrix::Zero(nr, nu)),
      Wr(Vector::Zero(nr)),
      W_rx(Matrix::Zero(nr, nx)),
      W_ru(Matrix::Zero(nr, nu)) {}

ResidualCost::ResidualCost(std::string name, int nx, int nu, const MatrixCRef& W)
    : CostTerm(std::move(name), nx, nu), W_(W) {
  if (W.rows() < 1) throw Error("cost '" + this->name() + "' weight W: expected at least one row");
  requireShape("cost '" + this->name() + "' weight W", W, W.rows(), W.rows());
  requireSymmetricPsd("cost '" + this->name() + "' weight W", W);
}

std::unique_ptr<CostData> ResidualCost::doMakeWorkspace() const {
  return std::make_unique<ResidualCostData>(nx(), nu(), nr());
}

ResidualCostData& ResidualCost::data(CostData& d) const {
  auto* r = dynamic_cast<ResidualCostData*>(&d);
  if (r == nullptr || r->r.size() != nr() || r->r_x.cols() != nx() || r->r_u.cols() != nu()) {
    throw Error("cost '" + name() + "': workspace was not made by this residual term");
  }
  return *r;
}

void ResidualCost::residual(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
                            const VectorCRef& u_ref, ResidualCostData& d) const {
  checkCostArguments(*this, x, u, x_ref, u_ref, d);
  doResidual(x, u, x_ref, u_ref, data(d));
}

void ResidualCost::residualDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
                                const VectorCRef& u_ref, ResidualCostData& d) const {
  checkCostArguments(*this, x, u, x_ref, u_ref, d);
  doResidualDiff(x, u, x_ref, u_ref, data(d));
}

void ResidualCost::doCalc(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
                          const VectorCRef& u_ref, CostData& d) const {
  ResidualCostData& w = data(d);
  doResidual(x, u, x_ref, u_ref, w);
  w.Wr.noalias() = W_ * w.r;
  d.value = 0.5 * w.r.dot(w.Wr);
}

void ResidualCost::doCalcDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
                              const VectorCRef& u_ref, CostData& d) const {
  ResidualCostData& w = data(d);
  doResidualDiff(x, u, x_ref, u_ref, w);
  w.Wr.noalias() = W_ * w.r;
  d.value = 0.5 * w.r.dot(w.Wr);
  d.lx.noalias() = w.r_x.transpose() * w.Wr;
  d.lu.noalias() = w.r_u.transpose() * w.Wr;
  // Gauss-Newton: the second derivatives of r (weighted by W r) are left out.
  w.W_rx.noalias() = W_ * w.r_x;
  w.W_ru.noalias() = W_ * w.r_u;
  d.lxx.noalias() = w.r_x.transpose() * w.W_rx;
  d.luu.noalias() = w.r_u.transpose() * w.W_ru;
  d.lux.noalias() = w.r_u.transpose() * w.W_rx;
}

}  // namespace octane
