#pragma once
/// @file
/// The autodiff scalars of the multibody code: forward mode with a fixed-size derivative vector
/// (Eigen's AutoDiffScalar), so differentiated evaluations never allocate.

#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>

namespace octane::models::multibody {

/// Number of directions one autodiff pass carries: the 40 states of the rover system.
inline constexpr int kAutoDiffDirections = 40;
using AutoDiffDerivative = Eigen::Matrix<double, kAutoDiffDirections, 1>;
using AutoDiff = Eigen::AutoDiffScalar<AutoDiffDerivative>;

/// Directions of a per-tree pass: the 20 states (q_i, qdot_i) of one rover-arm. RoverSystem's
/// calcDiff differentiates each tree in this scalar and pushes the result through the KKT solve.
inline constexpr int kTreeAutoDiffDirections = 20;
using TreeAutoDiffDerivative = Eigen::Matrix<double, kTreeAutoDiffDirections, 1>;
using TreeAutoDiff = Eigen::AutoDiffScalar<TreeAutoDiffDerivative>;

/// Value part of a scalar (identity for double).
inline double valueOf(double x) { return x; }
inline double valueOf(const AutoDiff& x) { return x.value(); }
inline double valueOf(const TreeAutoDiff& x) { return x.value(); }

}  // namespace octane::models::multibody
