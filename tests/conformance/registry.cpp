// The conformance registry: one entry per model, cost and constraint of octane.
//
// To add a case, append one entry to the list in conformanceCases() below (about five lines):
//
//   {.name = "MyModel",                  // letters, digits, '_' (the GoogleTest name)
//    .tolerance = kSmoothTolerance,      // or kPolynomialTolerance; justify anything else here
//    .make = [] { return withRandomSamples(std::make_unique<models::MyModel>()); }},
//
// and link the library that defines it to test_conformance in CMakeLists.txt (once per library).
// A factory may append hand-picked points to `samples` (equilibria, singular configurations),
// or build the Instance entirely by hand when random points are not admissible (for example a
// state holding a unit quaternion). Every case then runs through every check in
// conformance_test.cpp; nothing else needs to change.

#include "registry.hpp"

#include <cmath>
#include <filesystem>
#include <random>
#include <type_traits>
#include <utility>

#include "octane/core/autodiff.hpp"
#include "octane/experiments/rover/problem.hpp"
#include "octane/models/validation/autodiff_cart_pole.hpp"
#include "octane/models/simple/cart_pole.hpp"
#include "octane/models/simple/double_integrator.hpp"
#include "octane/models/validation/goddard_rocket.hpp"
#include "octane/experiments/rover/system.hpp"
#include "octane/models/validation/robot_arm.hpp"
#include "octane/models/urdf/urdf_model.hpp"
#include "octane/models/validation/validation_problems.hpp"

namespace octane::conformance {

namespace {

// Finite-difference tolerances (octane::checkDerivatives: central differences with step
// h = 1e-6 max(1, |z|), error measured relative to max(1, |numeric|)).
//
// Polynomials of degree <= 2 (linear and quadratic terms, and the gradients of quadratics):
// central differences are exact apart from rounding, about eps |value| / h ~ 2e-10 |value|,
// which is below 1e-8 for the values (< 50) met at the sample points; 1e-7 keeps a margin of ten
// while a wrong entry (an error of order one) is still caught.
constexpr double kPolynomialTolerance = 1e-7;
// Smooth nonlinear functions: truncation h^2 |f'''| / 6 ~ 1e-12 |f'''| plus the rounding above;
// for the cart-pole at |theta'| <= 2 both stay below 1e-8, so 1e-6 keeps a margin of 100.
constexpr double kSmoothTolerance = 1e-6;
// A robot's mass matrix is ill-conditioned when light wrist links sit beside heavy arm links (the
// mini-SSRMS: 0.005 kg m^2 about the wrist roll against ~10 kg m^2 about the shoulder), so calc's
// rounding, ~eps cond(M) |qddot| ~ 1e-10, over the relative step 2e-6 reaches ~2e-5 even in
// entries that are exactly zero (its first axis is vertical: nothing depends on q1, and the
// analytic fx column is 0 to the last bit). tests/models/urdf checks fx, fu on a
// well-conditioned arm to 1e-7 and that exactly-zero entries are zero.
constexpr double kConditionedTolerance = 1e-4;

Matrix stateWeight() {
  // Symmetric and diagonally dominant, hence positive definite, with coupling terms so that an
  // implementation reading only the diagonal is caught.
  Matrix Q(4, 4);
  Q << 2.0, 0.5, 0.0, -0.3, 0.5, 1.0, 0.2, 0.0, 0.0, 0.2, 3.0, 0.1, -0.3, 0.0, 0.1, 0.5;
  return Q;
}

Matrix inputWeight() {
  Matrix R(2, 2);
  R << 0.7, 0.2, 0.2, 0.4;
  return R;
}

std::unique_ptr<CostTerm> costSum() {
  // Nested on purpose: a sum is itself a term, and a sum inside a sum must behave the same.
  auto inner = std::make_unique<CostSum>("inner sum", 4, 2);
  inner->add(std::make_unique<QuadraticInputCost>("effort", 4, inputWeight()), 0.5);
  auto sum = std::make_unique<CostSum>("cost sum", 4, 2);
  sum->add(std::make_unique<QuadraticStateCost>("tracking", stateWeight(), 2), 2.0);
  sum->add(std::move(inner), 3.0);
  sum->add(std::make_unique<QuadraticStateCost>("terminal-like", Matrix::Identity(4, 4), 2), 0.0);
  return sum;
}

std::unique_ptr<ConstraintTerm> linearConstraint() {
  Matrix C(3, 4);
  C << 1.0, -2.0, 0.0, 0.5, 0.0, 1.0, 1.0, 0.0, 0.3, 0.0, 0.0, -1.0;
  Matrix D(3, 2);
  D << 0.0, 1.0, 2.0, 0.0, -1.0, 0.5;
  Vector lower(3), upper(3);
  lower << -1.0, -INFINITY, 0.0;
  upper << 1.0, 2.0, 0.0;
  return std::make_unique<LinearConstraint>("linear", C, D, lower, upper);
}

std::unique_ptr<ConstraintTerm> nonlinearConstraint() {
  // g = (x0^2 + x1 x2,  sin(x1) u0,  exp(0.3 u1) x3): products, a trigonometric and an
  // exponential term, each with state and input Jacobians. The callables write in place.
  auto value = [](const VectorCRef& x, const VectorCRef& u, VectorRef g) {
    g[0] = x[0] * x[0] + x[1] * x[2];
    g[1] = std::sin(x[1]) * u[0];
    g[2] = std::exp(0.3 * u[1]) * x[3];
  };
  auto jacobian = [value](const VectorCRef& x, const VectorCRef& u, VectorRef g, MatrixRef gx,
                          MatrixRef gu) {
    value(x, u, g);
    gx.setZero();
    gu.setZero();
    gx(0, 0) = 2.0 * x[0];
    gx(0, 1) = x[2];
    gx(0, 2) = x[1];
    gx(1, 1) = std::cos(x[1]) * u[0];
    gu(1, 0) = std::sin(x[1]);
    gx(2, 3) = std::exp(0.3 * u[1]);
    gu(2, 1) = 0.3 * std::exp(0.3 * u[1]) * x[3];
  };
  return std::make_unique<NonlinearConstraint>("nonlinear", 4, 2, Vector::Constant(3, -1.0),
                                               Vector::Constant(3, 1.0), value, jacobian);
}

// r = (sin(x0) u0 - x_ref0,  x1 x2 - x3,  u1^2 + x0): a nonlinear residual in both arguments,
// so its Gauss-Newton Hessian differs from the exact one and only the Gauss-Newton check holds.
class TestResidual final : public ResidualCost {
 public:
  TestResidual() : ResidualCost("test residual", 4, 2, residualWeight()) {}
  bool dependsOnInput() const override { return true; }

 private:
  static Matrix residualWeight() {
    Matrix W(3, 3);
    W << 2.0, 0.3, 0.0, 0.3, 1.0, 0.1, 0.0, 0.1, 0.5;
    return W;
  }
  void doResidual(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
                  const VectorCRef&, ResidualCostData& d) const override {
    d.r[0] = std::sin(x[0]) * u[0] - x_ref[0];
    d.r[1] = x[1] * x[2] - x[3];
    d.r[2] = u[1] * u[1] + x[0];
  }
  void doResidualDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
                      const VectorCRef& u_ref, ResidualCostData& d) const override {
    doResidual(x, u, x_ref, u_ref, d);
    d.r_x.setZero();
    d.r_u.setZero();
    d.r_x(0, 0) = std::cos(x[0]) * u[0];
    d.r_u(0, 0) = std::sin(x[0]);
    d.r_x(1, 1) = x[2];
    d.r_x(1, 2) = x[1];
    d.r_x(1, 3) = -1.0;
    d.r_u(2, 1) = 2.0 * u[1];
    d.r_x(2, 0) = 1.0;
  }
};

// The rover's contact-wrench cost around the rover model's nominal state. The wrenches hold the
// load (|Q| ~ 1e2 N), so the value is ~1e3 W: central differences lose eps |value| / h to
// rounding, which W = 1e-2 (and inputs +-10) keep below the smooth tolerance.
Instance roverContactWrenchCost() {
  static const experiments::RoverSystem model;
  const Vector y0 = model.nominalState();
  Matrix W = 1e-2 * Matrix::Identity(12, 12);
  W.diagonal().head<6>().setConstant(2e-2);
  Instance instance = withRandomSamples(
      std::make_unique<experiments::RoverContactWrenchCost>("contact wrenches", model, W), 3, 0.05);
  for (auto& s : instance.samples) {
    s.x += y0;
    s.u *= 5.0;
  }
  return instance;
}

Instance cartPole() {
  auto instance = withRandomSamples(std::make_unique<models::CartPole>());
  // The upright equilibrium (where the LQR linearises) and the hanging one.
  instance.samples.push_back({Vector::Zero(4), Vector::Zero(1), {}, {}, {}});
  Vector hanging(4);
  hanging << 0.0, M_PI, 0.0, 0.0;
  instance.samples.push_back({hanging, Vector::Constant(1, 0.5), {}, {}, {}});
  return instance;
}

// Random states far from the closed chain's manifold can be singular grasps: sample around the
// nominal consistent state instead (positions and rates +-0.05, inputs +-5).
Instance roverSystem() {
  auto model = std::make_unique<experiments::RoverSystem>();
  const Vector y0 = model->nominalState();
  Instance instance = withRandomSamples(std::move(model), 3, 0.05);
  for (auto& s : instance.samples) {
    s.x += y0;
    s.u *= 100.0;
  }
  return instance;
}

// The Goddard rocket is only defined for h > 0, m > 0, and its drag decays like exp(-500 (h - 1)):
// sample where the validation problem lives (h in [1, 1.04], |v| <= 0.2, m in [0.6, 1]).
Instance goddardRocket() {
  Instance instance = withRandomSamples(std::make_unique<models::GoddardRocket>(), 4, 1.0);
  for (auto& s : instance.samples) {
    s.x = Vector(Eigen::Vector3d(1.02 + 0.02 * s.x[0], 0.2 * s.x[1], 0.8 + 0.2 * s.x[2]));
    s.u = Vector::Constant(1, 1.75 + 1.75 * s.u[0]);
  }
  return instance;
}

// The robot arm is singular at sin(phi) = 0: keep phi in [pi/2 - 1, pi/2 + 1] and rho in [0.5, 4.5].
Instance robotArm() {
  Instance instance = withRandomSamples(std::make_unique<models::RobotArm>());
  for (auto& s : instance.samples) {
    s.x[0] = 2.5 + s.x[0];
    s.x[2] = 1.5707963267948966 + 0.5 * s.x[2];
  }
  return instance;
}

// A robot from its URDF at random states (angles +-2, rates +-0.5, prismatic positions +-0.4)
// with inputs near the holding torques (+-0.5 N m about them). Light distal links under large
// torques reach qddot ~ 1e4, where central differences lose more to rounding than any tolerance.
Instance urdfRobot(const std::filesystem::path& file) {
  auto model = std::make_unique<models::urdf::UrdfModel>(file);
  const models::urdf::UrdfModel& robot = *model;
  const int nq = robot.nq();
  std::vector<bool> prismatic;
  for (const auto& j : robot.robot().joints) prismatic.push_back(j.prismatic);
  Instance instance = withRandomSamples(std::move(model), 4, 2.0);
  for (auto& s : instance.samples) {
    for (int i = 0; i < nq; ++i) {
      if (prismatic[static_cast<std::size_t>(i)]) s.x[i] *= 0.2;
    }
    s.x.tail(nq) *= 0.25;
    s.u = 0.25 * s.u + robot.gravityForces(s.x.head(nq));
  }
  return instance;
}

Instance autodiffCartPole() {
  Instance instance = cartPole();
  instance.object = models::makeAutoDiffCartPole();
  return instance;
}

// Autodiff terms: a nonlinear cost with an exact forward-over-forward Hessian, a Mayer-style
// term over (x, T) with no input, and a nonlinear constraint.
std::unique_ptr<CostTerm> autodiffCost() {
  return makeAutoDiffCost<4, 2>("autodiff cost", [](const auto& x, const auto& u) {
    using std::cos;
    using std::exp;
    using std::sqrt;
    return cos(x[1]) * x[2] * u[0] + exp(0.3 * x[0]) * u[1] * u[1] + sqrt(1.0 + x[3] * x[3]) +
           x[0] * x[1] * x[2];
  });
}

std::unique_ptr<CostTerm> autodiffMayerTerm() {
  return makeAutoDiffCost<5, 0>("autodiff Mayer term", [](const auto& w, const auto&) {
    using std::sin;
    return w[4] * w[4] + sin(w[0]) * w[4] + w[1] * w[2] * w[3];
  });
}

std::unique_ptr<ConstraintTerm> autodiffConstraint() {
  return makeAutoDiffConstraint<4, 2, 2>(
      "autodiff constraint",
      [](const auto& x, const auto& u, auto& g) {
        using std::sin;
        g[0] = sin(x[0]) * u[0] + x[1] * x[1];
        g[1] = x[2] * x[3] * u[1];
      },
      Vector::Constant(2, -1.0), Vector::Constant(2, 1.0));
}

}  // namespace

const std::vector<ConformanceCase>& conformanceCases() {
  static const std::vector<ConformanceCase> cases{
      {.name = "DoubleIntegrator",
       .tolerance = kPolynomialTolerance,
       .make = [] { return withRandomSamples(std::make_unique<models::DoubleIntegrator>(2.5)); }},
      {.name = "CartPole", .tolerance = kSmoothTolerance, .make = cartPole},
      // The user model written once on a templated scalar (derivatives by autodiff), at the
      // cart-pole's sample points.
      {.name = "AutoDiffCartPole", .tolerance = kSmoothTolerance, .make = autodiffCartPole},
      {.name = "RoverSystem", .tolerance = kSmoothTolerance, .make = roverSystem},
      {.name = "GoddardRocket", .tolerance = kSmoothTolerance, .make = goddardRocket},
      {.name = "RobotArm", .tolerance = kSmoothTolerance, .make = robotArm},
      {.name = "UrdfMiniSsrms",
       .tolerance = kConditionedTolerance,
       .make =
           [] {
             return urdfRobot(std::filesystem::path(OCTANE_SOURCE_DIR) /
                              "models/urdf/robots/mini_ssrms.urdf");
           }},
      {.name = "UrdfBranchedTree",
       .tolerance = kConditionedTolerance,
       .make =
           [] {
             return urdfRobot(std::filesystem::path(OCTANE_SOURCE_DIR) /
                              "tests/models/urdf/robots/branched.urdf");
           }},
      {.name = "QuadraticStateCost",
       .tolerance = kPolynomialTolerance,
       .make =
           [] {
             return withRandomSamples(
                 std::make_unique<QuadraticStateCost>("state", stateWeight(), 2));
           }},
      {.name = "QuadraticInputCost",
       .tolerance = kPolynomialTolerance,
       .make =
           [] {
             return withRandomSamples(
                 std::make_unique<QuadraticInputCost>("input", 4, inputWeight()));
           }},
      {.name = "CostSum",
       .tolerance = kPolynomialTolerance,
       .make = [] { return withRandomSamples(costSum()); }},
      // Smooth (cos, exp, sqrt, products); the samples' |x|, |u| <= 2 keep exp(0.3 x) <= 2.
      {.name = "AutoDiffCost",
       .tolerance = kSmoothTolerance,
       .make = [] { return withRandomSamples(autodiffCost()); }},
      {.name = "AutoDiffMayerTerm",
       .tolerance = kSmoothTolerance,
       .make = [] { return withRandomSamples(autodiffMayerTerm()); }},
      {.name = "AutoDiffConstraint",
       .tolerance = kSmoothTolerance,
       .make = [] { return withRandomSamples(autodiffConstraint()); }},
      // Degree 1: differences are exact up to rounding.
      {.name = "LinearStateCost",
       .tolerance = kPolynomialTolerance,
       .make =
           [] {
             return withRandomSamples(std::make_unique<models::LinearStateCost>(
                 "linear", Vector(Eigen::Vector4d(1.0, -2.0, 0.5, 3.0)), 2));
           }},
      // Gauss-Newton Hessians (exactHessian() false): gradient by differences, the Hessian
      // against r_x^T W r_x etc. with r_x, r_u by differences of the residual.
      {.name = "ResidualCost",
       .tolerance = kSmoothTolerance,
       .make = [] { return withRandomSamples(std::make_unique<TestResidual>()); }},
      // The rover's: the model's derivatives through its KKT solve, as for RoverSystem.
      {.name = "RoverContactWrenchCost",
       .tolerance = kSmoothTolerance,
       .make = roverContactWrenchCost},
      {.name = "StateBounds",
       .tolerance = kPolynomialTolerance,
       .make =
           [] {
             return withRandomSamples(std::make_unique<StateBounds>(
                 "state bounds", Vector::Constant(4, -1.0), Vector::Constant(4, 1.0), 2));
           }},
      {.name = "InputBounds",
       .tolerance = kPolynomialTolerance,
       .make =
           [] {
             return withRandomSamples(std::make_unique<InputBounds>(
                 "input bounds", 4, Vector::Constant(2, -3.0), Vector::Constant(2, 3.0)));
           }},
      {.name = "LinearConstraint",
       .tolerance = kPolynomialTolerance,
       .make = [] { return withRandomSamples(linearConstraint()); }},
      {.name = "NonlinearConstraint",
       .tolerance = kSmoothTolerance,
       .make = [] { return withRandomSamples(nonlinearConstraint()); }},
  };
  return cases;
}

// ---- helpers ------------------------------------------------------------------------------

Dimensions dimensionsOf(const Subject& object) {
  return std::visit(
      [](const auto& ptr) {
        using T = std::decay_t<decltype(*ptr)>;
        Dimensions d{ptr->nx(), ptr->nu(), 0};
        if constexpr (std::is_base_of_v<DynamicsBase, T>) d.np = ptr->np();
        return d;
      },
      object);
}

std::string kindOf(const Subject& object) {
  switch (object.index()) {
    case 0:
      return "continuous dynamics";
    case 1:
      return "discrete dynamics";
    case 2:
      return "cost";
    default:
      return "constraint";
  }
}

Instance withRandomSamples(Subject object, int count, double scale, unsigned seed) {
  const Dimensions dims = dimensionsOf(object);
  Vector p0;
  if (const auto* c = std::get_if<std::unique_ptr<ContinuousDynamics>>(&object)) {
    p0 = (*c)->defaultParameters();
  } else if (const auto* d = std::get_if<std::unique_ptr<DiscreteDynamics>>(&object)) {
    p0 = (*d)->defaultParameters();
  }
  const bool is_cost = object.index() == 2;
  // mt19937's output sequence is fixed by the standard, so the points are the same everywhere
  // (the standard distributions are not; hence the explicit mapping to [-1, 1]).
  std::mt19937 rng(seed);
  auto uniform = [&rng](Eigen::Index n, double s) {
    Vector v(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      v[i] = s * (2.0 * static_cast<double>(rng()) / 4294967295.0 - 1.0);
    }
    return v;
  };
  Instance instance{std::move(object), {}};
  for (int k = 0; k < count; ++k) {
    SamplePoint s;
    s.x = uniform(dims.nx, scale);
    s.u = uniform(dims.nu, scale);
    if (dims.np > 0) s.p = p0.cwiseProduct(Vector::Ones(dims.np) + uniform(dims.np, 0.2));
    if (is_cost) {
      s.x_ref = uniform(dims.nx, scale);
      s.u_ref = uniform(dims.nu, scale);
    }
    instance.samples.push_back(std::move(s));
  }
  return instance;
}

}  // namespace octane::conformance
