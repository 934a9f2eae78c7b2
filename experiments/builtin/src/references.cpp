#include "octane/experiments/builtin/references.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

#include "octane/core/constraint.hpp"
#include "octane/core/cost.hpp"
#include "octane/core/error.hpp"
#include "octane/core/problem.hpp"
#include "octane/core/rk4.hpp"
#include "octane/core/trajectory_reference.hpp"
#include "octane/formulations/multiple_shooting/multiple_shooting_nlp.hpp"
#include "octane/solvers/ipopt/ipopt_solver.hpp"
#include "octane/solvers/sundials/cvode_integrator.hpp"
#include "octane/experiments/harness/files.hpp"

namespace octane::experiments {

namespace {

namespace fs = std::filesystem;

std::string str(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

/// velocities = "given" | "derived": the number of entries a state signal has.
Velocities readVelocities(ConfigNode& t, const ContinuousDynamics& model, int& entries) {
  const bool derived = t.choice("velocities", {"given", "derived"}, "given") == "derived";
  if (derived && model.nx() % 2 != 0) {
    std::string m = "expected \"given\": derived velocities need a state x = (q, dq/dt) of even ";
    m += "size, model '";
    m += model.name();
    m += "' has ";
    m += std::to_string(model.nx());
    m += " states";
    throw t.error("velocities", m);
  }
  entries = derived ? model.nx() / 2 : model.nx();
  return derived ? Velocities::Derived : Velocities::Given;
}

/// A number for every entry, or one number for all.
Vector numberOrVector(ConfigNode& t, const std::string& key, int size, const Vector& fallback) {
  if (!t.has(key)) {
    (void)t.vector(key, size, fallback);  // registers the key
    return fallback;
  }
  double v = 0.0;
  bool scalar = false;
  try {
    v = t.number(key);
    scalar = true;
  } catch (const Error&) {
    // Not a number: an array of `size` numbers (whose message names the key otherwise).
  }
  if (!scalar) return t.vector(key, size);
  if (!std::isfinite(v)) throw t.error(key, "expected a finite number");
  return Vector::Constant(size, v);
}

/// The grid of the inverse-dynamics feed-forward on [t0, t1]: the experiment's dt, at most
/// kMaxFeedForwardSamples points.
Vector feedForwardGrid(double t0, double t1, double dt) {
  if (!(t1 > t0)) t1 = t0 + dt;
  return uniformGrid(t0, t1, dt, kMaxFeedForwardSamples);
}

/// The reference of a state signal and the inputs: the given input signal, or by the rule
/// inputs = "zero" | "inverse_dynamics" (on `grid`, computed here, at load).
std::unique_ptr<ReferenceTrajectory> withInputs(
    ConfigNode& t, const ReferenceContext& c, std::shared_ptr<const TimeSignal> states,
    Velocities velocities, std::shared_ptr<const TimeSignal> inputs, const std::string& inputs_key,
    const std::function<Vector()>& grid, Interpolation grid_interpolation) {
  const ContinuousDynamics& model = c.model;
  const bool inverse =
      t.choice("inputs", {"zero", "inverse_dynamics"}, "zero") == "inverse_dynamics";
  if (inverse && inputs) {
    throw t.error("inputs",
                  "expected no inputs = \"inverse_dynamics\" when the reference gives "
                  "its inputs (" +
                      inputs_key + ")");
  }
  auto reference = std::make_unique<SignalReference>(states, velocities, model.nx(), model.nu(),
                                                     std::move(inputs));
  if (!inverse) return reference;
  InverseDynamicsSettings settings;
  settings.interpolation = grid_interpolation;
  std::shared_ptr<const TimeSignal> u;
  try {
    u = inverseDynamicsInputs(model, *reference, grid(), settings);
  } catch (const Error& e) {
    throw t.error("inputs", e.what());
  }
  return std::make_unique<SignalReference>(std::move(states), velocities, model.nx(), model.nu(),
                                           std::move(u));
}

void checkIncreasing(ConfigNode& t, const std::string& key, const Vector& times) {
  for (Eigen::Index k = 1; k < times.size(); ++k) {
    if (!(times[k] > times[k - 1])) {
      throw t.error(key, "expected strictly increasing times, but entry " + std::to_string(k) +
                             " (" + str(times[k]) + ") is not after entry " +
                             std::to_string(k - 1) + " (" + str(times[k - 1]) + ")");
    }
  }
}

// ---------------------------------------------------------------------------------------------
// waypoints

std::unique_ptr<ReferenceTrajectory> makeWaypoints(ConfigNode& t, const ReferenceContext& c) {
  const ContinuousDynamics& model = c.model;
  int m = 0;
  const Velocities velocities = readVelocities(t, model, m);
  const Vector times = t.vector("times");
  if (times.size() == 0) throw t.error("times", "expected at least one time");
  checkIncreasing(t, "times", times);
  const Eigen::Index K = times.size();
  const Matrix X = t.columns("x", m);
  if (X.cols() != K) {
    throw t.error("x", "expected one state per time (" + std::to_string(K) + "), got " +
                           std::to_string(X.cols()));
  }
  const std::string name =
      t.choice("interpolation", {"linear", "cubic_hermite", "minimum_jerk"}, "linear");
  const Interpolation method = name == "linear"          ? Interpolation::Linear
                               : name == "cubic_hermite" ? Interpolation::CubicHermite
                                                         : Interpolation::MinimumJerk;
  Matrix slopes;
  if (t.has("slopes")) {
    if (method != Interpolation::CubicHermite) {
      throw t.error("slopes", "slopes are for interpolation = \"cubic_hermite\" only");
    }
    slopes = t.columns("slopes", m);
    if (slopes.cols() != K) {
      throw t.error("slopes", "expected one slope per time (" + std::to_string(K) + "), got " +
                                  std::to_string(slopes.cols()));
    }
  }
  std::shared_ptr<const TimeSignal> inputs;
  if (t.has("u")) {
    const Matrix U = t.columns("u", model.nu());
    if (U.cols() != K) {
      throw t.error("u", "expected one input per time (" + std::to_string(K) + "), got " +
                             std::to_string(U.cols()));
    }
    inputs = std::make_shared<KnotInterpolant>(times, U, method);
  }
  auto states = std::make_shared<KnotInterpolant>(times, X, method, slopes);
  return withInputs(
      t, c, states, velocities, inputs, "u",
      [&] { return feedForwardGrid(times[0], times[K - 1], c.dt); }, Interpolation::Linear);
}

// ---------------------------------------------------------------------------------------------
// csv

std::string trimmed(const std::string& s) {
  std::size_t a = 0;
  std::size_t b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

std::unique_ptr<ReferenceTrajectory> makeCsv(ConfigNode& t, const ReferenceContext& c) {
  const ContinuousDynamics& model = c.model;
  const int nx = model.nx();
  const int nu = model.nu();
  const std::string file = t.string("file");
  const std::string name = t.choice("interpolation", {"linear", "cubic_hermite"}, "linear");
  const Interpolation method =
      name == "linear" ? Interpolation::Linear : Interpolation::CubicHermite;
  const fs::path path = fs::path(file).is_absolute() ? fs::path(file) : c.directory / file;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    throw t.error("file", "cannot read " + path.string() +
                              " (no such file; a relative name is relative to the experiment "
                              "file's folder)");
  }
  const std::uintmax_t bytes = fs::file_size(path, ec);
  if (ec || bytes > kMaxReferenceFileSize) {
    throw t.error("file", path.string() + ": " + std::to_string(bytes) + " bytes, more than the " +
                              std::to_string(kMaxReferenceFileSize) +
                              " bytes a reference file may have");
  }
  const std::string text = readTextFile(path);
  // Pre-scan: the number of lines and fields bounds what parseCsv will hold.
  const std::size_t lines = static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
  if (lines > static_cast<std::size_t>(kMaxReferenceRows) + 1) {
    throw t.error("file", path.string() + ": more than " + std::to_string(kMaxReferenceRows) +
                              " rows (the limit of reference files)");
  }
  const std::size_t commas = static_cast<std::size_t>(std::count(text.begin(), text.end(), ','));
  if (commas > (lines + 1) * static_cast<std::size_t>(nx + nu + 1)) {
    throw t.error("file", path.string() + ": more fields than rows of t, " + std::to_string(nx) +
                              " states and " + std::to_string(nu) + " inputs can have");
  }
  const auto rows = parseCsv(text);
  const std::string where = path.filename().string();
  if (rows.empty()) throw t.error("file", where + ": empty file (expected a header row)");
  const auto& header = rows[0];
  // Column j of the file: -1 time, 0..nx-1 a state, nx..nx+nu-1 an input.
  std::vector<int> target(header.size(), -2);
  std::vector<std::string> expected = {"t"};
  for (const auto& n : model.stateNames()) expected.push_back(n);
  for (const auto& n : model.inputNames()) expected.push_back(n);
  std::set<int> seen;
  for (std::size_t j = 0; j < header.size(); ++j) {
    const std::string h = trimmed(header[j]);
    const auto it = std::find(expected.begin(), expected.end(), h);
    if (it == expected.end()) {
      throw t.error(
          "file", where + ": row 1, column " + std::to_string(j + 1) + ": unknown column '" + h +
                      "' (expected t, then the model's state and input names: " + joined(expected) +
                      ")");
    }
    target[j] = static_cast<int>(it - expected.begin()) - 1;
    if (!seen.insert(target[j]).second) {
      throw t.error("file", where + ": row 1: column '" + h + "' appears twice");
    }
  }
  if (target.empty() || target[0] != -1) {
    throw t.error("file", where + ": row 1: expected the first column to be 't'");
  }
  std::vector<std::string> missing;
  for (int i = 0; i < nx; ++i) {
    if (seen.count(i) == 0) missing.push_back(model.stateNames()[static_cast<std::size_t>(i)]);
  }
  if (!missing.empty()) {
    throw t.error("file", where + ": row 1: missing state column(s) " + joined(missing) +
                              " (every state needs a column)");
  }
  bool any_input = false;
  for (int i = 0; i < nu; ++i) any_input = any_input || seen.count(nx + i) > 0;
  const Eigen::Index K = static_cast<Eigen::Index>(rows.size()) - 1;
  if (K < 1) throw t.error("file", where + ": no data rows after the header");
  Vector times(K);
  Matrix X = Matrix::Zero(nx, K);
  Matrix U = Matrix::Zero(nu, K);
  for (Eigen::Index k = 0; k < K; ++k) {
    const auto& row = rows[static_cast<std::size_t>(k + 1)];
    const std::string at = where + ": row " + std::to_string(k + 2);
    if (row.size() != header.size()) {
      throw t.error("file", at + ": expected " + std::to_string(header.size()) + " fields, got " +
                                std::to_string(row.size()));
    }
    for (std::size_t j = 0; j < row.size(); ++j) {
      const std::string field = trimmed(row[j]);
      const std::string column = trimmed(header[j]);
      char* end = nullptr;
      errno = 0;
      const double v = field.empty() ? 0.0 : std::strtod(field.c_str(), &end);
      if (field.empty() || end != field.c_str() + field.size()) {
        throw t.error("file",
                      at + ", column '" + column + "': expected a number, got '" + field + "'");
      }
      if (!std::isfinite(v)) {
        throw t.error("file",
                      at + ", column '" + column + "': expected a finite number, got " + field);
      }
      if (target[j] == -1) {
        if (k > 0 && !(v > times[k - 1])) {
          throw t.error("file", at + ", column 't': expected strictly increasing times, got " +
                                    field + " after " + str(times[k - 1]));
        }
        times[k] = v;
      } else if (target[j] < nx) {
        X(target[j], k) = v;
      } else {
        U(target[j] - nx, k) = v;
      }
    }
  }
  std::shared_ptr<const TimeSignal> inputs;
  if (any_input) inputs = std::make_shared<KnotInterpolant>(times, U, method);
  auto states = std::make_shared<KnotInterpolant>(times, X, method);
  return withInputs(
      t, c, states, Velocities::Given, inputs, "input columns",
      [&] { return feedForwardGrid(times[0], times[K - 1], c.dt); }, Interpolation::Linear);
}

// ---------------------------------------------------------------------------------------------
// step and sinusoid

/// A constant input signal from `u` when given.
std::shared_ptr<const TimeSignal> constantInput(ConfigNode& t, int nu) {
  if (!t.has("u")) {
    (void)t.vector("u", nu, Vector());
    return nullptr;
  }
  const Vector u = t.vector("u", nu);
  return std::make_shared<KnotInterpolant>(Vector::Zero(1), Matrix(u), Interpolation::Linear);
}

std::unique_ptr<ReferenceTrajectory> makeStep(ConfigNode& t, const ReferenceContext& c) {
  int m = 0;
  const Velocities velocities = readVelocities(t, c.model, m);
  const Vector before = t.vector("x0", m, Vector::Zero(m));
  const Vector after = t.vector("x1", m);
  if (!t.has("time"))
    throw t.error("time", "missing: expected the step time (s), a number or " + std::to_string(m) +
                              " numbers");
  const Vector times = numberOrVector(t, "time", m, Vector());
  auto states = std::make_shared<StepSignal>(before, after, times);
  auto inputs = constantInput(t, c.model.nu());
  // The feed-forward of a step: the input holding each piecewise-constant state (held from each
  // switching time on).
  std::vector<double> switches(times.data(), times.data() + times.size());
  std::sort(switches.begin(), switches.end());
  switches.erase(std::unique(switches.begin(), switches.end()), switches.end());
  const auto grid = [&] {
    Vector g(static_cast<Eigen::Index>(switches.size()) + 1);
    g[0] = switches.front() - 1.0;
    for (std::size_t i = 0; i < switches.size(); ++i) {
      g[static_cast<Eigen::Index>(i) + 1] = switches[i];
    }
    return g;
  };
  return withInputs(t, c, states, velocities, inputs, "u", grid, Interpolation::ZeroOrderHold);
}

std::unique_ptr<ReferenceTrajectory> makeSinusoid(ConfigNode& t, const ReferenceContext& c) {
  int m = 0;
  const Velocities velocities = readVelocities(t, c.model, m);
  const Vector offset = numberOrVector(t, "offset", m, Vector::Zero(m));
  if (!t.has("amplitude"))
    throw t.error("amplitude", "missing: expected a number or " + std::to_string(m) + " numbers");
  const Vector amplitude = numberOrVector(t, "amplitude", m, Vector());
  if (!t.has("frequency"))
    throw t.error("frequency",
                  "missing: expected a number (Hz) or " + std::to_string(m) + " numbers");
  const Vector frequency = numberOrVector(t, "frequency", m, Vector());
  if ((frequency.array() < 0.0).any()) throw t.error("frequency", "expected frequencies >= 0 (Hz)");
  const Vector phase = numberOrVector(t, "phase", m, Vector::Zero(m));
  auto states = std::make_shared<SinusoidSignal>(offset, amplitude, frequency, phase);
  auto inputs = constantInput(t, c.model.nu());
  return withInputs(
      t, c, states, velocities, inputs, "u", [&] { return feedForwardGrid(0.0, c.duration, c.dt); },
      Interpolation::Linear);
}

// ---------------------------------------------------------------------------------------------
// optimal

std::unique_ptr<ReferenceTrajectory> makeOptimal(ConfigNode& t, const ReferenceContext& c) {
  const ContinuousDynamics& model = c.model;
  const int nx = model.nx();
  const int nu = model.nu();
  OpenLoopSettings s;
  s.x_goal = t.vector("x", nx, Vector::Zero(nx));
  s.u_goal = t.vector("u", nu, Vector::Zero(nu));
  s.q = t.vector("q", nx);
  s.r = t.vector("r", nu);
  s.q_terminal = t.vector("q_terminal", nx, s.q);
  if ((s.q.array() < 0.0).any()) throw t.error("q", "expected entries >= 0");
  if ((s.q_terminal.array() < 0.0).any()) throw t.error("q_terminal", "expected entries >= 0");
  if (!(s.r.array() > 0.0).all()) throw t.error("r", "expected entries > 0");
  if (t.has("x_start")) {
    s.x_start = t.vector("x_start", nx);
  } else if (c.x0.size() == nx) {
    s.x_start = c.x0;
  } else {
    throw t.error("x_start", "missing: expected the start state x_start = [" + std::to_string(nx) +
                                 " numbers] or [experiment] x0");
  }
  s.duration = c.duration;
  const double samples = std::round(c.duration / c.dt);
  const int default_intervals =
      static_cast<int>(std::clamp(samples, 1.0, static_cast<double>(kMaxOptimalIntervals)));
  s.intervals =
      static_cast<int>(t.integer("intervals", default_intervals, 1, kMaxOptimalIntervals));
  s.integrator = t.choice("integrator", {"rk4", "cvodes"}, "rk4");
  s.rk4_substeps = t.positiveInteger("rk4_substeps", 1);
  s.hessian = t.choice("hessian", {"finite_difference", "gauss_newton", "limited_memory"},
                       "finite_difference");
  s.tolerance = t.positiveNumber("tolerance", s.tolerance);
  s.max_iterations = t.positiveInteger("max_iterations", s.max_iterations);
  s.input_lower = c.input_lower;
  s.input_upper = c.input_upper;
  s.state_lower = c.state_lower;
  s.state_upper = c.state_upper;
  OpenLoopOptimum o;
  try {
    o = solveOpenLoopOptimum(model, s);
  } catch (const Error& e) {
    throw t.error(s.integrator == "cvodes" ? "integrator" : "type", e.what());
  }
  if (!o.success) {
    throw t.error("type",
                  "the open-loop optimum (direct multiple shooting, Ipopt) was not found: "
                  "Ipopt returned " +
                      o.solver_status + " after " + std::to_string(o.iterations) +
                      " iterations (raise max_iterations, change intervals or the "
                      "weights, or check that the goal is reachable within the limits)");
  }
  const int N = s.intervals;
  Vector node_times = Vector::LinSpaced(N + 1, 0.0, N * o.dt);
  auto states = std::make_shared<KnotInterpolant>(node_times, o.X, Interpolation::Linear);
  auto inputs =
      std::make_shared<KnotInterpolant>(node_times.head(N), o.U, Interpolation::ZeroOrderHold);
  return std::make_unique<SignalReference>(states, Velocities::Given, nx, nu, inputs);
}

}  // namespace

OpenLoopOptimum solveOpenLoopOptimum(const ContinuousDynamics& model, const OpenLoopSettings& s) {
  const int nx = model.nx();
  const int nu = model.nu();
  requireSize("open-loop optimum: x_start", s.x_start.size(), nx);
  requireSize("open-loop optimum: x_goal", s.x_goal.size(), nx);
  requireSize("open-loop optimum: u_goal", s.u_goal.size(), nu);
  requireSize("open-loop optimum: q", s.q.size(), nx);
  requireSize("open-loop optimum: r", s.r.size(), nu);
  requireSize("open-loop optimum: q_terminal", s.q_terminal.size(), nx);
  requirePositive("open-loop optimum: duration", s.duration);
  if (s.intervals < 1 || s.intervals > kMaxOptimalIntervals) {
    throw Error("open-loop optimum: expected 1 to " + std::to_string(kMaxOptimalIntervals) +
                " intervals, got " + std::to_string(s.intervals));
  }
  const int N = s.intervals;
  const double h = s.duration / N;
  OptimalControlProblem problem(model, N, h);
  problem.addStageCost(
      std::make_unique<QuadraticStateCost>("state", s.q.asDiagonal().toDenseMatrix(), nu));
  problem.addStageCost(
      std::make_unique<QuadraticInputCost>("input", nx, s.r.asDiagonal().toDenseMatrix()));
  problem.addTerminalCost(std::make_unique<QuadraticStateCost>(
      "terminal", s.q_terminal.asDiagonal().toDenseMatrix(), nu));
  const double inf = std::numeric_limits<double>::infinity();
  if (s.input_lower.size() == nu && s.input_upper.size() == nu &&
      ((s.input_lower.array() > -inf).any() || (s.input_upper.array() < inf).any())) {
    auto term = std::make_unique<InputBounds>("input bounds", nx, s.input_lower, s.input_upper);
    std::vector<std::string> names;
    for (const auto& n : model.inputNames()) names.push_back(n + " limit");
    term->setRowNames(std::move(names));
    problem.addStageConstraint(std::move(term));
  }
  if (s.state_lower.size() == nx && s.state_upper.size() == nx &&
      ((s.state_lower.array() > -inf).any() || (s.state_upper.array() < inf).any())) {
    auto term = std::make_unique<StateBounds>("state bounds", s.state_lower, s.state_upper, nu);
    std::vector<std::string> names;
    for (const auto& n : model.stateNames()) names.push_back(n + " bound");
    term->setRowNames(std::move(names));
    problem.addStageConstraint(std::move(term));
  }
  formulations::MultipleShootingSettings ms;
  ms.finite_difference_hessian = s.hessian != "limited_memory";
  ms.constraint_curvature = s.hessian == "finite_difference";
  IntegratorFactory integrator;
  if (s.integrator == "cvodes") {
    solvers::CvodeSettings cv;
    cv.rtol = 1e-10;
    cv.atol = 1e-12;
    integrator = solvers::cvodesIntegrator(cv);
  } else {
    Rk4Settings rk4;
    rk4.substeps = s.rk4_substeps;
    integrator = rk4Integrator(rk4);
  }
  formulations::MultipleShootingNlp nlp(problem, ms, std::move(integrator));
  nlp.setReferences(s.x_goal, s.u_goal);
  Matrix X(nx, N + 1);
  for (int k = 0; k <= N; ++k) {
    const double a = static_cast<double>(k) / N;
    X.col(k) = (1.0 - a) * s.x_start + a * s.x_goal;
  }
  Matrix U = s.u_goal.replicate(1, N);
  if (s.input_lower.size() == nu && s.input_upper.size() == nu) {
    for (int k = 0; k < N; ++k) {
      U.col(k) = U.col(k).cwiseMax(s.input_lower).cwiseMin(s.input_upper);
    }
  }
  nlp.setInitialTrajectory(X, U);
  nlp.setInitialState(s.x_start);
  solvers::IpoptSettings is;
  is.tolerance = s.tolerance;
  is.constraint_tolerance = s.tolerance;
  is.max_iterations = s.max_iterations;
  solvers::IpoptSolver solver(is);
  const NlpResult result = solver.solve(nlp);
  OpenLoopOptimum o;
  o.success = result.status == SolveStatus::Success;
  o.solver_status = result.solver_status;
  o.iterations = result.iterations;
  o.objective = result.objective;
  o.dt = h;
  o.X = nlp.states(result.x);
  o.U = nlp.inputs(result.x);
  if (!o.X.allFinite() || !o.U.allFinite()) o.success = false;
  return o;
}

void addReferenceTypes(ExperimentRegistry& r) {
  const std::string inputs =
      "inputs = \"zero\" | \"inverse_dynamics\" (without given inputs: u_ref zero, or the input\n"
      "         minimising |f(x_ref, u) - dx_ref/dt| on a grid at the experiment's dt, at load)\n";
  const std::string velocities =
      "velocities = \"given\" | \"derived\" (derived: the entries are the positions q of a state\n"
      "             x = (q, dq/dt), nx / 2 of them, and the velocities their time derivative)\n";
  r.addReference(
      "waypoints", makeWaypoints,
      "times = [strictly increasing s] (required), x = [[a state per time]] (required),\n"
      "u = [[an input per time]] (optional: the feed-forward, interpolated as x),\n"
      "interpolation = \"linear\" | \"cubic_hermite\" | \"minimum_jerk\",\n"
      "slopes = [[dx/dt per time]] (cubic_hermite; default Catmull-Rom, zero at the ends);\n"
      "the first waypoint is held before the first time, the last after the last\n" +
          velocities + inputs);
  r.addReference(
      "csv", makeCsv,
      "file = \"reference.csv\" (required; relative to the experiment file's folder): header t,\n"
      "       then columns named by the model's state names (all required) and input names\n"
      "       (optional; missing ones zero), at most 100000 rows and 4 MiB,\n"
      "interpolation = \"linear\" | \"cubic_hermite\"; the last row is held after its time\n" +
          inputs);
  r.addReference("step", makeStep,
                 "x0 = [before] (zeros), x1 = [after] (required), time = s or [s per entry]\n"
                 "(required), u = [nu numbers] (optional constant feed-forward)\n" +
                     velocities + inputs);
  r.addReference(
      "sinusoid", makeSinusoid,
      "offset + amplitude sin(2 pi frequency t + phase), each a number or one per entry:\n"
      "offset = 0, amplitude (required), frequency (Hz, required), phase = 0 (rad),\n"
      "u = [nu numbers] (optional constant feed-forward)\n" +
          velocities + inputs);
  r.addReference(
      "optimal", makeOptimal,
      "the open-loop optimum of the run, solved once at load by direct multiple shooting and\n"
      "Ipopt from x_start (default [experiment] x0) over the experiment's duration, then tracked:\n"
      "x = [goal state] (zeros), u = [goal input] (zeros), q = [nx >= 0] (required),\n"
      "r = [nu > 0] (required), q_terminal = q, intervals = duration / dt (at most 2000),\n"
      "integrator = \"rk4\" | \"cvodes\", rk4_substeps = 1,\n"
      "hessian = \"finite_difference\" | \"gauss_newton\" | \"limited_memory\",\n"
      "tolerance = 1e-8, max_iterations = 500; bounds: the model's input and state limits;\n"
      "x_ref linear between the nodes, u_ref held over each interval\n");
}

}  // namespace octane::experiments
