#pragma once
/// @file
/// Automatic derivatives for user models and terms: write the function once, templated on the
/// scalar, and get the existing interfaces (ContinuousDynamics, CostTerm, ConstraintTerm) with
/// exact derivatives.
///
/// Forward mode with Eigen's AutoDiffScalar and a fixed-size derivative vector (the number of
/// inputs is a template argument), so calc() and calcDiff() never allocate: every scalar and
/// every scratch vector has its size at compile time and lives in the term or its workspace.
///
///  - AutoDiffDynamics<NX, NU, NP, F>: x' = f(x, u, p). f_x, f_u and f_p come from one forward
///    pass with NX + NU + NP directions.
///  - AutoDiffCost<NX, NU, F>: l(x, u). Value, gradient and the exact Hessian from one
///    forward-over-forward pass (AutoDiffScalar of AutoDiffScalar, NX + NU directions each), so
///    exactHessian() is true and a transcription's Hessian of the Lagrangian holds the term's
///    exact second derivatives. A Mayer term phi(x_N, T) is an AutoDiffCost<NX + 1, 0, F> whose
///    last "state" is T (OptimalControlProblem::addMayerTerm).
///  - AutoDiffConstraint<NX, NU, NG, F>: lower <= g(x, u) <= upper, Jacobians from one forward
///    pass (ConstraintTerm has no Hessian; transcriptions difference the Jacobian).
///
/// The user functions are any callables with a templated call operator (generic lambdas
/// included); they see Eigen fixed-size vectors of the scalar S (double, or the autodiff
/// scalars) and must use only operations defined for both (write `using std::sin; sin(x[1])`
/// so that argument-dependent lookup finds the autodiff overloads):
/// @code
///   // y' = u: one state, one input, no parameters.
///   auto line = [](const auto& x, const auto& u, const auto& /*p*/, auto& xdot) {
///     xdot[0] = u[0];
///   };
///   auto model = octane::makeAutoDiffDynamics<1, 1>("line", line, {"y"}, {"slope"});
///   // l = y sqrt(1 + u^2), the area of a surface of revolution per unit length / (2 pi).
///   auto surface = octane::makeAutoDiffCost<1, 1>("surface", [](const auto& x, const auto& u) {
///     using std::sqrt;
///     return x[0] * sqrt(1.0 + u[0] * u[0]);
///   });
/// @endcode
/// Costs made here ignore the references (x_ref, u_ref); write a tracking term as a function of
/// (x, u) around a fixed target, or use the quadratic terms of cost.hpp.

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>

#include "octane/core/constraint.hpp"
#include "octane/core/cost.hpp"
#include "octane/core/dynamics.hpp"
#include "octane/core/error.hpp"

namespace octane {

/// Forward-mode scalar with N directions (fixed size: no allocation).
template <int N>
using AutoDiffScalarN = Eigen::AutoDiffScalar<Eigen::Matrix<double, N, 1>>;
/// Forward-over-forward scalar with N directions: value, gradient and Hessian in one pass.
template <int N>
using AutoDiffScalar2N = Eigen::AutoDiffScalar<Eigen::Matrix<AutoDiffScalarN<N>, N, 1>>;

/// Value part of a scalar: the number itself for double, the value of an autodiff scalar (of the
/// innermost one for forward-over-forward), so that scalar-generic code can branch on numbers.
inline double valueOf(double x) { return x; }
template <class Derivative>
double valueOf(const Eigen::AutoDiffScalar<Derivative>& x) {
  return valueOf(x.value());
}

namespace autodiff_detail {

template <int N>
inline void seedFirst(double value, int direction, AutoDiffScalarN<N>& s) {
  s.value() = value;
  s.derivatives().setZero();
  s.derivatives()[direction] = 1.0;
}

template <int N>
inline void seedSecond(double value, int direction, AutoDiffScalar2N<N>& s) {
  seedFirst<N>(value, direction, s.value());
  for (int i = 0; i < N; ++i) {
    s.derivatives()[i].value() = i == direction ? 1.0 : 0.0;
    s.derivatives()[i].derivatives().setZero();
  }
}

/// A fixed-size copy of a dynamic vector (sizes checked by the callers' public entry points).
template <int N>
inline Eigen::Matrix<double, N, 1> fixed(const VectorCRef& v) {
  Eigen::Matrix<double, N, 1> out;
  for (int i = 0; i < N; ++i) out[i] = v[i];
  return out;
}

}  // namespace autodiff_detail

/// x' = f(x, u, p) for a user functor F with
/// `template <class S> void operator()(const Eigen::Matrix<S, NX, 1>& x,
///                                     const Eigen::Matrix<S, NU, 1>& u,
///                                     const Eigen::Matrix<S, NP, 1>& p,
///                                     Eigen::Matrix<S, NX, 1>& xdot) const`.
template <int NX, int NU, int NP, class F>
class AutoDiffDynamics final : public ContinuousDynamics {
  static_assert(NX >= 1 && NU >= 0 && NP >= 0, "AutoDiffDynamics: NX >= 1, NU >= 0, NP >= 0");

 public:
  static constexpr int kDirections = NX + NU + NP;
  using Scalar = AutoDiffScalarN<kDirections>;

  /// Names default to "x[i]" and "u[i]" when empty; p_default (size NP) defaults to zeros.
  AutoDiffDynamics(std::string name, F f, std::vector<std::string> state_names = {},
                   std::vector<std::string> input_names = {}, const Vector& p_default = Vector())
      : ContinuousDynamics(std::move(name), NX, NU, NP), f_(std::move(f)) {
    if (!state_names.empty() || !input_names.empty()) {
      if (state_names.empty()) state_names = stateNames();
      if (input_names.empty()) input_names = inputNames();
      setNames(std::move(state_names), std::move(input_names));
    }
    if (p_default.size() > 0 || NP > 0)
      setDefaultParameters(p_default.size() ? p_default : Vector::Zero(NP));
  }

  const F& function() const noexcept { return f_; }

 protected:
  struct Data final : DynamicsData {
    Data() : DynamicsData(NX, NU, NP) {}
    Eigen::Matrix<Scalar, NX, 1> x;
    Eigen::Matrix<Scalar, NU, 1> u;
    Eigen::Matrix<Scalar, NP, 1> p;
    Eigen::Matrix<Scalar, NX, 1> f;
  };

  std::unique_ptr<DynamicsData> doMakeWorkspace() const override {
    return std::make_unique<Data>();
  }

  void doCalc(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p,
              DynamicsData& d) const override {
    Eigen::Matrix<double, NX, 1> f;
    f_(autodiff_detail::fixed<NX>(x), autodiff_detail::fixed<NU>(u), autodiff_detail::fixed<NP>(p),
       f);
    d.f = f;
  }

  void doCalcDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p,
                  DynamicsData& d) const override {
    Data& w = static_cast<Data&>(d);
    for (int i = 0; i < NX; ++i) autodiff_detail::seedFirst<kDirections>(x[i], i, w.x[i]);
    for (int i = 0; i < NU; ++i) autodiff_detail::seedFirst<kDirections>(u[i], NX + i, w.u[i]);
    for (int i = 0; i < NP; ++i) autodiff_detail::seedFirst<kDirections>(p[i], NX + NU + i, w.p[i]);
    f_(w.x, w.u, w.p, w.f);
    for (int i = 0; i < NX; ++i) {
      d.f[i] = w.f[i].value();
      const auto& g = w.f[i].derivatives();
      for (int j = 0; j < NX; ++j) d.fx(i, j) = g[j];
      for (int j = 0; j < NU; ++j) d.fu(i, j) = g[NX + j];
      for (int j = 0; j < NP; ++j) d.fp(i, j) = g[NX + NU + j];
    }
  }

 private:
  F f_;
};

/// l(x, u) for a user functor F with
/// `template <class S> S operator()(const Eigen::Matrix<S, NX, 1>& x,
///                                  const Eigen::Matrix<S, NU, 1>& u) const`
/// (the result may be any expression convertible to S). Exact gradient and Hessian.
template <int NX, int NU, class F>
class AutoDiffCost final : public CostTerm {
  static_assert(NX >= 1 && NU >= 0, "AutoDiffCost: NX >= 1, NU >= 0");

 public:
  static constexpr int kDirections = NX + NU;
  using Scalar1 = AutoDiffScalarN<kDirections>;
  using Scalar2 = AutoDiffScalar2N<kDirections>;

  /// depends_on_input = false lets the term serve as a terminal cost (it must then not read u);
  /// NU = 0 terms never depend on the input.
  AutoDiffCost(std::string name, F f, bool depends_on_input = true)
      : CostTerm(std::move(name), NX, NU),
        f_(std::move(f)),
        depends_on_input_(depends_on_input && NU > 0) {}

  bool dependsOnInput() const override { return depends_on_input_; }
  const F& function() const noexcept { return f_; }

 protected:
  struct Data final : CostData {
    Data() : CostData(NX, NU) {}
    Eigen::Matrix<Scalar2, NX, 1> x2;
    Eigen::Matrix<Scalar2, NU, 1> u2;
    Eigen::Matrix<Scalar1, NX, 1> x1;
    Eigen::Matrix<Scalar1, NU, 1> u1;
  };

  std::unique_ptr<CostData> doMakeWorkspace() const override { return std::make_unique<Data>(); }

  void doCalc(const VectorCRef& x, const VectorCRef& u, const VectorCRef&, const VectorCRef&,
              CostData& d) const override {
    const Eigen::Matrix<double, NX, 1> xf = autodiff_detail::fixed<NX>(x);
    const Eigen::Matrix<double, NU, 1> uf = autodiff_detail::fixed<NU>(u);
    d.value = static_cast<double>(f_(xf, uf));
  }

  void doCalcGradient(const VectorCRef& x, const VectorCRef& u, const VectorCRef&,
                      const VectorCRef&, CostData& d) const override {
    Data& w = static_cast<Data&>(d);
    for (int i = 0; i < NX; ++i) autodiff_detail::seedFirst<kDirections>(x[i], i, w.x1[i]);
    for (int i = 0; i < NU; ++i) autodiff_detail::seedFirst<kDirections>(u[i], NX + i, w.u1[i]);
    const Scalar1 r = f_(w.x1, w.u1);
    d.value = r.value();
    for (int j = 0; j < NX; ++j) d.lx[j] = r.derivatives()[j];
    for (int j = 0; j < NU; ++j) d.lu[j] = r.derivatives()[NX + j];
  }

  void doCalcDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef&, const VectorCRef&,
                  CostData& d) const override {
    Data& w = static_cast<Data&>(d);
    for (int i = 0; i < NX; ++i) autodiff_detail::seedSecond<kDirections>(x[i], i, w.x2[i]);
    for (int i = 0; i < NU; ++i) autodiff_detail::seedSecond<kDirections>(u[i], NX + i, w.u2[i]);
    const Scalar2 r = f_(w.x2, w.u2);
    d.value = r.value().value();
    const auto& g = r.value().derivatives();
    for (int j = 0; j < NX; ++j) d.lx[j] = g[j];
    for (int j = 0; j < NU; ++j) d.lu[j] = g[NX + j];
    // H(i, j) = d/dz_i (dl/dz_j): the outer derivative i of the inner gradient entry j.
    for (int i = 0; i < kDirections; ++i) {
      const auto& row = r.derivatives()[i].derivatives();
      for (int j = 0; j < kDirections; ++j) {
        const double h = row[j];
        if (i < NX && j < NX)
          d.lxx(i, j) = h;
        else if (i >= NX && j >= NX)
          d.luu(i - NX, j - NX) = h;
        else if (i >= NX && j < NX)
          d.lux(i - NX, j) = h;
      }
    }
  }

 private:
  F f_;
  bool depends_on_input_;
};

/// lower <= g(x, u) <= upper for a user functor F with
/// `template <class S> void operator()(const Eigen::Matrix<S, NX, 1>& x,
///                                     const Eigen::Matrix<S, NU, 1>& u,
///                                     Eigen::Matrix<S, NG, 1>& g) const`.
template <int NX, int NU, int NG, class F>
class AutoDiffConstraint final : public ConstraintTerm {
  static_assert(NX >= 1 && NU >= 0 && NG >= 1, "AutoDiffConstraint: NX >= 1, NU >= 0, NG >= 1");

 public:
  static constexpr int kDirections = NX + NU;
  using Scalar = AutoDiffScalarN<kDirections>;

  /// lower and upper: size NG each (lower <= upper, infinite entries allowed).
  AutoDiffConstraint(std::string name, F f, Vector lower, Vector upper,
                     bool depends_on_input = true)
      : ConstraintTerm(std::move(name), NX, NU, checkedSize(std::move(lower), "lower"),
                       checkedSize(std::move(upper), "upper")),
        f_(std::move(f)),
        depends_on_input_(depends_on_input && NU > 0) {}

  ConstraintKind kind() const override { return ConstraintKind::Nonlinear; }
  bool dependsOnInput() const override { return depends_on_input_; }

 protected:
  void doCalc(const VectorCRef& x, const VectorCRef& u, ConstraintData& d) const override {
    Eigen::Matrix<double, NG, 1> g;
    f_(autodiff_detail::fixed<NX>(x), autodiff_detail::fixed<NU>(u), g);
    d.g = g;
  }

  void doCalcDiff(const VectorCRef& x, const VectorCRef& u, ConstraintData& d) const override {
    // The term is const and calcDiff may run on several threads: the scratch lives on the stack
    // (fixed size, so no allocation).
    Eigen::Matrix<Scalar, NX, 1> xs;
    Eigen::Matrix<Scalar, NU, 1> us;
    Eigen::Matrix<Scalar, NG, 1> g;
    for (int i = 0; i < NX; ++i) autodiff_detail::seedFirst<kDirections>(x[i], i, xs[i]);
    for (int i = 0; i < NU; ++i) autodiff_detail::seedFirst<kDirections>(u[i], NX + i, us[i]);
    f_(xs, us, g);
    for (int i = 0; i < NG; ++i) {
      d.g[i] = g[i].value();
      for (int j = 0; j < NX; ++j) d.gx(i, j) = g[i].derivatives()[j];
      for (int j = 0; j < NU; ++j) d.gu(i, j) = g[i].derivatives()[NX + j];
    }
  }

 private:
  static Vector checkedSize(Vector v, const char* what) {
    requireSize(std::string("AutoDiffConstraint: ") + what, v.size(), NG);
    return v;
  }

  F f_;
  bool depends_on_input_;
};

/// Factories (the functor type is deduced): e.g. makeAutoDiffDynamics<2, 1>("pendulum", f).
template <int NX, int NU, int NP = 0, class F>
std::unique_ptr<AutoDiffDynamics<NX, NU, NP, F>> makeAutoDiffDynamics(
    std::string name, F f, std::vector<std::string> state_names = {},
    std::vector<std::string> input_names = {}, const Vector& p_default = Vector()) {
  return std::make_unique<AutoDiffDynamics<NX, NU, NP, F>>(
      std::move(name), std::move(f), std::move(state_names), std::move(input_names), p_default);
}

template <int NX, int NU, class F>
std::unique_ptr<AutoDiffCost<NX, NU, F>> makeAutoDiffCost(std::string name, F f,
                                                          bool depends_on_input = true) {
  return std::make_unique<AutoDiffCost<NX, NU, F>>(std::move(name), std::move(f), depends_on_input);
}

template <int NX, int NU, int NG, class F>
std::unique_ptr<AutoDiffConstraint<NX, NU, NG, F>> makeAutoDiffConstraint(
    std::string name, F f, Vector lower, Vector upper, bool depends_on_input = true) {
  return std::make_unique<AutoDiffConstraint<NX, NU, NG, F>>(
      std::move(name), std::move(f), std::move(lower), std::move(upper), depends_on_input);
}

}  // namespace octane
