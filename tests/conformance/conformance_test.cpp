// The shared conformance suite: every case of the registry (registry.cpp) through every check
// (checks.hpp), plus tests showing that each check catches a deliberately broken object.

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <ostream>
#include <set>
#include <string>

#include "checks.hpp"
#include "registry.hpp"

namespace octane::conformance {

// Names the case in GoogleTest's output instead of dumping its bytes.
void PrintTo(const ConformanceCase& c, std::ostream* os) { *os << c.name; }

namespace {

class Conformance : public ::testing::TestWithParam<ConformanceCase> {
 protected:
  void SetUp() override {
    instance_ = GetParam().make();
    ASSERT_FALSE(instance_.samples.empty()) << "case '" << GetParam().name << "' has no samples";
  }
  Instance instance_;
};

TEST_P(Conformance, DerivativesMatchFiniteDifferences) {
  for (std::size_t i = 0; i < instance_.samples.size(); ++i) {
    const auto result =
        derivativesMatch(instance_.object, instance_.samples[i], GetParam().tolerance);
    EXPECT_TRUE(result) << "sample " << i;
    // The error actually met, beside the tolerance, in the XML report (--gtest_output=xml).
    RecordProperty("sample_" + std::to_string(i), result.message());
  }
}

TEST_P(Conformance, EvaluationDoesNotAllocate) {
  for (std::size_t i = 0; i < instance_.samples.size(); ++i) {
    EXPECT_TRUE(evaluationDoesNotAllocate(instance_.object, instance_.samples[i]))
        << "sample " << i;
  }
}

TEST_P(Conformance, WrongSizesRaiseError) {
  EXPECT_TRUE(rejectsWrongSizes(instance_.object, instance_.samples.front()));
}

TEST_P(Conformance, NonFiniteInputRaisesError) {
  const auto result = rejectsNonFinite(instance_.object, instance_.samples.front());
  EXPECT_TRUE(result);
}

TEST_P(Conformance, CalcAndCalcDiffAgree) {
  const std::size_t n = instance_.samples.size();
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_TRUE(valuesAgree(instance_.object, instance_.samples[i], instance_.samples[(i + 1) % n]))
        << "sample " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(Registry, Conformance, ::testing::ValuesIn(conformanceCases()),
                         [](const ::testing::TestParamInfo<ConformanceCase>& info) {
                           return info.param.name;
                         });

TEST(ConformanceRegistry, NamesAreUniqueAndValid) {
  std::set<std::string> seen;
  for (const auto& c : conformanceCases()) {
    EXPECT_FALSE(c.name.empty());
    EXPECT_TRUE(std::all_of(c.name.begin(), c.name.end(), [](unsigned char ch) {
      return std::isalnum(ch) || ch == '_';
    })) << c.name;
    EXPECT_TRUE(seen.insert(c.name).second) << "duplicate case " << c.name;
    EXPECT_GT(c.tolerance, 0.0) << c.name;
    EXPECT_LE(c.tolerance, 1e-4) << c.name << ": a looser tolerance would hide real errors";
  }
}

TEST(ConformanceRegistry, EveryCoreObjectIsRegistered) {
  std::set<std::string> names;
  for (const auto& c : conformanceCases()) names.insert(c.name);
  for (const char* required :
       {"DoubleIntegrator", "CartPole", "QuadraticStateCost", "QuadraticInputCost", "CostSum",
        "StateBounds", "InputBounds", "LinearConstraint", "NonlinearConstraint"}) {
    EXPECT_TRUE(names.count(required)) << required << " is missing from the registry";
  }
}

TEST(ConformanceRegistry, SamplesAreReproducible) {
  for (const auto& c : conformanceCases()) {
    const Instance a = c.make();
    const Instance b = c.make();
    ASSERT_EQ(a.samples.size(), b.samples.size()) << c.name;
    for (std::size_t i = 0; i < a.samples.size(); ++i) {
      EXPECT_EQ(a.samples[i].x, b.samples[i].x) << c.name;
      EXPECT_EQ(a.samples[i].u, b.samples[i].u) << c.name;
    }
  }
}

// ---- the checks catch what they are meant to catch --------------------------------------

// x' = a(x, u) with a switch for each kind of defect.
class Faulty final : public ContinuousDynamics {
 public:
  enum class Defect { None, WrongJacobian, Allocates, CalcDiffValueDiffers };
  explicit Faulty(Defect defect) : ContinuousDynamics("faulty", 2, 1, 1), defect_(defect) {
    setDefaultParameters(Vector::Constant(1, 2.0));
  }

 protected:
  void doCalc(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p,
              DynamicsData& d) const override {
    if (defect_ == Defect::Allocates) {
      const Vector copy = x;  // the kind of temporary the allocation check must catch
      d.f[0] = copy[1];
    } else {
      d.f[0] = x[1];
    }
    d.f[1] = -p[0] * std::sin(x[0]) + u[0] * u[0];
  }
  void doCalcDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p,
                  DynamicsData& d) const override {
    doCalc(x, u, p, d);
    if (defect_ == Defect::CalcDiffValueDiffers) d.f[1] += 1e-6;
    d.fx << 0.0, 1.0, -p[0] * std::cos(x[0]), 0.0;
    d.fu << 0.0, 2.0 * u[0];
    d.fp << 0.0, -std::sin(x[0]) * (defect_ == Defect::WrongJacobian ? 1.001 : 1.0);
  }

 private:
  Defect defect_;
};

// 1/2 |x|^2 whose calcDiff accumulates into the workspace instead of overwriting it.
class AccumulatingCost final : public CostTerm {
 public:
  AccumulatingCost() : CostTerm("accumulating", 2, 1) {}
  bool dependsOnInput() const override { return false; }

 protected:
  void doCalc(const VectorCRef& x, const VectorCRef&, const VectorCRef&, const VectorCRef&,
              CostData& d) const override {
    d.value = 0.5 * x.squaredNorm();
  }
  void doCalcDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& xr,
                  const VectorCRef& ur, CostData& d) const override {
    doCalc(x, u, xr, ur, d);
    d.lx += x;  // defect: += instead of =
    d.lxx.setIdentity();
  }
};

// x+ = A x + B u, to exercise the discrete-time branch of every check.
class LinearDiscrete final : public DiscreteDynamics {
 public:
  explicit LinearDiscrete(bool broken)
      : DiscreteDynamics("linear discrete", 2, 1, 0, 0.1), broken_(broken) {}

 protected:
  void doCalc(const VectorCRef& x, const VectorCRef& u, const VectorCRef&,
              DynamicsData& d) const override {
    d.f[0] = x[0] + 0.1 * x[1];
    d.f[1] = x[1] + 0.1 * u[0];
  }
  void doCalcDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p,
                  DynamicsData& d) const override {
    doCalc(x, u, p, d);
    d.fx << 1.0, 0.1, 0.0, 1.0;
    d.fu << 0.0, broken_ ? 0.2 : 0.1;
  }

 private:
  bool broken_;
};

Instance faulty(Faulty::Defect defect) {
  return withRandomSamples(std::make_unique<Faulty>(defect));
}

TEST(ConformanceChecks, AcceptTheCorrectModel) {
  const Instance ok = faulty(Faulty::Defect::None);
  for (const auto& s : ok.samples) {
    EXPECT_TRUE(derivativesMatch(ok.object, s, 1e-6));
    EXPECT_TRUE(evaluationDoesNotAllocate(ok.object, s));
    EXPECT_TRUE(valuesAgree(ok.object, s, ok.samples.back()));
  }
  EXPECT_TRUE(rejectsWrongSizes(ok.object, ok.samples.front()));
  EXPECT_TRUE(rejectsNonFinite(ok.object, ok.samples.front()));
}

TEST(ConformanceChecks, CatchAWrongParameterJacobian) {
  const Instance bad = faulty(Faulty::Defect::WrongJacobian);
  const auto r = derivativesMatch(bad.object, bad.samples.front(), 1e-6);
  EXPECT_FALSE(r);
  EXPECT_NE(std::string(r.message()).find("fp(1,0)"), std::string::npos) << r.message();
}

TEST(ConformanceChecks, CatchAnAllocation) {
  const Instance bad = faulty(Faulty::Defect::Allocates);
  EXPECT_FALSE(evaluationDoesNotAllocate(bad.object, bad.samples.front()));
}

TEST(ConformanceChecks, CatchCalcDiffDisagreeingWithCalc) {
  const Instance bad = faulty(Faulty::Defect::CalcDiffValueDiffers);
  EXPECT_FALSE(valuesAgree(bad.object, bad.samples.front(), bad.samples.back()));
}

TEST(ConformanceChecks, CatchAWorkspaceThatAccumulates) {
  const Instance bad = withRandomSamples(std::make_unique<AccumulatingCost>());
  EXPECT_FALSE(valuesAgree(bad.object, bad.samples.front(), bad.samples.back()));
}

TEST(ConformanceChecks, CoverDiscreteDynamics) {
  const Instance ok = withRandomSamples(std::make_unique<LinearDiscrete>(false));
  const Instance bad = withRandomSamples(std::make_unique<LinearDiscrete>(true));
  EXPECT_EQ(kindOf(ok.object), "discrete dynamics");
  EXPECT_TRUE(derivativesMatch(ok.object, ok.samples.front(), 1e-7));
  EXPECT_TRUE(evaluationDoesNotAllocate(ok.object, ok.samples.front()));
  EXPECT_TRUE(rejectsWrongSizes(ok.object, ok.samples.front()));
  EXPECT_TRUE(rejectsNonFinite(ok.object, ok.samples.front()));
  EXPECT_TRUE(valuesAgree(ok.object, ok.samples.front(), ok.samples.back()));
  EXPECT_FALSE(derivativesMatch(bad.object, bad.samples.front(), 1e-7));
}

}  // namespace
}  // namespace octane::conformance
