#include "octane/solvers/qp/ltv_qp.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "octane/core/error.hpp"

namespace octane::solvers {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string where(int stage, const char* field) {
  return stage < 0 ? std::string("LtvQp terminal ") + field
                   : "LtvQp stage " + std::to_string(stage) + " " + field;
}

// Checks run on every solve: only the failure path formats a message (no allocation otherwise).
template <typename Derived>
void checkMatrix(const Eigen::MatrixBase<Derived>& m, Eigen::Index rows, Eigen::Index cols,
                 int stage, const char* field, bool may_be_infinite) {
  if (m.rows() != rows || m.cols() != cols) {
    throw Error(where(stage, field) + ": expected " + std::to_string(rows) + "x" +
                std::to_string(cols) + ", got " + std::to_string(m.rows()) + "x" +
                std::to_string(m.cols()));
  }
  // All finite exactly when the sum of the entries times zero is zero (an infinity or a NaN
  // makes it NaN): one vectorised reduction, where allFinite() tests entry by entry.
  const bool bad = may_be_infinite ? m.hasNaN() : !((m.array() * 0.0).sum() == 0.0);
  if (bad) {
    for (Eigen::Index j = 0; j < m.cols(); ++j) {
      for (Eigen::Index i = 0; i < m.rows(); ++i) {
        const double value = m(i, j);
        if (std::isnan(value) || (!may_be_infinite && !std::isfinite(value))) {
          throw Error(where(stage, field) + ": entry (" + std::to_string(i) + "," +
                      std::to_string(j) + ") is " + formatNumber(value) + ", expected " +
                      (may_be_infinite ? "a number or +-inf" : "a finite number"));
        }
      }
    }
  }
}

void checkVector(const Vector& v, Eigen::Index n, int stage, const char* field,
                 bool may_be_infinite) {
  if (v.size() != n) {
    throw Error(where(stage, field) + ": expected size " + std::to_string(n) + ", got " +
                std::to_string(v.size()));
  }
  checkMatrix(v, n, 1, stage, field, may_be_infinite);
}

}  // namespace

void LtvQpDimensions::validate() const {
  auto require = [](bool ok, const char* field, const char* expected, int value) {
    if (!ok) {
      throw Error(std::string("LtvQpDimensions ") + field + ": expected " + expected + ", got " +
                  std::to_string(value));
    }
  };
  require(N >= 1, "N", ">= 1", N);
  require(nx >= 1, "nx", ">= 1", nx);
  require(nu >= 1, "nu", ">= 1", nu);
  require(nz >= 0, "nz", ">= 0", nz);
  require(ng >= 0, "ng", ">= 0", ng);
  require(ne >= 0 && ne <= nu, "ne", "0 <= ne <= nu (F of full row rank)", ne);
  require(ng_terminal >= 0, "ng_terminal", ">= 0", ng_terminal);
}

LtvQp::LtvQp(const LtvQpDimensions& dims) : dims_(dims) {
  dims_.validate();
  const int nx = dims.nx, nu = dims.nu, nz = dims.nz, ng = dims.ng, ne = dims.ne;
  const int nxb = dims.state_bounds ? nx : 0;
  stages_.resize(static_cast<std::size_t>(dims.N));
  for (LtvQpStage& s : stages_) {
    s.A = Matrix::Zero(nx, nx);
    s.B = Matrix::Zero(nx, nu);
    s.c = Vector::Zero(nx);
    s.Q = Matrix::Zero(nx, nx);
    s.S = Matrix::Zero(nu, nx);
    s.R = Matrix::Zero(nu, nu);
    s.q = Vector::Zero(nx);
    s.r = Vector::Zero(nu);
    s.Cz = Matrix::Zero(nz, nx);
    s.Dz = Matrix::Zero(nz, nu);
    s.ez = Vector::Zero(nz);
    s.z_ref = Vector::Zero(nz);
    s.W = Matrix::Zero(nz, nz);
    s.u_lb = Vector::Constant(nu, -kInf);
    s.u_ub = Vector::Constant(nu, kInf);
    s.x_lb = Vector::Constant(nxb, -kInf);
    s.x_ub = Vector::Constant(nxb, kInf);
    s.G = Matrix::Zero(ng, nx);
    s.H = Matrix::Zero(ng, nu);
    s.d_lo = Vector::Constant(ng, -kInf);
    s.d_hi = Vector::Constant(ng, kInf);
    s.E = Matrix::Zero(ne, nx);
    s.F = Matrix::Zero(ne, nu);
    s.f = Vector::Zero(ne);
  }
  terminal_.Q = Matrix::Zero(nx, nx);
  terminal_.q = Vector::Zero(nx);
  terminal_.x_lb = Vector::Constant(nxb, -kInf);
  terminal_.x_ub = Vector::Constant(nxb, kInf);
  terminal_.G = Matrix::Zero(dims.ng_terminal, nx);
  terminal_.d_lo = Vector::Constant(dims.ng_terminal, -kInf);
  terminal_.d_hi = Vector::Constant(dims.ng_terminal, kInf);
  x0_ = Vector::Zero(nx);
}

LtvQpStage& LtvQp::stage(int k) {
  if (k < 0 || k >= dims_.N) {
    throw Error("LtvQp::stage: index " + std::to_string(k) + " outside 0.." +
                std::to_string(dims_.N - 1));
  }
  return stages_[static_cast<std::size_t>(k)];
}

const LtvQpStage& LtvQp::stage(int k) const { return const_cast<LtvQp*>(this)->stage(k); }

void LtvQp::setDynamics(const MatrixCRef& A, const MatrixCRef& B, const VectorCRef& c) {
  for (LtvQpStage& s : stages_) {
    s.A = A;
    s.B = B;
    s.c = c;
  }
}

void LtvQp::setStageCost(const MatrixCRef& Q, const MatrixCRef& S, const MatrixCRef& R) {
  for (LtvQpStage& s : stages_) {
    s.Q = Q;
    s.S = S;
    s.R = R;
  }
}

void LtvQp::setInputBounds(const VectorCRef& u_lb, const VectorCRef& u_ub) {
  for (LtvQpStage& s : stages_) {
    s.u_lb = u_lb;
    s.u_ub = u_ub;
  }
}

void LtvQp::validate() const {
  const int nx = dims_.nx, nu = dims_.nu, nz = dims_.nz, ng = dims_.ng, ne = dims_.ne;
  const int nxb = dims_.state_bounds ? nx : 0;
  checkVector(x0_, nx, 0, "x0", false);
  for (int k = 0; k < dims_.N; ++k) {
    const LtvQpStage& s = stages_[static_cast<std::size_t>(k)];
    checkMatrix(s.A, nx, nx, k, "A", false);
    checkMatrix(s.B, nx, nu, k, "B", false);
    checkVector(s.c, nx, k, "c", false);
    checkMatrix(s.Q, nx, nx, k, "Q", false);
    checkMatrix(s.S, nu, nx, k, "S", false);
    checkMatrix(s.R, nu, nu, k, "R", false);
    checkVector(s.q, nx, k, "q", false);
    checkVector(s.r, nu, k, "r", false);
    checkMatrix(s.Cz, nz, nx, k, "Cz", false);
    checkMatrix(s.Dz, nz, nu, k, "Dz", false);
    checkVector(s.ez, nz, k, "ez", false);
    checkVector(s.z_ref, nz, k, "z_ref", false);
    checkMatrix(s.W, nz, nz, k, "W", false);
    checkVector(s.u_lb, nu, k, "u_lb", true);
    checkVector(s.u_ub, nu, k, "u_ub", true);
    checkVector(s.x_lb, nxb, k, "x_lb", true);
    checkVector(s.x_ub, nxb, k, "x_ub", true);
    checkMatrix(s.G, ng, nx, k, "G", false);
    checkMatrix(s.H, ng, nu, k, "H", false);
    checkVector(s.d_lo, ng, k, "d_lo", true);
    checkVector(s.d_hi, ng, k, "d_hi", true);
    checkMatrix(s.E, ne, nx, k, "E", false);
    checkMatrix(s.F, ne, nu, k, "F", false);
    checkVector(s.f, ne, k, "f", false);
  }
  checkMatrix(terminal_.Q, nx, nx, -1, "Q", false);
  checkVector(terminal_.q, nx, -1, "q", false);
  checkVector(terminal_.x_lb, nxb, -1, "x_lb", true);
  checkVector(terminal_.x_ub, nxb, -1, "x_ub", true);
  checkMatrix(terminal_.G, dims_.ng_terminal, nx, -1, "G", false);
  checkVector(terminal_.d_lo, dims_.ng_terminal, -1, "d_lo", true);
  checkVector(terminal_.d_hi, dims_.ng_terminal, -1, "d_hi", true);
}

std::size_t LtvQp::writeRowName(const QpRowId& row, char* out, std::size_t size) const noexcept {
  if (out == nullptr || size == 0) return 0;
  // snprintf with %s, %d and %.*s only: no allocation (the control loop's failure path uses it).
  auto named = [](const std::vector<std::string>& names, int index) -> const char* {
    return index >= 0 && static_cast<std::size_t>(index) < names.size() &&
                   !names[static_cast<std::size_t>(index)].empty()
               ? names[static_cast<std::size_t>(index)].c_str()
               : nullptr;
  };
  const char* kind = "";
  const char* name = nullptr;
  switch (row.kind) {
    case QpRowId::Kind::InputBound:
      kind = "input";
      name = named(input_names, row.index);
      break;
    case QpRowId::Kind::StateBound:
      kind = "state";
      name = named(state_names, row.index);
      break;
    case QpRowId::Kind::General:
      kind = "row";
      name = named(row.stage >= dims_.N ? terminal_row_names : row_names, row.index);
      break;
    case QpRowId::Kind::Equality:
      kind = "equality";
      name = named(equality_names, row.index);
      break;
    case QpRowId::Kind::Dynamics:
      kind = "dynamics of state";
      name = named(state_names, row.index);
      break;
    case QpRowId::Kind::None: {
      const int n = std::snprintf(out, size, "no row");
      return n < 0 ? 0 : std::min(static_cast<std::size_t>(n), size - 1);
    }
  }
  const bool two_sided = row.kind == QpRowId::Kind::InputBound ||
                         row.kind == QpRowId::Kind::StateBound ||
                         row.kind == QpRowId::Kind::General;
  const char* side = !two_sided ? "" : (row.upper ? " upper bound" : " lower bound");
  const char* at = row.stage >= dims_.N ? "terminal stage" : "stage";
  const int n =
      name != nullptr
          ? std::snprintf(out, size, "%s '%s'%s, %s %d", kind, name, side, at, row.stage)
          : std::snprintf(out, size, "%s %d%s, %s %d", kind, row.index, side, at, row.stage);
  return n < 0 ? 0 : std::min(static_cast<std::size_t>(n), size - 1);
}

std::string LtvQp::rowName(const QpRowId& row) const {
  char buffer[512];
  const std::size_t n = writeRowName(row, buffer, sizeof buffer);
  return std::string(buffer, n);
}

QpViolation LtvQp::worstViolation(const Matrix& x, const Matrix& u) const {
  const int N = dims_.N;
  if (x.rows() != dims_.nx || x.cols() != N + 1 || u.rows() != dims_.nu || u.cols() != N) {
    throw Error("LtvQp::worstViolation: expected x " + std::to_string(dims_.nx) + "x" +
                std::to_string(N + 1) + " and u " + std::to_string(dims_.nu) + "x" +
                std::to_string(N) + ", got " + std::to_string(x.rows()) + "x" +
                std::to_string(x.cols()) + " and " + std::to_string(u.rows()) + "x" +
                std::to_string(u.cols()));
  }
  QpViolation worst;
  auto consider = [&worst](double amount, QpRowId::Kind kind, int stage, int index, bool upper) {
    if (amount > worst.amount) worst = {{kind, stage, index, upper}, amount};
  };
  // Two-sided rows: value v against [lo, hi].
  auto sides = [&consider](double v, double lo, double hi, QpRowId::Kind kind, int stage,
                           int index) {
    consider(lo - v, kind, stage, index, false);
    consider(v - hi, kind, stage, index, true);
  };
  for (int i = 0; i < dims_.nx; ++i) {
    consider(std::abs(x(i, 0) - x0_[i]), QpRowId::Kind::Dynamics, 0, i, false);
  }
  for (int k = 0; k < N; ++k) {
    const LtvQpStage& s = stages_[static_cast<std::size_t>(k)];
    for (int i = 0; i < dims_.nx; ++i) {
      const double next = s.A.row(i).dot(x.col(k)) + s.B.row(i).dot(u.col(k)) + s.c[i];
      consider(std::abs(x(i, k + 1) - next), QpRowId::Kind::Dynamics, k + 1, i, false);
    }
    for (int i = 0; i < dims_.ne; ++i) {
      const double v = s.E.row(i).dot(x.col(k)) + s.F.row(i).dot(u.col(k)) - s.f[i];
      consider(std::abs(v), QpRowId::Kind::Equality, k, i, false);
    }
    for (int i = 0; i < dims_.nu; ++i) {
      sides(u(i, k), s.u_lb[i], s.u_ub[i], QpRowId::Kind::InputBound, k, i);
    }
    if (dims_.state_bounds && k > 0) {
      for (int i = 0; i < dims_.nx; ++i) {
        sides(x(i, k), s.x_lb[i], s.x_ub[i], QpRowId::Kind::StateBound, k, i);
      }
    }
    for (int i = 0; i < dims_.ng; ++i) {
      const double v = s.G.row(i).dot(x.col(k)) + s.H.row(i).dot(u.col(k));
      sides(v, s.d_lo[i], s.d_hi[i], QpRowId::Kind::General, k, i);
    }
  }
  if (dims_.state_bounds) {
    for (int i = 0; i < dims_.nx; ++i) {
      sides(x(i, N), terminal_.x_lb[i], terminal_.x_ub[i], QpRowId::Kind::StateBound, N, i);
    }
  }
  for (int i = 0; i < dims_.ng_terminal; ++i) {
    sides(terminal_.G.row(i).dot(x.col(N)), terminal_.d_lo[i], terminal_.d_hi[i],
          QpRowId::Kind::General, N, i);
  }
  return worst;
}

}  // namespace octane::solvers
