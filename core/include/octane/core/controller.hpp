#pragma once
/// @file
/// The controller interface of the closed-loop harness: an input from time, measured state and
/// reference, plus the controller's own statistics for that sample.

#include <array>
#include <cstddef>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "octane/core/reference.hpp"
#include "octane/core/solve_observer.hpp"
#include "octane/core/types.hpp"

namespace octane {

class NlpSampleReplay;  // octane/core/nlp_observer.hpp

/// Outcome of one solve or control step, shared by controllers and solver backends.
enum class SolveStatus {
  Success,         ///< converged to the requested tolerance
  MaxIterations,   ///< iteration cap reached; result is the last iterate
  Infeasible,      ///< the problem was detected infeasible
  NumericalError,  ///< factorisation failure, NaN, or similar
  InvalidInput,    ///< the problem data was rejected
  Fallback,        ///< the primary method failed and a documented fallback produced the input
};

/// Short stable name ("success", "max_iterations", ...) used in logs, tables and files.
std::string_view toString(SolveStatus status) noexcept;

/// Time spent per part of one control step, in seconds. Parts a controller does not measure stay 0.
struct TimingBreakdown {
  double model = 0.0;        ///< model evaluations (values)
  double derivatives = 0.0;  ///< model derivatives
  double solver = 0.0;       ///< QP/NLP/linear solves
  double integrator = 0.0;   ///< numerical integration inside the controller
};

/// Which input of a control step was not finite (Controller::computeInput's fallback).
enum class NonFinite : unsigned char {
  None,       ///< everything finite
  State,      ///< the measured state x
  Reference,  ///< the reference x_ref(t) or u_ref(t)
  Output,     ///< the input u the controller (its solver) produced
};

/// Short stable name ("none", "state", "reference", "output").
std::string_view toString(NonFinite what) noexcept;

/// What a controller reports for one sample. The runner measures wall-clock compute time itself.
struct ControllerStats {
  SolveStatus status = SolveStatus::Success;
  NonFinite non_finite = NonFinite::None;  ///< set with status Fallback by computeInput
  int iterations = 0;
  double residual = 0.0;  ///< final residual or optimality measure, controller-defined
  TimingBreakdown timing;
  /// A short reason for a sample that did not succeed, by constraint name ("infeasible: input
  /// 'cart force' upper bound, stage 3"); empty on success. A fixed buffer, so that copying and
  /// resetting stats never allocates; longer text is cut at kDetailSize - 1 characters.
  static constexpr std::size_t kDetailSize = 120;
  std::array<char, kDetailSize> detail{};

  void setDetail(std::string_view text) noexcept;
  std::string_view detailText() const noexcept;
};

class Controller {
 public:
  virtual ~Controller() = default;

  const std::string& name() const noexcept { return name_; }
  int nx() const noexcept { return nx_; }
  int nu() const noexcept { return nu_; }

  /// Called once before a run (clears warm starts and internal state).
  void reset(double t0, const VectorCRef& x0);
  /// Computes the input to hold over [t, t + dt). Wrong sizes throw octane::Error naming the
  /// controller. A non-finite measured state x or reference (x_ref(t), u_ref(t)) is never handed
  /// to the controller, and a non-finite u it produces is never returned: in these cases u is the
  /// fallback input (the last finite input this controller returned since reset(), else u_ref(t)
  /// if finite, else zero), stats.status is SolveStatus::Fallback and stats.non_finite says which
  /// one was not finite. Allocation-free when the controller's own step is.
  void computeInput(double t, const VectorCRef& x, const ReferenceTrajectory& reference,
                    VectorRef u, ControllerStats& stats);
  /// Hands the controller an observer of its QP/NLP solves (nullptr detaches); it must outlive
  /// the controller's use of it. Controllers without a solver ignore it.
  void setSolveObserver(SolveObserver* observer) { doSetSolveObserver(observer); }
  /// The controller's NLP re-solve of a recorded sample (`octane replay` of an NLP dump), or
  /// null for controllers that do not solve an NLP. Wrappers return their inner controller's.
  virtual NlpSampleReplay* nlpSampleReplay() noexcept { return nullptr; }

 protected:
  Controller(std::string name, int nx, int nu);
  virtual void doSetSolveObserver(SolveObserver* /*observer*/) {}
  virtual void doReset(double t0, const VectorCRef& x0) = 0;
  virtual void doComputeInput(double t, const VectorCRef& x, const ReferenceTrajectory& reference,
                              VectorRef u, ControllerStats& stats) = 0;

 private:
  void fallbackInput(VectorRef u) const;

  std::string name_;
  int nx_;
  int nu_;
  Vector last_u_;  // the last finite input returned since reset()
  bool has_last_u_ = false;
  Vector x_ref_;  // reference at t, checked before the controller sees it
  Vector u_ref_;
};

/// A controller that owns what another controller borrows: its problem, realisation, model
/// adapters. Formulations borrow their inputs (one problem may serve several controllers); a
/// factory that must hand out one self-contained object bundles them:
/// @code
///   auto problem = std::make_unique<OptimalControlProblem>(model, 20, 0.01);
///   auto qlpv = std::make_unique<LinearisedQlpv>(model);
///   auto mpc = std::make_unique<formulations::QlpvMpcController>("NMPC", *problem, *qlpv);
///   return std::make_unique<OwningController>(std::move(mpc), std::move(problem), std::move(qlpv));
/// @endcode
/// The inner controller is destroyed before what it borrows. Name, sizes, reset and
/// computeInput are the inner controller's.
class OwningController final : public Controller {
 public:
  template <class... Owned>
  explicit OwningController(std::unique_ptr<Controller> inner, std::unique_ptr<Owned>... owned)
      : OwningController(Tag{}, std::move(inner)) {
    (keep(std::move(owned)), ...);
  }

  Controller& inner() noexcept { return *inner_; }
  const Controller& inner() const noexcept { return *inner_; }

 protected:
  void doReset(double t0, const VectorCRef& x0) override { inner_->reset(t0, x0); }
  void doComputeInput(double t, const VectorCRef& x, const ReferenceTrajectory& reference,
                      VectorRef u, ControllerStats& stats) override {
    inner_->computeInput(t, x, reference, u, stats);
  }
  void doSetSolveObserver(SolveObserver* observer) override { inner_->setSolveObserver(observer); }

 public:
  NlpSampleReplay* nlpSampleReplay() noexcept override { return inner_->nlpSampleReplay(); }

 private:
  using Holder = std::unique_ptr<void, void (*)(void*)>;
  struct Tag {};
  OwningController(Tag, std::unique_ptr<Controller> inner);
  template <class T>
  void keep(std::unique_ptr<T> p) {
    owned_.emplace_back(p.release(), [](void* q) { delete static_cast<T*>(q); });
  }

  std::vector<Holder> owned_;  // destroyed after inner_ (members go in reverse order)
  std::unique_ptr<Controller> inner_;
};

}  // namespace octane
