#include "octane/experiments/builtin/builtin_types.hpp"

#include <algorithm>
#include <filesystem>
#include <limits>
#include <set>
#include <sstream>
#include <utility>

#include "octane/core/cost.hpp"
#include "octane/core/problem.hpp"
#include "octane/core/qlpv.hpp"
#include "octane/core/rk4.hpp"
#include "octane/formulations/lqr/lqr_controller.hpp"
#include "octane/formulations/multiple_shooting/multiple_shooting_controller.hpp"
#include "octane/formulations/qlpv_mpc/qlpv_mpc.hpp"
#include "octane/solvers/ipopt/ipopt_solver.hpp"
#include "octane/solvers/nlopt/nlopt_solver.hpp"
#include "octane/solvers/qp/riccati_ipm.hpp"
#include "octane/solvers/sparse/sparse_kkt_ipm.hpp"
#include "octane/solvers/sundials/cvode_integrator.hpp"
#include "octane/models/simple/cart_pole.hpp"
#include "octane/models/simple/double_integrator.hpp"
#include "octane/models/urdf/urdf_model.hpp"
#include "octane/experiments/builtin/references.hpp"
#include "octane/experiments/records/dump_attachment.hpp"

namespace octane::experiments {

namespace {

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

/// A fixed-base robot from its URDF: file (looked up among the shipped robots when not found as
/// given), an optional joint subset and gravity; the joints' effort limits are its actuator limits.
ModelInstance makeUrdf(ConfigNode& table) {
  models::urdf::UrdfOptions options;
  const std::string file = table.string("file");
  options.joints = table.strings("joints", {});
  options.gravity = table.vector("gravity", 3, options.gravity);
  options.ignore_transmissions = table.boolean("ignore_transmissions", false);
  std::filesystem::path path;
  try {
    path = models::urdf::findRobotFile(file);
  } catch (const Error& e) {
    throw table.error("file", e.what());
  }
  // The TOML's joint names are checked against the file here, so the message points at the key.
  models::urdf::UrdfOptions all = options;
  all.joints.clear();
  const models::urdf::UrdfRobot robot = models::urdf::loadUrdf(path, all);
  std::set<std::string> seen;
  for (const auto& name : options.joints) {
    const bool known = std::any_of(robot.joints.begin(), robot.joints.end(),
                                   [&](const auto& j) { return j.name == name; });
    if (!known) {
      std::string names;
      for (const auto& j : robot.joints) names += (names.empty() ? "" : ", ") + j.name;
      throw table.error("joints", "no moving joint '" + name + "' in " + path.string() +
                                      " (expected one of: " + names + ")");
    }
    if (!seen.insert(name).second) {
      throw table.error("joints", "joint '" + name + "' is listed twice");
    }
  }
  auto model = options.joints.empty() ? std::make_unique<models::urdf::UrdfModel>(robot)
                                      : std::make_unique<models::urdf::UrdfModel>(path, options);
  ModelInstance m;
  for (const auto& j : model->robot().joints) m.state_units.push_back(j.prismatic ? "m" : "rad");
  for (const auto& j : model->robot().joints)
    m.state_units.push_back(j.prismatic ? "m/s" : "rad/s");
  for (const auto& j : model->robot().joints) m.input_units.push_back(j.prismatic ? "N" : "N m");
  const Vector lo = model->inputLower();
  const Vector hi = model->inputUpper();
  if ((hi.array() < std::numeric_limits<double>::infinity()).any()) {
    m.input_lower = lo;
    m.input_upper = hi;
    m.saturate = [lo, hi](VectorRef u) { u = u.cwiseMax(lo).cwiseMin(hi); };
  }
  const Vector x_lo = model->stateLower();
  const Vector x_hi = model->stateUpper();
  if ((x_lo.array() > -std::numeric_limits<double>::infinity()).any() ||
      (x_hi.array() < std::numeric_limits<double>::infinity()).any()) {
    m.state_lower = x_lo;
    m.state_upper = x_hi;
  }
  m.model = std::move(model);
  return m;
}

std::unique_ptr<ReferenceTrajectory> makeConstantReference(ConfigNode& table,
                                                           const ContinuousDynamics& model) {
  const Vector x = table.vector("x", model.nx(), Vector::Zero(model.nx()));
  const Vector u = table.vector("u", model.nu(), Vector::Zero(model.nu()));
  return std::make_unique<ConstantReference>(x, u);
}

/// Diagonal weights of [controllers.weights]: q (nx, >= 0), r (nu, > 0), q_terminal (nx, >= 0,
/// default q).
struct DiagonalWeights {
  Vector q, r, q_terminal;
};

DiagonalWeights readWeights(ConfigNode& table, int nx, int nu) {
  ConfigNode weights = table.table("weights");
  DiagonalWeights w;
  w.q = weights.vector("q", nx);
  w.r = weights.vector("r", nu);
  for (Eigen::Index i = 0; i < nx; ++i) {
    if (w.q[i] < 0.0) throw weights.error("q", "expected entries >= 0 (a PSD diagonal)");
  }
  for (Eigen::Index i = 0; i < nu; ++i) {
    if (!(w.r[i] > 0.0)) throw weights.error("r", "expected entries > 0 (a PD diagonal)");
  }
  w.q_terminal = weights.vector("q_terminal", nx, w.q);
  for (Eigen::Index i = 0; i < nx; ++i) {
    if (w.q_terminal[i] < 0.0) throw weights.error("q_terminal", "expected entries >= 0");
  }
  weights.finish();
  return w;
}

/// 1/2 |x - x_r|_Q^2 + 1/2 |u - u_r|_R^2 per stage and 1/2 |x_N - x_r|_{Q_N}^2 at the end.
void addTrackingCosts(OptimalControlProblem& problem, const DiagonalWeights& w) {
  const int nx = problem.nx();
  const int nu = problem.nu();
  problem.addStageCost(
      std::make_unique<QuadraticStateCost>("state", w.q.asDiagonal().toDenseMatrix(), nu));
  problem.addStageCost(
      std::make_unique<QuadraticInputCost>("input", nx, w.r.asDiagonal().toDenseMatrix()));
  problem.addTerminalCost(std::make_unique<QuadraticStateCost>(
      "terminal", w.q_terminal.asDiagonal().toDenseMatrix(), nu));
}

/// The tracking problem of the generic controller types: 1/2 |x - x_r|_Q^2 + 1/2 |u - u_r|_R^2
/// per stage, 1/2 |x_N - x_r|_{Q_N}^2 at the end, input bounds from the model's actuator limits
/// intersected with [controllers.bounds] input_lower/input_upper, and state bounds from the
/// model's state limits intersected with state_lower/state_upper (+-inf allowed).
std::unique_ptr<OptimalControlProblem> trackingProblem(ConfigNode& table,
                                                       const ControllerContext& c, int horizon,
                                                       double dt) {
  const int nx = c.model.nx();
  const int nu = c.model.nu();
  const DiagonalWeights w = readWeights(table, nx, nu);
  auto problem = std::make_unique<OptimalControlProblem>(c.model, horizon, dt);
  addTrackingCosts(*problem, w);

  const double inf = std::numeric_limits<double>::infinity();
  ConfigNode bounds = table.optionalTable("bounds");
  Vector u_lo = c.input_lower.size() == nu ? c.input_lower : Vector::Constant(nu, -inf);
  Vector u_hi = c.input_upper.size() == nu ? c.input_upper : Vector::Constant(nu, inf);
  u_lo = u_lo.cwiseMax(bounds.bounds("input_lower", nu, Vector::Constant(nu, -inf)));
  u_hi = u_hi.cwiseMin(bounds.bounds("input_upper", nu, Vector::Constant(nu, inf)));
  for (int i = 0; i < nu; ++i) {
    if (u_lo[i] > u_hi[i]) {
      throw bounds.error("input_upper",
                         "expected input_lower <= input_upper (after intersecting "
                         "with the model's limits) for input '" +
                             c.model.inputNames()[static_cast<std::size_t>(i)] + "'");
    }
  }
  if ((u_lo.array() > -inf).any() || (u_hi.array() < inf).any()) {
    auto term = std::make_unique<InputBounds>("input bounds", nx, u_lo, u_hi);
    std::vector<std::string> names;
    for (const auto& n : c.model.inputNames()) names.push_back(n + " limit");
    term->setRowNames(std::move(names));
    problem->addStageConstraint(std::move(term));
  }
  Vector x_lo = c.state_lower.size() == nx ? c.state_lower : Vector::Constant(nx, -inf);
  Vector x_hi = c.state_upper.size() == nx ? c.state_upper : Vector::Constant(nx, inf);
  x_lo = x_lo.cwiseMax(bounds.bounds("state_lower", nx, Vector::Constant(nx, -inf)));
  x_hi = x_hi.cwiseMin(bounds.bounds("state_upper", nx, Vector::Constant(nx, inf)));
  if ((x_lo.array() > -inf).any() || (x_hi.array() < inf).any()) {
    for (int i = 0; i < nx; ++i) {
      if (x_lo[i] > x_hi[i]) {
        throw bounds.error("state_upper",
                           "expected state_lower <= state_upper (after "
                           "intersecting with the model's limits) for state '" +
                               c.model.stateNames()[static_cast<std::size_t>(i)] + "'");
      }
    }
    auto term = std::make_unique<StateBounds>("state bounds", x_lo, x_hi, nu);
    std::vector<std::string> names;
    for (const auto& n : c.model.stateNames()) names.push_back(n + " bound");
    term->setRowNames(std::move(names));
    problem->addStageConstraint(std::move(term));
  }
  bounds.finish();
  return problem;
}

/// LQR about the reference at t = 0 with diagonal weights: [controllers.weights] q, r
/// (terminal q_terminal for the finite-horizon variant) and [controllers.settings].
std::unique_ptr<Controller> makeLqr(ConfigNode& table, const ControllerContext& c) {
  const int nx = c.model.nx();
  const int nu = c.model.nu();
  const DiagonalWeights w = readWeights(table, nx, nu);

  ConfigNode settings = table.optionalTable("settings");
  formulations::LqrSettings lqr;
  lqr.infinite_horizon = settings.boolean("infinite_horizon", lqr.infinite_horizon);
  const long horizon = settings.positiveInteger("horizon", 100);
  lqr.dare.max_iterations =
      static_cast<int>(settings.positiveInteger("dare_max_iterations", lqr.dare.max_iterations));
  lqr.dare.tolerance = settings.positiveNumber("dare_tolerance", lqr.dare.tolerance);
  settings.finish();
  const bool clip = table.boolean("clip_to_limits", c.input_lower.size() == nu);
  if (clip && c.input_lower.size() != nu) {
    throw table.error("clip_to_limits",
                      "expected false: the model declares no actuator limits "
                      "([model] input_lower, input_upper)");
  }

  OptimalControlProblem problem(c.model, static_cast<int>(horizon), c.dt);
  addTrackingCosts(problem, w);
  // The actuator limits are the problem's input bounds; LqrController clips to them, as it does
  // for any problem built in C++ (LqrSettings::saturate).
  if (c.input_lower.size() == nu) {
    problem.addStageConstraint(
        std::make_unique<InputBounds>("actuator limits", nx, c.input_lower, c.input_upper));
  }
  lqr.saturate = clip;
  // The controller keeps only its gain and its box, so the problem may end here.
  try {
    return std::make_unique<formulations::LqrController>(problem, c.x_ref0, c.u_ref0, lqr, c.name);
  } catch (const Error& e) {
    std::string message = e.what();
    if (message.find("not an equilibrium") == std::string::npos) throw;
    // The operating point is the reference at t = 0: say how to give one that is at rest.
    message +=
        "; the LQR is linearised about the reference at t = 0, which must be an "
        "equilibrium: start the reference at rest with the inputs that hold it there (e.g. "
        "[reference] inputs = \"inverse_dynamics\")";
    throw Error(message);
  }
}

/// The quasi-LPV NMPC on any model, with the linearised realisation (RK4 map over dt).
std::unique_ptr<Controller> makeQlpvNmpc(ConfigNode& table, const ControllerContext& c) {
  const int horizon = static_cast<int>(table.positiveInteger("horizon", 20));
  const double dt = table.positiveNumber("dt", c.dt);
  formulations::QlpvMpcSettings s;
  s.mode = table.choice("mode", {"converged", "rti"}, "converged") == "rti"
               ? formulations::SchedulingMode::RealTimeIteration
               : formulations::SchedulingMode::Converged;
  s.tolerance = table.positiveNumber("tolerance", s.tolerance);
  s.max_iterations = static_cast<int>(table.positiveInteger("max_iterations", s.max_iterations));
  s.scheduling_point = table.choice("scheduling", {"start", "midpoint"}, "start") == "midpoint"
                           ? formulations::SchedulingPoint::Midpoint
                           : formulations::SchedulingPoint::Start;
  s.threads = static_cast<int>(table.positiveInteger("threads", s.threads));
  Rk4Settings rk4;
  rk4.substeps = static_cast<int>(table.positiveInteger("rk4_substeps", rk4.substeps));
  readQpSettings(table, s.qp, s.qp_solver);
  auto problem = trackingProblem(table, c, horizon, dt);
  auto realisation = std::make_unique<LinearisedQlpv>(c.model, rk4Integrator(rk4));
  auto mpc = std::make_unique<formulations::QlpvMpcController>(c.name, *problem, *realisation, s);
  return std::make_unique<OwningController>(std::move(mpc), std::move(problem),
                                            std::move(realisation));
}

/// Direct multiple shooting on any model: Ipopt or NLopt (SLSQP), RK4 or CVODES.
// CVODES for the dms type: CvodeSettings' defaults (BDF, Newton) at rtol 1e-8, atol 1e-10.
solvers::CvodeSettings dmsCvodesDefaults() {
  solvers::CvodeSettings s;
  s.rtol = 1e-8;
  s.atol = 1e-10;
  return s;
}

std::unique_ptr<Controller> makeDms(ConfigNode& table, const ControllerContext& c) {
  const int horizon = static_cast<int>(table.positiveInteger("horizon", 20));
  const double dt = table.positiveNumber("dt", c.dt);
  formulations::MultipleShootingMpcSettings mpc;
  mpc.warm_start = table.boolean("warm_start", mpc.warm_start);
  const std::string hessian = table.choice(
      "hessian", {"finite_difference", "gauss_newton", "limited_memory"}, "finite_difference");
  mpc.shooting.finite_difference_hessian = hessian != "limited_memory";
  mpc.shooting.constraint_curvature = hessian == "finite_difference";

  const std::string integrator = table.choice("integrator", {"rk4", "cvodes"}, "rk4");
  Rk4Settings rk4;
  rk4.substeps = static_cast<int>(table.positiveInteger("rk4_substeps", rk4.substeps));
  const solvers::CvodeSettings cvodes = readCvodesSettings(table, dmsCvodesDefaults());
  mpc.shooting.threads = static_cast<int>(table.positiveInteger("threads", mpc.shooting.threads));
  IntegratorFactory make_integrator;
  try {
    make_integrator =
        integrator == "cvodes" ? solvers::cvodesIntegrator(cvodes) : rk4Integrator(rk4);
  } catch (const Error& e) {
    throw table.error("integrator", e.what());  // a build without SUNDIALS
  }

  const std::string solver = table.choice("solver", {"ipopt", "nlopt"}, "ipopt");
  const double tolerance = table.positiveNumber("tolerance", 1e-8);
  const int max_iterations = static_cast<int>(table.positiveInteger("max_iterations", 200));
  std::unique_ptr<NlpSolver> cold;
  std::unique_ptr<NlpSolver> warm;
  // [controllers.X.ipopt]: any Ipopt option under its Ipopt name, with Ipopt's type; applied
  // after the keys above. ipopt_options_file: an Ipopt options file (relative to this file).
  ConfigNode ipopt_table = table.optionalTable("ipopt");
  std::vector<solvers::IpoptOption> ipopt_options;
  for (const std::string& name : solvers::ipoptOptionNames()) {
    if (!ipopt_table.has(name)) continue;
    switch (solvers::ipoptOptionType(name)) {
      case solvers::IpoptOptionType::Number:
        ipopt_options.push_back({name, ipopt_table.number(name)});
        break;
      case solvers::IpoptOptionType::Integer:
        ipopt_options.push_back({name, ipopt_table.integer(name, 0, std::numeric_limits<int>::min(),
                                                           std::numeric_limits<int>::max())});
        break;
      case solvers::IpoptOptionType::String:
        ipopt_options.push_back({name, ipopt_table.string(name)});
        break;
    }
  }
  try {
    ipopt_table.finish();
  } catch (const Error& e) {
    // The list of expected keys would be every Ipopt option: say what they are instead.
    std::string m = e.what();
    m = m.substr(0, m.find(" (expected one of"));
    throw Error(m +
                ": Ipopt has no option of that name (the keys of this table are Ipopt's "
                "option names, e.g. tol, mu_strategy, nlp_scaling_method)");
  }
  std::string ipopt_file = table.string("ipopt_options_file", "");
  if (!ipopt_file.empty() && std::filesystem::path(ipopt_file).is_relative()) {
    ipopt_file = (std::filesystem::path(table.file()).parent_path() / ipopt_file).string();
  }
  // [controllers.X.nlopt]: the algorithm (any NLopt name) and NLopt's stopping rules.
  ConfigNode nlopt_table = table.optionalTable("nlopt");
  solvers::NloptSettings ns;
  ns.relative_f_tolerance = tolerance;
  ns.relative_x_tolerance = tolerance;
  ns.max_evaluations = max_iterations;
  ns.algorithm_name = nlopt_table.string("algorithm", "");
  ns.relative_x_tolerance = nlopt_table.nonNegativeNumber("xtol_rel", ns.relative_x_tolerance);
  ns.relative_f_tolerance = nlopt_table.nonNegativeNumber("ftol_rel", ns.relative_f_tolerance);
  ns.absolute_x_tolerance = nlopt_table.nonNegativeNumber("xtol_abs", ns.absolute_x_tolerance);
  ns.absolute_f_tolerance = nlopt_table.nonNegativeNumber("ftol_abs", ns.absolute_f_tolerance);
  ns.stop_value = nlopt_table.number("stopval", ns.stop_value);
  ns.max_evaluations = static_cast<int>(nlopt_table.positiveInteger("maxeval", ns.max_evaluations));
  ns.max_time = nlopt_table.nonNegativeNumber("maxtime", ns.max_time);
  ns.constraint_tolerance =
      nlopt_table.positiveNumber("constraint_tolerance", ns.constraint_tolerance);
  nlopt_table.finish();
  if (solver == "ipopt") {
    solvers::IpoptSettings is;
    is.tolerance = tolerance;
    is.constraint_tolerance = tolerance;
    is.max_iterations = max_iterations;
    is.options = ipopt_options;
    is.options_file = ipopt_file;
    solvers::IpoptSettings ws = is;
    ws.warm_start = true;
    ws.mu_init = table.positiveNumber("warm_start_mu", 1e-6);
    try {
      cold = std::make_unique<solvers::IpoptSolver>(is);
      warm = std::make_unique<solvers::IpoptSolver>(ws);
    } catch (const Error& e) {
      throw table.error(ipopt_options.empty() ? "ipopt_options_file" : "ipopt", e.what());
    }
  } else {
    try {
      cold = std::make_unique<solvers::NloptSolver>(ns);
    } catch (const Error& e) {
      throw table.error("nlopt", e.what());
    }
  }
  auto problem = trackingProblem(table, c, horizon, dt);
  auto controller = std::make_unique<formulations::MultipleShootingController>(
      c.name, *problem, std::move(cold), mpc, std::move(make_integrator), std::move(warm));
  return std::make_unique<OwningController>(std::move(controller), std::move(problem));
}

constexpr const char* kWeightsHelp =
    "[controllers.weights] q = [nx numbers >= 0] (required), r = [nu numbers > 0] (required),\n"
    "                      q_terminal = [nx numbers >= 0] (default q)\n";
constexpr const char* kBoundsHelp =
    "[controllers.bounds]  input_lower, input_upper = [nu numbers, -inf/inf allowed] (default:\n"
    "                      the model's actuator limits; given ones are intersected with them),\n"
    "                      state_lower, state_upper = [nx numbers, -inf/inf allowed] (default:\n"
    "                      the model's state limits, e.g. a URDF's joint limits; none otherwise)\n";

}  // namespace

solvers::CvodeSettings readCvodesSettings(ConfigNode& table, solvers::CvodeSettings s) {
  using solvers::CvodeCorrector;
  using solvers::CvodeMethod;
  s.rtol = table.positiveNumber("rtol", s.rtol);
  s.atol = table.positiveNumber("atol", s.atol);
  const std::string method =
      table.choice("method", {"bdf", "adams"}, s.method == CvodeMethod::Bdf ? "bdf" : "adams");
  s.method = method == "bdf" ? CvodeMethod::Bdf : CvodeMethod::Adams;
  const std::string corrector =
      table.choice("corrector", {"newton", "fixed_point"},
                   s.corrector == CvodeCorrector::Newton ? "newton" : "fixed_point");
  s.corrector = corrector == "newton" ? CvodeCorrector::Newton : CvodeCorrector::FixedPoint;
  s.sensitivity_error_control =
      table.boolean("sensitivity_error_control", s.sensitivity_error_control);
  // Either key selects scalar tolerances for the sensitivities' error test (the other keeps its
  // default); without them the sensitivities are measured with the state's rtol and atol.
  if (table.has("sensitivity_rtol") || table.has("sensitivity_atol")) {
    s.sensitivity_tolerances = solvers::SensitivityTolerances::Scalar;
    s.sensitivity_rtol = table.positiveNumber("sensitivity_rtol", s.sensitivity_rtol);
    s.sensitivity_atol = table.positiveNumber("sensitivity_atol", s.sensitivity_atol);
  }
  return s;
}

void readQpSettings(ConfigNode& table, solvers::QpSettings& qp,
                    solvers::LtvQpSolverFactory& qp_solver) {
  const std::string backend = table.choice("qp_solver", {"riccati", "sparse_kkt"}, "riccati");
  try {
    qp_solver = backend == "sparse_kkt" ? solvers::sparseKktIpmSolverFactory()
                                        : solvers::riccatiIpmSolverFactory();
  } catch (const Error& e) {
    throw table.error("qp_solver", e.what());  // a build without SuiteSparse
  }
  ConfigNode node = table.optionalTable("qp");
  qp.max_iterations = static_cast<int>(node.positiveInteger("max_iterations", qp.max_iterations));
  qp.tol_stationarity = node.positiveNumber("tol_stationarity", qp.tol_stationarity);
  qp.tol_primal = node.positiveNumber("tol_primal", qp.tol_primal);
  qp.tol_complementarity = node.positiveNumber("tol_complementarity", qp.tol_complementarity);
  qp.warm_start = node.boolean("warm_start", qp.warm_start);
  qp.warm_start_push = node.positiveNumber("warm_start_push", qp.warm_start_push);
  qp.try_unconstrained = node.boolean("try_unconstrained", qp.try_unconstrained);
  qp.try_active_set = node.boolean("try_active_set", qp.try_active_set);
  node.finish();
}

std::string qpSettingsHelp(const solvers::QpSettings& d) {
  std::ostringstream os;
  os << "qp_solver = \"riccati\" | \"sparse_kkt\" (the structured Riccati interior point, or the\n"
     << "            sparse KKT one on SuiteSparse; the same QP)\n"
     << "[controllers.qp] max_iterations = " << d.max_iterations
     << ", tol_stationarity = " << d.tol_stationarity << ", tol_primal = " << d.tol_primal << ",\n"
     << "                 tol_complementarity = " << d.tol_complementarity
     << ", warm_start = " << (d.warm_start ? "true" : "false")
     << ", warm_start_push = " << d.warm_start_push << ",\n"
     << "                 try_unconstrained = " << (d.try_unconstrained ? "true" : "false")
     << ", try_active_set = " << (d.try_active_set ? "true" : "false") << "\n";
  return os.str();
}

std::string cvodesSettingsHelp(const solvers::CvodeSettings& d) {
  const bool bdf = d.method == solvers::CvodeMethod::Bdf;
  const bool newton = d.corrector == solvers::CvodeCorrector::Newton;
  std::ostringstream os;
  os << "CVODES: rtol = " << d.rtol << ", atol = " << d.atol
     << ", method = " << (bdf ? "\"bdf\" | \"adams\"" : "\"adams\" | \"bdf\"") << ", corrector = "
     << (newton ? "\"newton\" | \"fixed_point\"" : "\"fixed_point\" | \"newton\"")
     << ",\n        sensitivity_error_control = "
     << (d.sensitivity_error_control ? "true" : "false")
     << ",\n        sensitivity_rtol, sensitivity_atol = ";
  if (d.sensitivity_tolerances == solvers::SensitivityTolerances::Scalar) {
    os << d.sensitivity_rtol << ", " << d.sensitivity_atol;
  } else {
    os << "the state's rtol and atol";
  }
  os << " (the sensitivities' error test)\n";
  return os.str();
}

void addBuiltinTypes(ExperimentRegistry& r) {
  const std::string limits =
      "input_lower, input_upper = [nu numbers, -inf/inf allowed]  actuator limits (none)\n";
  r.addModel("double_integrator", makeDoubleIntegrator,
             "x = (position, velocity), u = (force)\nmass = 1.0\n" + limits);
  r.addModel("cart_pole", makeCartPole,
             "x = (cart position, pole angle, cart velocity, pole rate), u = (cart force)\n"
             "cart_mass = 1.0, pole_mass = 0.1, pole_length = 0.5, gravity = 9.81\n" +
                 limits);
  r.addModel("urdf", makeUrdf,
             "a fixed-base robot from its URDF: x = (q, qdot) of its moving joints, u = their\n"
             "torques (N m; N for prismatic joints); actuator limits: the joints' effort limits\n"
             "file = \"robot.urdf\" (required; also looked up among the shipped robots:\n"
             "       mini_ssrms.urdf, two_link_arm.urdf), joints = [names] (all moving joints),\n"
             "gravity = [0, 0, -9.81], ignore_transmissions = false\n");
  r.addReference("constant", makeConstantReference,
                 "x = [nx numbers] (zeros), u = [nu numbers] (zeros)\n");
  addReferenceTypes(r);  // waypoints, csv, step, sinusoid, optimal (references.hpp)
  r.addController(
      "lqr", makeLqr,
      std::string("LQR about the reference at t = 0 (exact zero-order hold over dt)\n") +
          kWeightsHelp +
          "clip_to_limits = true when the model has actuator limits (LqrSettings::saturate: the\n"
          "                 law is clipped to them)\n"
          "[controllers.settings] infinite_horizon = true, horizon = 100,\n"
          "                       dare_max_iterations = 100, dare_tolerance = 1e-13\n");
  r.addController(
      "qlpv_nmpc", makeQlpvNmpc,
      std::string("quasi-LPV NMPC with the linearised realisation (docs/qlpv_mpc.md)\n"
                  "horizon = 20, dt = the experiment's, mode = \"converged\" | \"rti\",\n"
                  "tolerance = 1e-6, max_iterations = 10, scheduling = \"start\" | \"midpoint\",\n"
                  "rk4_substeps = 1, threads = 1 (stages discretised in parallel)\n") +
          kWeightsHelp + kBoundsHelp + qpSettingsHelp(formulations::QlpvMpcSettings{}.qp));
  r.addController(
      "dms", makeDms,
      std::string(
          "direct multiple shooting MPC (docs/nlp.md)\n"
          "horizon = 20, dt = the experiment's, solver = \"ipopt\" | \"nlopt\",\n"
          "integrator = \"rk4\" | \"cvodes\", rk4_substeps = 1, threads = 1 (integrating the\n"
          "intervals in parallel),\n"
          "hessian = \"finite_difference\" | \"gauss_newton\" | \"limited_memory\",\n"
          "tolerance = 1e-8, max_iterations = 200 (NLopt: evaluations), warm_start = true,\n"
          "warm_start_mu = 1e-6 (Ipopt), ipopt_options_file = \"\" (an Ipopt options file)\n"
          "[controllers.ipopt] any Ipopt option by its name and type (tol = 1e-9,\n"
          "                    mu_strategy = \"adaptive\", ...), after the keys above\n"
          "[controllers.nlopt] algorithm = \"LD_SLSQP\" (any NLopt name), xtol_rel, ftol_rel,\n"
          "                    xtol_abs, ftol_abs, stopval, maxeval, maxtime, "
          "constraint_tolerance\n") +
          cvodesSettingsHelp(dmsCvodesDefaults()) + kWeightsHelp + kBoundsHelp);
  addDumpAttachment(r);
}

ExperimentRegistry builtinRegistry() {
  ExperimentRegistry registry;
  addBuiltinTypes(registry);
  return registry;
}

}  // namespace octane::experiments
