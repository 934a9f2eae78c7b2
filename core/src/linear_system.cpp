#include "octane/core/linear_system.hpp"

#include <unsupported/Eigen/MatrixFunctions>

#include "octane/core/error.hpp"

namespace octane {

void zeroOrderHold(const MatrixCRef& A, const MatrixCRef& B, double dt, MatrixRef Ad,
                   MatrixRef Bd) {
  const Eigen::Index nx = A.rows();
  const Eigen::Index nu = B.cols();
  requireShape("zero-order hold: A", A, nx, nx);
  requireShape("zero-order hold: B", B, nx, nu);
  requireShape("zero-order hold: Ad", Ad, nx, nx);
  requireShape("zero-order hold: Bd", Bd, nx, nu);
  requirePositive("zero-order hold: dt", dt);
  requireFinite("zero-order hold: A", A);
  requireFinite("zero-order hold: B", B);
  Matrix M = Matrix::Zero(nx + nu, nx + nu);
  M.topLeftCorner(nx, nx) = A * dt;
  M.topRightCorner(nx, nu) = B * dt;
  const Matrix E = M.exp();
  Ad = E.topLeftCorner(nx, nx);
  Bd = E.topRightCorner(nx, nu);
}

}  // namespace octane
