#pragma once
/// @file
/// Dynamics models: continuous time x' = f(x, u, p) and discrete time x+ = F(x, u, p).
///
/// A model is immutable once constructed. Everything it computes goes into a workspace that the
/// model creates with all sizes fixed (makeWorkspace()), so evaluation never allocates:
/// @code
///   auto ws = model.makeWorkspace();
///   model.calcDiff(x, u, *ws);   // fills ws->f, ws->fx, ws->fu (and ws->fp when np > 0)
/// @endcode
/// Public entry points are non-virtual: they check sizes and finiteness, then call the protected
/// virtual doCalc()/doCalcDiff() that a model implements.

#include <memory>
#include <string>
#include <vector>

#include "octane/core/types.hpp"

namespace octane {

/// Workspace of a dynamics model. Derived models extend it with their own scratch memory.
struct DynamicsData {
  DynamicsData(int nx, int nu, int np);
  virtual ~DynamicsData() = default;
  DynamicsData(const DynamicsData&) = delete;
  DynamicsData& operator=(const DynamicsData&) = delete;

  Vector f;   ///< x' (continuous) or x+ (discrete), size nx
  Matrix fx;  ///< df/dx, nx x nx
  Matrix fu;  ///< df/du, nx x nu
  Matrix fp;  ///< df/dp, nx x np (only filled when np > 0)
};

/// Common part of continuous- and discrete-time models: dimensions, names, parameters.
class DynamicsBase {
 public:
  virtual ~DynamicsBase() = default;

  int nx() const noexcept { return nx_; }
  int nu() const noexcept { return nu_; }
  int np() const noexcept { return np_; }
  const std::string& name() const noexcept { return name_; }
  /// Human-readable names of the state and input entries ("cart position", "arm R joint 3").
  const std::vector<std::string>& stateNames() const noexcept { return state_names_; }
  const std::vector<std::string>& inputNames() const noexcept { return input_names_; }
  /// Parameters used when a call does not pass p.
  const Vector& defaultParameters() const noexcept { return default_p_; }

  /// A workspace with every size fixed; evaluation into it never allocates.
  std::unique_ptr<DynamicsData> makeWorkspace() const { return doMakeWorkspace(); }

 protected:
  DynamicsBase(std::string name, int nx, int nu, int np = 0);
  DynamicsBase(const DynamicsBase&) = default;
  DynamicsBase& operator=(const DynamicsBase&) = delete;

  /// Sets entry names (sizes are checked); defaults are "x[i]" and "u[i]".
  void setNames(std::vector<std::string> state_names, std::vector<std::string> input_names);
  /// Sets the default parameter vector (size np, finite).
  void setDefaultParameters(const VectorCRef& p);
  /// Checks sizes and finiteness of (x, u, p) and that d came from a model of these dimensions.
  void checkArguments(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p,
                      const DynamicsData& d) const;

  virtual std::unique_ptr<DynamicsData> doMakeWorkspace() const;

 private:
  std::string name_;
  int nx_;
  int nu_;
  int np_;
  std::vector<std::string> state_names_;
  std::vector<std::string> input_names_;
  Vector default_p_;
};

/// x' = f(x, u, p) with Jacobians f_x, f_u and, when np > 0, f_p.
class ContinuousDynamics : public DynamicsBase {
 public:
  /// Fills d.f.
  void calc(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p, DynamicsData& d) const;
  void calc(const VectorCRef& x, const VectorCRef& u, DynamicsData& d) const {
    calc(x, u, defaultParameters(), d);
  }
  /// Fills d.f, d.fx, d.fu and (np > 0) d.fp.
  void calcDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p,
                DynamicsData& d) const;
  void calcDiff(const VectorCRef& x, const VectorCRef& u, DynamicsData& d) const {
    calcDiff(x, u, defaultParameters(), d);
  }

 protected:
  using DynamicsBase::DynamicsBase;
  virtual void doCalc(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p,
                      DynamicsData& d) const = 0;
  virtual void doCalcDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p,
                          DynamicsData& d) const = 0;
};

/// x+ = F(x, u, p) over one sample of length dt(); d.f holds x+, d.fx = dF/dx, and so on.
class DiscreteDynamics : public DynamicsBase {
 public:
  double dt() const noexcept { return dt_; }

  void calc(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p, DynamicsData& d) const;
  void calc(const VectorCRef& x, const VectorCRef& u, DynamicsData& d) const {
    calc(x, u, defaultParameters(), d);
  }
  void calcDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p,
                DynamicsData& d) const;
  void calcDiff(const VectorCRef& x, const VectorCRef& u, DynamicsData& d) const {
    calcDiff(x, u, defaultParameters(), d);
  }

 protected:
  DiscreteDynamics(std::string name, int nx, int nu, int np, double dt);
  virtual void doCalc(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p,
                      DynamicsData& d) const = 0;
  virtual void doCalcDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p,
                          DynamicsData& d) const = 0;

 private:
  double dt_;
};

}  // namespace octane
