#include "checks.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "octane/core/error.hpp"
#include "octane/core/finite_difference.hpp"
#include "octane/testing/allocation_counter.hpp"

namespace octane::conformance {

namespace {

// Every argument a call can take; each kind reads the ones it has.
struct Args {
  Vector x, u, p, x_ref, u_ref;
};

enum class Field { X, U, P, XRef, URef };

const char* fieldName(Field f) {
  switch (f) {
    case Field::X:
      return "x";
    case Field::U:
      return "u";
    case Field::P:
      return "p";
    case Field::XRef:
      return "x_ref";
    default:
      return "u_ref";
  }
}

template <class A>  // Args or const Args
auto& field(A& a, Field f) {
  switch (f) {
    case Field::X:
      return a.x;
    case Field::U:
      return a.u;
    case Field::P:
      return a.p;
    case Field::XRef:
      return a.x_ref;
    default:
      return a.u_ref;
  }
}

template <class T>
constexpr bool kIsDynamics = std::is_base_of_v<DynamicsBase, T>;
template <class T>
constexpr bool kIsCost = std::is_base_of_v<CostTerm, T>;

template <class T>
std::vector<Field> fieldsOf() {
  if constexpr (kIsDynamics<T>) return {Field::X, Field::U, Field::P};
  if constexpr (kIsCost<T>) return {Field::X, Field::U, Field::XRef, Field::URef};
  return {Field::X, Field::U};
}

template <class T>
Args resolve(const T& obj, const SamplePoint& s) {
  Args a{s.x, s.u, s.p, s.x_ref, s.u_ref};
  if constexpr (kIsDynamics<T>) {
    if (a.p.size() == 0) a.p = obj.defaultParameters();
  }
  if (a.x_ref.size() == 0) a.x_ref = Vector::Zero(obj.nx());
  if (a.u_ref.size() == 0) a.u_ref = Vector::Zero(obj.nu());
  return a;
}

// One evaluation; `diff` selects calcDiff.
template <class T, class Data>
void evaluate(const T& obj, const Args& a, Data& d, bool diff) {
  if constexpr (kIsDynamics<T>) {
    diff ? obj.calcDiff(a.x, a.u, a.p, d) : obj.calc(a.x, a.u, a.p, d);
  } else if constexpr (kIsCost<T>) {
    diff ? obj.calcDiff(a.x, a.u, a.x_ref, a.u_ref, d) : obj.calc(a.x, a.u, a.x_ref, a.u_ref, d);
  } else {
    diff ? obj.calcDiff(a.x, a.u, d) : obj.calc(a.x, a.u, d);
  }
}

// The value that calc() computes (as a matrix so all kinds compare alike).
template <class T, class Data>
Matrix valueOf(const Data& d) {
  if constexpr (kIsDynamics<T>)
    return d.f;
  else if constexpr (kIsCost<T>)
    return Matrix::Constant(1, 1, d.value);
  else
    return d.g;
}

// Everything that calcDiff() computes.
template <class T, class Data>
std::vector<Matrix> outputsOf(const T& obj, const Data& d) {
  if constexpr (kIsDynamics<T>) {
    std::vector<Matrix> out{d.f, d.fx, d.fu};
    if (obj.np() > 0) out.push_back(d.fp);
    return out;
  } else if constexpr (kIsCost<T>) {
    return {Matrix::Constant(1, 1, d.value), d.lx, d.lu, d.lxx, d.luu, d.lux};
  } else {
    return {d.g, d.gx, d.gu};
  }
}

template <class T>
DerivativeCheck derivativeCheck(const T& obj, const Args& a, const FiniteDifferenceSettings& s) {
  if constexpr (kIsDynamics<T>)
    return checkDerivatives(obj, a.x, a.u, a.p, s);
  else if constexpr (kIsCost<T>)
    return checkDerivatives(obj, a.x, a.u, a.x_ref, a.u_ref, s);
  else
    return checkDerivatives(obj, a.x, a.u, s);
}

template <class Fn>
auto visitSubject(const Subject& object, Fn&& fn) {
  return std::visit([&](const auto& ptr) { return fn(*ptr); }, object);
}

// Runs every bad variant through calc() and calcDiff() and lists those not refused with
// octane::Error.
template <class T>
::testing::AssertionResult expectRejected(const T& obj,
                                          const std::vector<std::pair<std::string, Args>>& bad) {
  auto d = obj.makeWorkspace();
  std::vector<std::string> problems;
  for (const auto& [what, args] : bad) {
    for (bool diff : {false, true}) {
      const std::string call = std::string(diff ? "calcDiff" : "calc") + " with " + what;
      try {
        evaluate(obj, args, *d, diff);
        problems.push_back(call + ": accepted");
      } catch (const Error&) {
        // Expected.
      } catch (const std::exception& e) {
        problems.push_back(call + ": raised a non-octane exception: " + e.what());
      }
    }
  }
  if (problems.empty()) return ::testing::AssertionSuccess();
  auto failure = ::testing::AssertionFailure();
  for (const auto& p : problems) failure << "\n  " << p;
  return failure;
}

}  // namespace

::testing::AssertionResult derivativesMatch(const Subject& object, const SamplePoint& sample,
                                            double tolerance) {
  return visitSubject(object, [&](const auto& obj) -> ::testing::AssertionResult {
    FiniteDifferenceSettings s;
    s.tolerance = tolerance;
    const auto check = derivativeCheck(obj, resolve(obj, sample), s);
    if (check.passed) return ::testing::AssertionSuccess() << "max error " << check.max_error;
    return ::testing::AssertionFailure() << "'" << obj.name() << "': max error " << check.max_error
                                         << " > " << tolerance << ", worst entry " << check.worst;
  });
}

::testing::AssertionResult evaluationDoesNotAllocate(const Subject& object,
                                                     const SamplePoint& sample) {
  if (!testing::allocationCountingWorks()) {
    return ::testing::AssertionFailure() << "allocation counting is not active in this build";
  }
  return visitSubject(object, [&](const auto& obj) -> ::testing::AssertionResult {
    const Args a = resolve(obj, sample);
    auto d = obj.makeWorkspace();
    // No warm-up call: "after the workspace exists" means the first evaluation as well.
    testing::AllocationCounter count;
    evaluate(obj, a, *d, false);
    const long after_calc = count.allocations();
    evaluate(obj, a, *d, true);
    const long after_diff = count.allocations();
    if (after_diff == 0) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure()
           << "'" << obj.name() << "': calc allocated " << after_calc << " time(s), calcDiff "
           << after_diff - after_calc << " time(s)";
  });
}

::testing::AssertionResult rejectsWrongSizes(const Subject& object, const SamplePoint& sample) {
  return visitSubject(object, [&](const auto& obj) {
    using T = std::decay_t<decltype(obj)>;
    const Args good = resolve(obj, sample);
    std::vector<std::pair<std::string, Args>> bad;
    for (Field f : fieldsOf<T>()) {
      const Eigen::Index n = field(good, f).size();
      for (Eigen::Index wrong : {n + 1, n - 1}) {
        if (wrong < 0) continue;
        Args a = good;
        field(a, f) = Vector::Constant(wrong, 0.1);
        bad.emplace_back(std::string(fieldName(f)) + " of size " + std::to_string(wrong) +
                             " (expected " + std::to_string(n) + ")",
                         std::move(a));
      }
    }
    return expectRejected(obj, bad);
  });
}

::testing::AssertionResult rejectsNonFinite(const Subject& object, const SamplePoint& sample) {
  return visitSubject(object, [&](const auto& obj) {
    using T = std::decay_t<decltype(obj)>;
    const Args good = resolve(obj, sample);
    std::vector<std::pair<std::string, Args>> bad;
    for (Field f : fieldsOf<T>()) {
      if (field(good, f).size() == 0) continue;
      Args nan = good;
      field(nan, f)[field(nan, f).size() - 1] = std::numeric_limits<double>::quiet_NaN();
      bad.emplace_back(std::string("NaN in ") + fieldName(f), std::move(nan));
      Args inf = good;
      field(inf, f)[0] = std::numeric_limits<double>::infinity();
      bad.emplace_back(std::string("+inf in ") + fieldName(f), std::move(inf));
    }
    return expectRejected(obj, bad);
  });
}

::testing::AssertionResult valuesAgree(const Subject& object, const SamplePoint& sample,
                                       const SamplePoint& other) {
  return visitSubject(object, [&](const auto& obj) -> ::testing::AssertionResult {
    using T = std::decay_t<decltype(obj)>;
    const Args a = resolve(obj, sample);
    auto d = obj.makeWorkspace();
    evaluate(obj, a, *d, false);
    const Matrix from_calc = valueOf<T>(*d);
    evaluate(obj, a, *d, true);
    const std::vector<Matrix> first = outputsOf(obj, *d);
    const Matrix from_diff = valueOf<T>(*d);
    const double scale = std::max(1.0, from_calc.cwiseAbs().maxCoeff());
    const double gap = (from_calc - from_diff).cwiseAbs().maxCoeff();
    if (!(gap <= 1e-12 * scale)) {
      return ::testing::AssertionFailure() << "'" << obj.name() << "': calc and calcDiff values "
                                           << "differ by " << gap << "\ncalc:\n"
                                           << from_calc << "\ncalcDiff:\n"
                                           << from_diff;
    }
    // Evaluate elsewhere on the same workspace, then here again: a term that accumulates into
    // its workspace, or reads a stale entry, gives a different answer the second time. The other
    // point is a registered sample, so it is admissible for models with a restricted state set.
    const Args elsewhere = resolve(obj, other);
    evaluate(obj, elsewhere, *d, true);
    evaluate(obj, elsewhere, *d, false);
    evaluate(obj, a, *d, true);
    const std::vector<Matrix> second = outputsOf(obj, *d);
    for (std::size_t i = 0; i < first.size(); ++i) {
      if (first[i] != second[i]) {
        return ::testing::AssertionFailure() << "'" << obj.name() << "': output " << i
                                             << " of calcDiff is not reproducible after "
                                             << "evaluating at another point";
      }
    }
    evaluate(obj, a, *d, false);
    if (valueOf<T>(*d) != from_calc) {
      return ::testing::AssertionFailure() << "'" << obj.name() << "': calc after calcDiff "
                                           << "differs from the first calc";
    }
    return ::testing::AssertionSuccess();
  });
}

}  // namespace octane::conformance
