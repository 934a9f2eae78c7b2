#pragma once
/// @file
/// Linear-algebra vocabulary shared by every octane library.

#include <Eigen/Core>

namespace octane {

using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;

/// Read-only view of a vector argument (accepts Vector, segments, maps without copying).
using VectorCRef = Eigen::Ref<const Eigen::VectorXd>;
/// Writable view of a vector output.
using VectorRef = Eigen::Ref<Eigen::VectorXd>;
/// Read-only view of a matrix argument.
using MatrixCRef = Eigen::Ref<const Eigen::MatrixXd>;
/// Writable view of a matrix output.
using MatrixRef = Eigen::Ref<Eigen::MatrixXd>;

}  // namespace octane
