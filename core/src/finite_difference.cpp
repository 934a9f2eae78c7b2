#include "octane/core/finite_difference.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "octane/core/error.hpp"

namespace octane {

void FiniteDifferenceSettings::validate() const {
  requirePositive("finite-difference settings: relative_step", relative_step);
  requirePositive("finite-difference settings: tolerance", tolerance);
}

namespace {

/// Central-difference Jacobian of a vector function of z, column by column.
template <class Fn>
Matrix centralDifference(const VectorCRef& z0, Eigen::Index rows, double rel_step, Fn&& fn) {
  Matrix J(rows, z0.size());
  Vector z = z0;
  Vector fp(rows);
  Vector fm(rows);
  for (Eigen::Index i = 0; i < z0.size(); ++i) {
    const double h = rel_step * std::max(1.0, std::abs(z0[i]));
    z[i] = z0[i] + h;
    fn(z, fp);
    z[i] = z0[i] - h;
    fn(z, fm);
    z[i] = z0[i];
    J.col(i) = (fp - fm) / (2.0 * h);
  }
  return J;
}

void compare(const std::string& label, const MatrixCRef& analytic, const MatrixCRef& numeric,
             double tol, DerivativeCheck& result) {
  if (analytic.rows() != numeric.rows() || analytic.cols() != numeric.cols()) {
    result.passed = false;
    result.worst = label + ": shape " + std::to_string(analytic.rows()) + "x" +
                   std::to_string(analytic.cols()) + " expected " + std::to_string(numeric.rows()) +
                   "x" + std::to_string(numeric.cols());
    result.max_error = INFINITY;
    return;
  }
  for (Eigen::Index j = 0; j < analytic.cols(); ++j) {
    for (Eigen::Index i = 0; i < analytic.rows(); ++i) {
      const double a = analytic(i, j);
      const double n = numeric(i, j);
      const double err = std::isfinite(a) ? std::abs(a - n) / std::max(1.0, std::abs(n)) : INFINITY;
      if (err > result.max_error || !std::isfinite(err)) {
        result.max_error = err;
        std::ostringstream os;
        os.precision(10);
        os << label << "(" << i << "," << j << "): analytic " << a << ", numeric " << n;
        result.worst = os.str();
      }
    }
  }
  if (!(result.max_error <= tol)) result.passed = false;
}

template <class Model>
DerivativeCheck checkModel(const Model& model, const VectorCRef& x, const VectorCRef& u,
                           const VectorCRef& p, const FiniteDifferenceSettings& s) {
  s.validate();
  auto d = model.makeWorkspace();
  model.calcDiff(x, u, p, *d);
  DerivativeCheck result;
  auto probe = model.makeWorkspace();
  const Eigen::Index nx = model.nx();
  compare("fx", d->fx,
          centralDifference(x, nx, s.relative_step,
                            [&](const Vector& z, Vector& out) {
                              model.calc(z, u, p, *probe);
                              out = probe->f;
                            }),
          s.tolerance, result);
  if (model.nu() > 0) {
    compare("fu", d->fu,
            centralDifference(u, nx, s.relative_step,
                              [&](const Vector& z, Vector& out) {
                                model.calc(x, z, p, *probe);
                                out = probe->f;
                              }),
            s.tolerance, result);
  }
  if (model.np() > 0) {
    compare("fp", d->fp,
            centralDifference(p, nx, s.relative_step,
                              [&](const Vector& z, Vector& out) {
                                model.calc(x, u, z, *probe);
                                out = probe->f;
                              }),
            s.tolerance, result);
  }
  // calcDiff must report the same value as calc.
  model.calc(x, u, p, *probe);
  compare("f (calc vs calcDiff)", d->f, probe->f, s.tolerance, result);
  return result;
}

}  // namespace

DerivativeCheck checkDerivatives(const ContinuousDynamics& model, const VectorCRef& x,
                                 const VectorCRef& u, const VectorCRef& p,
                                 const FiniteDifferenceSettings& settings) {
  return checkModel(model, x, u, p, settings);
}

DerivativeCheck checkDerivatives(const DiscreteDynamics& model, const VectorCRef& x,
                                 const VectorCRef& u, const VectorCRef& p,
                                 const FiniteDifferenceSettings& settings) {
  return checkModel(model, x, u, p, settings);
}

DerivativeCheck checkDerivatives(const CostTerm& cost, const VectorCRef& x, const VectorCRef& u,
                                 const VectorCRef& x_ref, const VectorCRef& u_ref,
                                 const FiniteDifferenceSettings& s) {
  s.validate();
  auto d = cost.makeWorkspace();
  cost.calcDiff(x, u, x_ref, u_ref, *d);
  auto probe = cost.makeWorkspace();
  DerivativeCheck result;
  auto value_x = [&](const Vector& z, Vector& out) {
    cost.calc(z, u, x_ref, u_ref, *probe);
    out.resize(1);
    out[0] = probe->value;
  };
  auto value_u = [&](const Vector& z, Vector& out) {
    cost.calc(x, z, x_ref, u_ref, *probe);
    out.resize(1);
    out[0] = probe->value;
  };
  // calc() and calcDiff() agree on the value (d holds calcDiff's at (x, u)).
  auto compareValue = [&] {
    cost.calc(x, u, x_ref, u_ref, *probe);
    Vector v1(1), v2(1);
    v1[0] = d->value;
    v2[0] = probe->value;
    compare("value (calc vs calcDiff)", v1, v2, s.tolerance, result);
  };
  compare("lx", d->lx.transpose(), centralDifference(x, 1, s.relative_step, value_x), s.tolerance,
          result);
  if (cost.nu() > 0) {
    compare("lu", d->lu.transpose(), centralDifference(u, 1, s.relative_step, value_u), s.tolerance,
            result);
  }
  if (!cost.exactHessian()) {
    // A documented approximation (Gauss-Newton): check it against its own definition, not
    // against differences of the gradient.
    if (const auto* residual = dynamic_cast<const ResidualCost*>(&cost)) {
      auto& rd = static_cast<ResidualCostData&>(*d);
      residual->residualDiff(x, u, x_ref, u_ref, rd);
      auto& rp = static_cast<ResidualCostData&>(*probe);
      compare("r_x", rd.r_x,
              centralDifference(x, residual->nr(), s.relative_step,
                                [&](const Vector& z, Vector& out) {
                                  residual->residual(z, u, x_ref, u_ref, rp);
                                  out = rp.r;
                                }),
              s.tolerance, result);
      if (cost.nu() > 0) {
        compare("r_u", rd.r_u,
                centralDifference(u, residual->nr(), s.relative_step,
                                  [&](const Vector& z, Vector& out) {
                                    residual->residual(x, z, x_ref, u_ref, rp);
                                    out = rp.r;
                                  }),
                s.tolerance, result);
      }
      const Matrix& W = residual->weight();
      cost.calcDiff(x, u, x_ref, u_ref, *d);
      compare("lxx (Gauss-Newton r_x^T W r_x)", d->lxx, rd.r_x.transpose() * W * rd.r_x,
              s.tolerance, result);
      compare("luu (Gauss-Newton r_u^T W r_u)", d->luu, rd.r_u.transpose() * W * rd.r_u,
              s.tolerance, result);
      compare("lux (Gauss-Newton r_u^T W r_x)", d->lux, rd.r_u.transpose() * W * rd.r_x,
              s.tolerance, result);
    }
    compareValue();
    return result;
  }
  // Hessians from differences of the analytic gradient.
  auto grad_x_of_x = [&](const Vector& z, Vector& out) {
    cost.calcDiff(z, u, x_ref, u_ref, *probe);
    out = probe->lx;
  };
  compare("lxx", d->lxx, centralDifference(x, cost.nx(), s.relative_step, grad_x_of_x), s.tolerance,
          result);
  if (cost.nu() > 0) {
    auto grad_u_of_u = [&](const Vector& z, Vector& out) {
      cost.calcDiff(x, z, x_ref, u_ref, *probe);
      out = probe->lu;
    };
    auto grad_u_of_x = [&](const Vector& z, Vector& out) {
      cost.calcDiff(z, u, x_ref, u_ref, *probe);
      out = probe->lu;
    };
    compare("luu", d->luu, centralDifference(u, cost.nu(), s.relative_step, grad_u_of_u),
            s.tolerance, result);
    compare("lux", d->lux, centralDifference(x, cost.nu(), s.relative_step, grad_u_of_x),
            s.tolerance, result);
  }
  compareValue();
  return result;
}

DerivativeCheck checkDerivatives(const ConstraintTerm& c, const VectorCRef& x, const VectorCRef& u,
                                 const FiniteDifferenceSettings& s) {
  s.validate();
  auto d = c.makeWorkspace();
  c.calcDiff(x, u, *d);
  auto probe = c.makeWorkspace();
  DerivativeCheck result;
  compare("gx", d->gx,
          centralDifference(x, c.ng(), s.relative_step,
                            [&](const Vector& z, Vector& out) {
                              c.calc(z, u, *probe);
                              out = probe->g;
                            }),
          s.tolerance, result);
  if (c.nu() > 0) {
    compare("gu", d->gu,
            centralDifference(u, c.ng(), s.relative_step,
                              [&](const Vector& z, Vector& out) {
                                c.calc(x, z, *probe);
                                out = probe->g;
                              }),
            s.tolerance, result);
  }
  c.calc(x, u, *probe);
  compare("g (calc vs calcDiff)", d->g, probe->g, s.tolerance, result);
  return result;
}

Matrix flowDifferences(Integrator& integrator, double t0, double t1, const VectorCRef& x,
                       const VectorCRef& p, double relative_step) {
  const int nx = integrator.nx();
  const int np = integrator.np();
  if (x.size() != nx || p.size() != np) {
    throw Error("flowDifferences: x and p of sizes (" + std::to_string(x.size()) + ", " +
                std::to_string(p.size()) + "), expected (" + std::to_string(nx) + ", " +
                std::to_string(np) + ")");
  }
  if (!(relative_step > 0.0) || !std::isfinite(relative_step)) {
    throw Error("flowDifferences: relative_step must be a finite number > 0");
  }
  Matrix D(nx, nx + np);
  Vector z(nx + np), plus(nx), minus(nx);
  z << x, p;
  for (int j = 0; j < nx + np; ++j) {
    const double h = relative_step * std::max(1.0, std::abs(z(j)));
    Vector zp = z, zm = z;
    zp(j) += h;
    zm(j) -= h;
    plus = zp.head(nx);
    integrator.integrate(t0, t1, plus, zp.tail(np));
    minus = zm.head(nx);
    integrator.integrate(t0, t1, minus, zm.tail(np));
    D.col(j) = (plus - minus) / (2.0 * h);
  }
  return D;
}

double columnRelativeDifference(const MatrixCRef& A, const MatrixCRef& B) {
  if (A.rows() != B.rows() || A.cols() != B.cols()) {
    throw Error("columnRelativeDifference: matrices of different sizes");
  }
  double worst = 0.0;
  for (Eigen::Index j = 0; j < B.cols(); ++j) {
    const double scale = std::max(1.0, B.col(j).cwiseAbs().maxCoeff());
    worst = std::max(worst, (A.col(j) - B.col(j)).cwiseAbs().maxCoeff() / scale);
  }
  return worst;
}

}  // namespace octane
