#include "octane/experiments/registry.hpp"

#include <utility>

#include "octane/core/cost.hpp"
#include "octane/core/problem.hpp"
#include "octane/formulations/lqr_controller.hpp"
#include "octane/models/cart_pole.hpp"
#include "octane/models/double_integrator.hpp"
#include "octane/experiments/rover_registry.hpp"

namespace octane::experiments {

namespace {

template <class Map>
std::vector<std::string> keysOf(const Map& map) {
  std::vector<std::string> keys;
  for (const auto& [k, v] : map) keys.push_back(k);
  return keys;
}

template <class Map, class Factory>
void addUnique(Map& map, const std::string& kind, const std::string& type, Factory factory) {
  if (type.empty()) throw Error("experiment registry: empty " + kind + " type name");
  if (!factory) throw Error("experiment registry: empty factory for " + kind + " '" + type + "'");
  if (!map.emplace(type, std::move(factory)).second) {
    throw Error("experiment registry: " + kind + " type '" + type + "' is already registered");
  }
}

template <class Map>
const typename Map::mapped_type* lookup(const Map& map, const std::string& type) {
  const auto it = map.find(type);
  return it == map.end() ? nullptr : &it->second;
}

ModelInstance makeDoubleIntegrator(ConfigNode& table) {
  ModelInstance m;
  m.model = std::make_unique<models::DoubleIntegrator>(table.positiveNumber("mass", 1.0));
  m.state_units = {"m", "m/s"};
  m.input_units = {"N"};
  return m;
}

ModelInstance makeCartPole(ConfigNode& table) {
  models::CartPoleParameters p;
  p.cart_mass = table.positiveNumber("cart_mass", p.cart_mass);
  p.pole_mass = table.positiveNumber("pole_mass", p.pole_mass);
  p.pole_length = table.positiveNumber("pole_length", p.pole_length);
  p.gravity = table.nonNegativeNumber("gravity", p.gravity);
  ModelInstance m;
  m.model = std::make_unique<models::CartPole>(p);
  m.state_units = {"m", "rad", "m/s", "rad/s"};
  m.input_units = {"N"};
  return m;
}

std::unique_ptr<ReferenceTrajectory> makeConstantReference(ConfigNode& table,
                                                           const ContinuousDynamics& model) {
  const Vector x = table.vector("x", model.nx(), Vector::Zero(model.nx()));
  const Vector u = table.vector("u", model.nu(), Vector::Zero(model.nu()));
  return std::make_unique<ConstantReference>(x, u);
}

/// LQR about the reference at t = 0 with diagonal weights: [controllers.weights] q, r
/// (terminal q_terminal for the finite-horizon variant) and [controllers.settings].
std::unique_ptr<Controller> makeLqr(ConfigNode& table, const ControllerContext& c) {
  const int nx = c.model.nx();
  const int nu = c.model.nu();
  ConfigNode weights = table.table("weights");
  const Vector q = weights.vector("q", nx);
  const Vector r = weights.vector("r", nu);
  for (Eigen::Index i = 0; i < nx; ++i) {
    if (q[i] < 0.0) throw weights.error("q", "expected entries >= 0 (a PSD diagonal)");
  }
  for (Eigen::Index i = 0; i < nu; ++i) {
    if (!(r[i] > 0.0)) throw weights.error("r", "expected entries > 0 (a PD diagonal)");
  }
  const Vector q_terminal = weights.vector("q_terminal", nx, q);
  weights.finish();

  ConfigNode settings = table.optionalTable("settings");
  formulations::LqrSettings lqr;
  lqr.infinite_horizon = settings.boolean("infinite_horizon", lqr.infinite_horizon);
  const long horizon = settings.positiveInteger("horizon", 100);
  lqr.dare.max_iterations =
      static_cast<int>(settings.positiveInteger("dare_max_iterations", lqr.dare.max_iterations));
  lqr.dare.tolerance = settings.positiveNumber("dare_tolerance", lqr.dare.tolerance);
  settings.finish();

  OptimalControlProblem problem(c.model, static_cast<int>(horizon), c.dt);
  problem.addStageCost(std::make_unique<QuadraticStateCost>("state", q.asDiagonal().toDenseMatrix(), nu));
  problem.addStageCost(std::make_unique<QuadraticInputCost>("input", nx, r.asDiagonal().toDenseMatrix()));
  problem.addTerminalCost(
      std::make_unique<QuadraticStateCost>("terminal", q_terminal.asDiagonal().toDenseMatrix(), nu));
  // Linearised at the reference's initial point; the controller keeps only its gain, so the
  // problem may end here.
  return std::make_unique<formulations::LqrController>(problem, c.x_ref0, c.u_ref0, lqr, c.name);
}

}  // namespace

ExperimentRegistry ExperimentRegistry::withBuiltins() {
  ExperimentRegistry r;
  r.addModel("double_integrator", makeDoubleIntegrator);
  r.addModel("cart_pole", makeCartPole);
  r.addReference("constant", makeConstantReference);
  r.addController("lqr", makeLqr);
  addRoverTypes(r);
  return r;
}

void ExperimentRegistry::addModel(const std::string& type, ModelFactory factory) {
  addUnique(models_, "model", type, std::move(factory));
}
void ExperimentRegistry::addReference(const std::string& type, ReferenceFactory factory) {
  addUnique(references_, "reference", type, std::move(factory));
}
void ExperimentRegistry::addAnalysis(const std::string& model_type, AnalysisFactory factory) {
  addUnique(analyses_, "analysis", model_type, std::move(factory));
}

const AnalysisFactory* ExperimentRegistry::analysis(const std::string& model_type) const {
  return lookup(analyses_, model_type);
}

void ExperimentRegistry::addController(const std::string& type, ControllerFactory factory) {
  addUnique(controllers_, "controller", type, std::move(factory));
}

const ModelFactory* ExperimentRegistry::model(const std::string& type) const {
  return lookup(models_, type);
}
const ReferenceFactory* ExperimentRegistry::reference(const std::string& type) const {
  return lookup(references_, type);
}
const ControllerFactory* ExperimentRegistry::controller(const std::string& type) const {
  return lookup(controllers_, type);
}

std::vector<std::string> ExperimentRegistry::modelTypes() const { return keysOf(models_); }
std::vector<std::string> ExperimentRegistry::referenceTypes() const { return keysOf(references_); }
std::vector<std::string> ExperimentRegistry::controllerTypes() const {
  return keysOf(controllers_);
}

}  // namespace octane::experiments
