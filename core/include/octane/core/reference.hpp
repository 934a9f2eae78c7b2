#pragma once
/// @file
/// Reference trajectories that controllers track, queried at any time t.

#include "octane/core/types.hpp"

namespace octane {

class ReferenceTrajectory {
 public:
  virtual ~ReferenceTrajectory() = default;
  virtual int nx() const = 0;
  virtual int nu() const = 0;
  /// Writes the reference state and input at time t (sizes nx, nu). Must not allocate.
  virtual void evaluate(double t, VectorRef x_ref, VectorRef u_ref) const = 0;
};

/// The same (x_ref, u_ref) at every time, e.g. an equilibrium to stabilise.
class ConstantReference final : public ReferenceTrajectory {
 public:
  ConstantReference(Vector x_ref, Vector u_ref);
  int nx() const override { return static_cast<int>(x_ref_.size()); }
  int nu() const override { return static_cast<int>(u_ref_.size()); }
  void evaluate(double t, VectorRef x_ref, VectorRef u_ref) const override;

 private:
  Vector x_ref_;
  Vector u_ref_;
};

}  // namespace octane
