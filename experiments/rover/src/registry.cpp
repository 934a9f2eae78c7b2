#include "octane/experiments/rover/registry.hpp"

#include <algorithm>
#include <array>
#include <map>
#include <numbers>

#include "octane/core/error.hpp"
#include "octane/core/rk4.hpp"
#include "octane/experiments/builtin/builtin_types.hpp"
#include "octane/experiments/rover/analysis.hpp"
#include "octane/experiments/rover/qlpv_mpc.hpp"
#include "octane/experiments/rover/dms.hpp"
#include "octane/experiments/rover/allocation.hpp"
#include "octane/experiments/rover/stage1.hpp"
#include "octane/experiments/rover/system.hpp"
#include "octane/solvers/sundials/cvode_integrator.hpp"

namespace octane::experiments {

namespace {

const RoverSystem& roverModel(const ContinuousDynamics& model, const std::string& what) {
  const auto* rover = dynamic_cast<const RoverSystem*>(&model);
  if (rover == nullptr) {
    throw Error(what + " needs [model] type = \"rover_system\", got a model named '" +
                model.name() + "'");
  }
  return *rover;
}

const RoverReference& roverReference(const ReferenceTrajectory& reference,
                                     const std::string& what) {
  const auto* r = dynamic_cast<const RoverReference*>(&reference);
  if (r == nullptr) throw Error(what + " needs [reference] type = \"rover_load\"");
  return *r;
}

// Reads every RoverSystemParameters key present in [model.parameters]; dotted keys are nested
// TOML tables, each read through one node so that finish() rejects unknown entries.
RoverSystemParameters readParameters(ConfigNode& table) {
  RoverSystemParameters p;
  std::map<std::string, ConfigNode> nodes;
  nodes.emplace("", table.optionalTable("parameters"));
  for (const std::string& key : p.keys()) {
    std::string prefix;
    std::size_t start = 0;
    for (std::size_t dot = key.find('.'); dot != std::string::npos; dot = key.find('.', start)) {
      const std::string part = key.substr(start, dot - start);
      const std::string path = prefix.empty() ? part : prefix + "." + part;
      if (nodes.find(path) == nodes.end())
        nodes.emplace(path, nodes.at(prefix).optionalTable(part));
      prefix = path;
      start = dot + 1;
    }
    ConfigNode& node = nodes.at(prefix);
    const std::string leaf = key.substr(start);
    if (node.has(leaf)) p.set(key, node.number(leaf));
  }
  for (auto it = nodes.rbegin(); it != nodes.rend(); ++it) it->second.finish();
  return p;
}

ModelInstance makeRoverSystem(ConfigNode& table) {
  const RoverSystemParameters p = readParameters(table);
  auto model = std::make_unique<RoverSystem>(p);
  ModelInstance m;
  for (int i = 0; i < 2; ++i) {
    for (const char* unit : {"m", "m", "rad"}) m.state_units.emplace_back(unit);
    for (int j = 0; j < 7; ++j) m.state_units.emplace_back("rad");
  }
  for (int i = 0; i < 20; ++i)
    m.state_units.push_back(m.state_units[static_cast<std::size_t>(i)] + "/s");
  for (int i = 0; i < 2; ++i) {
    for (const char* unit : {"N", "N", "N m"}) m.input_units.emplace_back(unit);
    for (int j = 0; j < 7; ++j) m.input_units.emplace_back("N m");
  }
  const RoverSystem* rover = model.get();
  const Eigen::Matrix<double, 4, 3> torque_map = rover->arm(0).drive().torqueMap();
  const std::array<double, 7> joint = p.joint_torque_limit;
  const double wheel = p.wheel_torque_limit;
  m.saturate = [torque_map, joint, wheel](VectorRef u) {
    for (int i = 0; i < 2; ++i) {
      for (int j = 0; j < 7; ++j) {
        const double lim = joint[static_cast<std::size_t>(j)];
        u(RoverSystem::jointTorque(i, j)) =
            std::clamp(u(RoverSystem::jointTorque(i, j)), -lim, lim);
      }
      const Eigen::Vector3d M = u.segment<3>(RoverSystem::roverWrench(i, 0));
      const double peak = (torque_map * M).cwiseAbs().maxCoeff();
      if (peak > wheel) u.segment<3>(RoverSystem::roverWrench(i, 0)) *= wheel / peak;
    }
  };
  m.model = std::move(model);
  return m;
}

std::unique_ptr<ReferenceTrajectory> makeRoverLoadReference(ConfigNode& table,
                                                            const ContinuousDynamics& model) {
  const RoverSystem& rover = roverModel(model, "reference type \"rover_load\"");
  RoverReferenceSettings s;
  constexpr double deg = std::numbers::pi / 180.0;
  const Vector3 translation = s.load.translation;
  s.load.translation = table.vector("translation", 3, translation);
  const Vector3 euler_deg = s.load.euler_zyx / deg;
  s.load.euler_zyx = table.vector("rotation_zyx_deg", 3, euler_deg) * deg;
  s.load.move_duration = table.positiveNumber("move_duration", s.load.move_duration);
  s.load.hold_duration = table.nonNegativeNumber("hold_duration", s.load.hold_duration);
  s.step = table.positiveNumber("step", s.step);
  s.clik_gain = table.nonNegativeNumber("clik_gain", s.clik_gain);
  // The load reference starts at the model's nominal load pose.
  s.load.nominal.p = rover.parameters().load_position;
  return std::make_unique<RoverReference>(rover, s);
}

Matrix ikWeight(ConfigNode& ik) {
  const double rover_w = ik.positiveNumber("rover_weight", 1.0);
  const double joint_w = ik.positiveNumber("joint_weight", 1.0);
  Vector w(10);
  w.head<3>().setConstant(rover_w);
  w.tail<7>().setConstant(joint_w);
  return w.asDiagonal();
}

RoverAllocationWeights readEffortWeights(ConfigNode& table) {
  RoverAllocationWeights w;
  ConfigNode weights = table.optionalTable("weights");
  w.contact_moment = weights.positiveNumber("contact_moment", w.contact_moment);
  w.contact_force = weights.positiveNumber("contact_force", w.contact_force);
  w.rover_force = weights.positiveNumber("rover_force", w.rover_force);
  w.rover_moment = weights.positiveNumber("rover_moment", w.rover_moment);
  const Vector joint = weights.vector("joint", 7, Vector::Ones(7));
  for (int j = 0; j < 7; ++j) {
    if (!(joint(j) > 0.0)) throw weights.error("joint", "expected 7 weights > 0");
    w.joint[static_cast<std::size_t>(j)] = joint(j);
  }
  weights.finish();
  return w;
}

// [controllers.impedance] and [controllers.ik]: stage 1 of the two-stage controllers (and of the
// NMPC's OCA-box fallback).
RoverStage1Settings readStage1(ConfigNode& table) {
  RoverStage1Settings s;
  ConfigNode impedance = table.optionalTable("impedance");
  const double inertia = impedance.positiveNumber("inertia", 1.0);
  const double damping = impedance.positiveNumber("damping", 20.0);
  const double stiffness = impedance.positiveNumber("stiffness", 100.0);
  s.impedance.M = inertia * Matrix6::Identity();
  s.impedance.B = damping * Matrix6::Identity();
  s.impedance.K = stiffness * Matrix6::Identity();
  s.impedance.feedforward = impedance.boolean("feedforward", true);
  impedance.finish();
  ConfigNode ik = table.optionalTable("ik");
  s.ik.null_space_gain = ik.nonNegativeNumber("null_space_gain", s.ik.null_space_gain);
  s.ik.null_space_damping = ik.boolean("null_space_damping", s.ik.null_space_damping);
  s.ik.singular_threshold = ik.positiveNumber("singular_threshold", s.ik.singular_threshold);
  s.ik.max_damping = ik.positiveNumber("max_damping", s.ik.max_damping);
  s.ik.W = ikWeight(ik);
  ik.finish();
  return s;
}

// joint_torque_limit = [7] and wheel_torque_limit, defaulting to the model's.
void readLimits(ConfigNode& table, const RoverSystem& rover, std::array<double, 7>& joint,
                double& wheel) {
  const auto& p = rover.parameters();
  Vector limits(7);
  for (int j = 0; j < 7; ++j) limits(j) = p.joint_torque_limit[static_cast<std::size_t>(j)];
  const Vector joint_limits = table.vector("joint_torque_limit", 7, limits);
  for (int j = 0; j < 7; ++j) {
    if (!(joint_limits(j) > 0.0)) throw table.error("joint_torque_limit", "expected 7 limits > 0");
    joint[static_cast<std::size_t>(j)] = joint_limits(j);
  }
  wheel = table.positiveNumber("wheel_torque_limit", p.wheel_torque_limit);
}

std::unique_ptr<Controller> makeRoverTwoStage(ConfigNode& table, const ControllerContext& c) {
  const RoverSystem& rover = roverModel(c.model, "controller type \"rover_two_stage\"");
  const auto& reference = roverReference(c.reference, "controller type \"rover_two_stage\"");
  RoverAllocationSettings s;
  const std::string allocator = table.choice("allocator", {"ls", "oca", "oca_box"}, "oca");
  s.allocator = allocator == "ls"    ? RoverAllocator::LeastSquares
                : allocator == "oca" ? RoverAllocator::Oca
                                     : RoverAllocator::OcaBox;
  s.weights = readEffortWeights(table);
  s.stage1 = readStage1(table);
  readLimits(table, rover, s.joint_torque_limit, s.wheel_torque_limit);
  return std::make_unique<RoverAllocationController>(c.name, rover, reference.load(), s);
}

/// The rover problem's keys, shared by rover_qlpv_nmpc and rover_dms: horizon, dt,
/// terminal_scale, [weights_K], the effort weights and the limits.
void readRoverProblem(ConfigNode& table, const ControllerContext& c, const RoverSystem& rover,
                      RoverProblemSettings& p) {
  p.horizon = static_cast<int>(table.positiveInteger("horizon", p.horizon));
  p.dt = table.positiveNumber("dt", c.dt);
  p.terminal_scale = table.nonNegativeNumber("terminal_scale", p.terminal_scale);
  ConfigNode k = table.optionalTable("weights_K");
  p.tracking.rover_position = k.nonNegativeNumber("rover_position", p.tracking.rover_position);
  p.tracking.joint_position = k.nonNegativeNumber("joint_position", p.tracking.joint_position);
  p.tracking.rover_velocity = k.nonNegativeNumber("rover_velocity", p.tracking.rover_velocity);
  p.tracking.joint_velocity = k.nonNegativeNumber("joint_velocity", p.tracking.joint_velocity);
  k.finish();
  p.effort = readEffortWeights(table);
  readLimits(table, rover, p.joint_torque_limit, p.wheel_torque_limit);
}

std::unique_ptr<Controller> makeRoverQlpvNmpc(ConfigNode& table, const ControllerContext& c) {
  const RoverSystem& rover = roverModel(c.model, "controller type \"rover_qlpv_nmpc\"");
  const auto& reference = roverReference(c.reference, "controller type \"rover_qlpv_nmpc\"");
  RoverQlpvMpcSettings s;
  formulations::QlpvMpcSettings& m = s.mpc;
  const std::string mode = table.choice("mode", {"converged", "rti"}, "converged");
  m.mode = mode == "rti" ? RoverSchedulingMode::RealTimeIteration : RoverSchedulingMode::Converged;
  m.tolerance = table.positiveNumber("tolerance", m.tolerance);
  m.max_iterations = static_cast<int>(table.positiveInteger("max_iterations", m.max_iterations));
  const std::string point = table.choice("scheduling", {"midpoint", "start"}, "midpoint");
  m.scheduling_point =
      point == "start" ? RoverSchedulingPoint::Start : RoverSchedulingPoint::Midpoint;
  m.threads = static_cast<int>(table.positiveInteger("threads", m.threads));
  readRoverProblem(table, c, rover, s.problem);
  readQpSettings(table, m.qp, m.qp_solver);
  s.fallback_stage1 = readStage1(table);
  return std::make_unique<RoverQlpvMpcController>(c.name, rover, reference, s);
}

// DMS-Ipopt (docs/dms_rover.md): the qLPV-NMPC's cost and limits (same keys as
// rover_qlpv_nmpc) on the nonlinear model by multiple shooting.
std::unique_ptr<Controller> makeRoverDms(ConfigNode& table, const ControllerContext& c) {
  const RoverSystem& rover = roverModel(c.model, "controller type \"rover_dms\"");
  (void)roverReference(c.reference, "controller type \"rover_dms\"");
  RoverDmsSettings s;
  readRoverProblem(table, c, rover, s.cost);
  auto& shooting = s.mpc.shooting;
  const std::string integrator = table.choice("integrator", {"cvodes", "rk4"}, "cvodes");
  Rk4Settings rk4;
  rk4.substeps = static_cast<int>(table.positiveInteger("rk4_substeps", rk4.substeps));
  const solvers::CvodeSettings cvodes =
      readCvodesSettings(table, RoverDmsSettings::defaultCvodes());
  try {
    s.integrator = integrator == "rk4" ? rk4Integrator(rk4) : solvers::cvodesIntegrator(cvodes);
  } catch (const Error& e) {
    throw table.error("integrator", e.what());  // a build without SUNDIALS
  }
  shooting.threads = static_cast<int>(table.positiveInteger("threads", shooting.threads));
  const std::string hessian =
      table.choice("hessian", {"finite_difference", "gauss_newton", "limited_memory"},
                   shooting.constraint_curvature ? "finite_difference" : "gauss_newton");
  shooting.finite_difference_hessian = hessian != "limited_memory";
  shooting.constraint_curvature = hessian == "finite_difference";
  s.tolerance = table.positiveNumber("tolerance", s.tolerance);
  s.max_iterations = static_cast<int>(table.positiveInteger("max_iterations", s.max_iterations));
  s.mpc.warm_start = table.boolean("warm_start", s.mpc.warm_start);
  s.warm_start_mu = table.positiveNumber("warm_start_mu", s.warm_start_mu);
  return std::make_unique<RoverDmsController>(c.name, rover, s);
}

Analysis makeRoverAnalysis(const ContinuousDynamics& model, const ReferenceTrajectory& reference) {
  const RoverSystem& rover = roverModel(model, "the rover analysis");
  const auto& ref = roverReference(reference, "the rover analysis");
  const RoverLimits limits = RoverLimits::from(rover.parameters());
  Analysis a;
  a.run = [&rover, &ref, limits](const RunRecord& record, const std::filesystem::path& dir) {
    AnalysisResult r;
    const RoverSignals signals = computeRoverSignals(rover, ref.load(), record);
    const auto path = dir / "signals.csv";
    writeRoverSignalsCsv(signals, path);
    r.files.push_back(path);
    r.metrics = roverMetrics(signals, record, limits);
    return r;
  };
  // The metric keys, from a one-step record at the reference's initial state.
  RunRecord probe;
  probe.controller = "probe";
  probe.state_names = model.stateNames();
  probe.input_names = model.inputNames();
  probe.dt = 0.01;
  probe.t = Vector::LinSpaced(2, 0.0, 0.01);
  probe.x = Matrix::Zero(40, 2);
  probe.x_ref = Matrix::Zero(40, 2);
  Vector x(40), u(20);
  ref.evaluate(0.0, x, u);
  probe.x.col(0) = x;
  probe.x.col(1) = x;
  probe.u = Matrix::Zero(20, 1);
  probe.u_ref = Matrix::Zero(20, 1);
  probe.stats.resize(1);
  probe.compute_time = Vector::Zero(1);
  a.metrics = roverMetrics(computeRoverSignals(rover, ref.load(), probe), probe, limits);
  return a;
}

}  // namespace

void addRoverTypes(ExperimentRegistry& registry) {
  const std::string weights =
      "[controllers.weights] contact_moment, contact_force, rover_force, rover_moment = 1.0,\n"
      "                      joint = [7 numbers] (ones): H over S = (Q, M, tau)\n";
  const std::string limits =
      "joint_torque_limit = [7 numbers], wheel_torque_limit (default: the model's)\n";
  const std::string stage1 =
      "[controllers.impedance] inertia = 1, damping = 20, stiffness = 100, feedforward = true\n"
      "[controllers.ik] null_space_gain, null_space_damping, singular_threshold, max_damping,\n"
      "                 rover_weight = 1, joint_weight = 1\n";
  const std::string nmpc_cost =
      "horizon, dt = the experiment's, terminal_scale (terminal weight / K)\n"
      "[controllers.weights_K] rover_position = 1e10, joint_position = 1e10,\n"
      "                        rover_velocity = 1e6, joint_velocity = 1e6\n";
  registry.addModel("rover_system", makeRoverSystem,
                    "the paper's two rovers with 7-DOF arms holding one load (docs/system.md);\n"
                    "nx = 40, nu = 20; its actuator limits come from its parameters\n"
                    "[model.parameters] any RoverSystemParameters key as a dotted key,\n"
                    "                   e.g. load.mass = 25.0, limits.joint3_torque = 300.0\n");
  registry.addReference("rover_load", makeRoverLoadReference,
                        "stage 1's load reference and reference states (docs/stage1.md)\n"
                        "translation = [1.0, 0.5, 0.2], rotation_zyx_deg = [20, 0, 5],\n"
                        "move_duration = 8.0, hold_duration = 2.0, step = 1e-3, clik_gain\n");
  registry.addController("rover_two_stage", makeRoverTwoStage,
                         "the paper's two-stage controller (docs/two_stage.md)\n"
                         "allocator = \"ls\" | \"oca\" | \"oca_box\" (oca)\n" +
                             weights + limits + stage1);
  registry.addController(
      "rover_qlpv_nmpc", makeRoverQlpvNmpc,
      "the paper's qLPV-NMPC with the exact realisation (docs/qlpv_mpc.md)\n" + nmpc_cost +
          "mode = \"converged\" | \"rti\", tolerance = 1e-6, max_iterations = 10,\n"
          "scheduling = \"midpoint\" | \"start\",\n"
          "threads = 1 (stages discretised in parallel)\n" +
          weights + limits + qpSettingsHelp(RoverQlpvMpcSettings{}.mpc.qp) + stage1 +
          "(impedance and ik: stage 1 of the OCA-box fallback)\n");
  registry.addController(
      "rover_dms", makeRoverDms,
      "DMS-Ipopt on the rover problem (docs/dms_rover.md)\n" + nmpc_cost + weights + limits +
          "integrator = \"cvodes\" | \"rk4\", rk4_substeps = 1, threads = 1,\n"
          "hessian = \"gauss_newton\" | \"finite_difference\" | \"limited_memory\",\n"
          "tolerance = 1e-6, max_iterations = 200, warm_start = true, warm_start_mu = 1e-9\n" +
          cvodesSettingsHelp(RoverDmsSettings::defaultCvodes()));
  registry.addAnalysis("rover_system", makeRoverAnalysis);
}

}  // namespace octane::experiments
